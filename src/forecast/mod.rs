//! Ensemble forecasts of fire and smoke: from the present state of a run, N members run forward
//! over a horizon, each under its own draw of what is uncertain, and for every cell keep the
//! time when it first becomes unusable (burning, closed beside a fire that stops at roads, or
//! under smoke over the threshold).
//!
//! What a member perturbs ([`ForecastParams`]):
//! - the wind direction by a normal error (σ `wind_dir_sigma_deg`, default 20°) and its speed by
//!   a log-normal factor (σ `wind_speed_sigma`, default 0.25), drawn anew for the present wind and
//!   each scheduled change, and the time of each change by a normal shift (σ `shift_time_sigma_s`);
//! - the paper model's random turns and mask, from the member's own seed;
//! - the Rothermel spread rate by a log-normal factor (σ `ros_sigma`, default 0.2).
//!
//! Smoke in a member is carried as expected counts ([`puffs`]). Times are kept as `u16` ticks of
//! [`TICK_S`] after the forecast's start, rounded down (a cell is never thought usable later
//! than the member says), so 32 members of a 1024² map take 64 MiB. Members run in parallel
//! (rayon), as many at once as the memory budget leaves room for ([`waves`]); each seeds from
//! (run seed, step, member), so the result is the same for any number of threads.

mod member;
pub mod params;
pub mod puffs;
pub mod start;
pub mod truth;
mod waves;

use rayon::prelude::*;

use crate::grid::{Cell, Grid};
use crate::rng::substream;

pub use params::{ForecastParams, MAX_HORIZON_S, MAX_MEMBERS};
pub use start::{ForecastStart, NEVER, SmokeStart, TICK_S};

/// The random stream of the forecasts, apart from the run's fire and smoke.
const FORECAST_STREAM: u64 = 0x00F0_CA57;

/// Why a forecast cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ForecastError {
    #[error("forecast.{field}: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
}

/// An ensemble forecast: per member and cell, when the cell first becomes unusable.
#[derive(Clone, Debug, PartialEq)]
pub struct Ensemble {
    width: u32,
    height: u32,
    t0_s: f64,
    horizon_s: f64,
    /// One row of ticks per member, row-major cells.
    rows: Vec<Vec<u16>>,
}

impl Ensemble {
    /// Runs the members of `params` from `start`.
    pub fn run(start: &ForecastStart<'_>, params: &ForecastParams) -> Result<Self, ForecastError> {
        params
            .check()
            .map_err(|(field, message)| ForecastError::Invalid { field, message })?;
        let base = substream(substream(start.run_seed, FORECAST_STREAM), start.step);
        let rows = waves::run_members(start, params, base);
        Ok(Self {
            width: start.burn_time_s.width(),
            height: start.burn_time_s.height(),
            t0_s: start.now_s,
            horizon_s: params.horizon_s,
            rows,
        })
    }

    pub fn members(&self) -> usize {
        self.rows.len()
    }
    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    /// When the forecast starts (the run's time it was made at), seconds.
    pub fn t0_s(&self) -> f64 {
        self.t0_s
    }
    pub fn horizon_s(&self) -> f64 {
        self.horizon_s
    }

    /// Row-major index of `cell`.
    pub fn index(&self, cell: Cell) -> usize {
        cell.y as usize * self.width as usize + cell.x as usize
    }

    /// Member `k`'s ticks, row-major.
    pub fn member_ticks(&self, k: usize) -> &[u16] {
        &self.rows[k]
    }

    /// The time a tick stands for, seconds (infinity for [`NEVER`]).
    pub fn tick_time_s(&self, tick: u16) -> f64 {
        if tick == NEVER {
            f64::INFINITY
        } else {
            self.t0_s + f64::from(tick) * TICK_S
        }
    }

    /// When cell `i` becomes unusable in member `k`, seconds.
    pub fn unusable_s(&self, k: usize, i: usize) -> f64 {
        self.tick_time_s(self.rows[k][i])
    }

    /// Per cell, the members' unusable ticks at each of `quantiles` (0: the earliest member;
    /// q: the ⌊q·(N−1)⌋-th smallest, the lower empirical quantile, so never later than the
    /// interpolated one). Only cells where `wanted(i)` are computed; the rest are [`NEVER`].
    pub fn quantile_ticks(
        &self,
        quantiles: &[f64],
        wanted: impl Fn(usize) -> bool + Sync,
    ) -> Vec<Vec<u16>> {
        const CHUNK: usize = 4096;
        let n = self.width as usize * self.height as usize;
        let m = self.members();
        let picks: Vec<usize> = quantiles
            .iter()
            .map(|q| ((q.clamp(0.0, 1.0) * (m.max(1) - 1) as f64).floor() as usize).min(m - 1))
            .collect();
        let levels = quantiles.len();
        let mut out = vec![NEVER; n * levels];
        out.par_chunks_mut(CHUNK * levels)
            .enumerate()
            .for_each(|(c, chunk)| {
                let mut values = Vec::with_capacity(m);
                for (j, slot) in chunk.chunks_mut(levels).enumerate() {
                    let i = c * CHUNK + j;
                    if !wanted(i) {
                        continue;
                    }
                    values.clear();
                    values.extend(self.rows.iter().map(|r| r[i]));
                    if values.iter().all(|&v| v == NEVER) {
                        continue;
                    }
                    values.sort_unstable();
                    for (s, &p) in slot.iter_mut().zip(&picks) {
                        *s = values[p];
                    }
                }
            });
        (0..levels)
            .map(|l| out.iter().skip(l).step_by(levels).copied().collect())
            .collect()
    }

    /// The unusable time at quantile `q` of every cell, seconds.
    pub fn quantile_s(&self, q: f64) -> Grid<f64> {
        let ticks = self.quantile_ticks(&[q], |_| true).remove(0);
        let cells = ticks.iter().map(|&t| self.tick_time_s(t)).collect();
        Grid::from_vec(self.width, self.height, cells)
            .unwrap_or_else(|| Grid::new(self.width, self.height, f64::INFINITY))
    }

    /// The share of members in which cell `i` is unusable by `t_s`.
    pub fn fraction_unusable_by(&self, i: usize, t_s: f64) -> f64 {
        let hit = self
            .rows
            .iter()
            .filter(|r| self.tick_time_s(r[i]) <= t_s)
            .count();
        hit as f64 / self.members().max(1) as f64
    }

    /// The share of members in which cell `i` is unusable by the time `arrival_s(i)` says one
    /// would get there, for every cell (`NaN` where `arrival_s` gives none): the heat map of
    /// "P(unusable by the time you would get there)".
    pub fn fraction_unusable_on_arrival(&self, arrival_s: &Grid<f64>) -> Grid<f32> {
        let n = self.width as usize * self.height as usize;
        let cells: Vec<f32> = (0..n)
            .into_par_iter()
            .map(|i| {
                let t = arrival_s.as_slice()[i];
                if t.is_finite() {
                    self.fraction_unusable_by(i, t) as f32
                } else {
                    f32::NAN
                }
            })
            .collect();
        Grid::from_vec(self.width, self.height, cells)
            .unwrap_or_else(|| Grid::new(self.width, self.height, f32::NAN))
    }

    /// P(safe) of a route: the share of members in which the evacuee, at `times_s[i]` in
    /// `cells[i]`, passes every cell after the first (where it stands) at least `margin_s`
    /// before that cell becomes unusable.
    pub fn p_safe(&self, cells: &[Cell], times_s: &[f64], margin_s: f64) -> f64 {
        let idx: Vec<usize> = cells.iter().map(|c| self.index(*c)).collect();
        let safe = self
            .rows
            .iter()
            .filter(|r| {
                idx.iter()
                    .zip(times_s)
                    .skip(1)
                    .all(|(&i, &t)| t + margin_s <= self.tick_time_s(r[i]))
            })
            .count();
        safe as f64 / self.members().max(1) as f64
    }

    /// Per cell of a route (as for [`Ensemble::p_safe`]), the share of members in which that
    /// cell is unusable before the evacuee passes it with `margin_s`; 0 for the first cell,
    /// where it stands.
    pub fn risk_along(&self, cells: &[Cell], times_s: &[f64], margin_s: f64) -> Vec<f32> {
        let n = self.members().max(1) as f32;
        cells
            .iter()
            .zip(times_s)
            .enumerate()
            .map(|(k, (&c, &t))| {
                if k == 0 {
                    return 0.0;
                }
                let i = self.index(c);
                let caught = self
                    .rows
                    .iter()
                    .filter(|r| t + margin_s > self.tick_time_s(r[i]))
                    .count();
                caught as f32 / n
            })
            .collect()
    }
}

impl Outlook {
    /// Bytes the forecast holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let rows: usize = self
            .ensemble
            .rows
            .iter()
            .map(|r| size_of_val(r.as_slice()))
            .sum();
        let levels: usize = self.levels.iter().map(|r| size_of_val(r.as_slice())).sum();
        rows + levels
            + self.risk_on_arrival.as_ref().map_or(0, Grid::heap_bytes)
            + self.latest_departure_s.as_ref().map_or(0, Grid::heap_bytes)
            + self
                .escape_trees
                .iter()
                .map(|t| size_of_val(t.cells.as_slice()) + size_of_val(t.next.as_slice()))
                .sum::<usize>()
    }
}

/// One member's way out from every road cell that has one: the move that keeps the most slack
/// to that member's unusable times (a latest-departure tree, made with the forecast), kept only
/// for the cells with a safe departure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EscapeTree {
    pub member: usize,
    /// Row-major indices of the cells with a move, ascending.
    pub cells: Vec<u32>,
    /// The move from each of `cells`: an index into [`crate::grid::NEIGHBOURS_8`], or
    /// `u8::MAX` at an exit.
    pub next: Vec<u8>,
}

impl EscapeTree {
    /// The tree from a full grid of moves (`u8::MAX` where there is none, except at exits).
    pub fn from_moves(member: usize, moves: &[u8], exits: &[usize]) -> Self {
        let mut tree = EscapeTree {
            member,
            ..Default::default()
        };
        for (i, &m) in moves.iter().enumerate() {
            if m != u8::MAX || exits.contains(&i) {
                tree.cells.push(i as u32);
                tree.next.push(m);
            }
        }
        tree
    }

    /// The move from cell `i`: `Some(u8::MAX)` at an exit, `None` where the tree has no way.
    pub fn next_of(&self, i: usize) -> Option<u8> {
        let k = self.cells.binary_search(&(i as u32)).ok()?;
        self.next.get(k).copied()
    }
}

/// A forecast with its quantile levels for road cells, as the robust planner reads it.
#[derive(Clone, Debug)]
pub struct Outlook {
    pub ensemble: Ensemble,
    /// The quantiles of `levels`, most cautious first.
    pub quantiles: Vec<f64>,
    /// Ticks per cell at each quantile (road cells only; [`NEVER`] elsewhere).
    pub levels: Vec<Vec<u16>>,
    /// Wall time the forecast took, milliseconds.
    pub took_ms: f64,
    /// Per cell, the share of members in which it is unusable by the time the evacuee, leaving
    /// from where it stood when the forecast was made, could first get there (NaN where it
    /// cannot): the risk map the app and the recording show.
    pub risk_on_arrival: Option<Grid<f32>>,
    /// Per cell, the latest safe departure under [`crate::sim::robust::DEPARTURE_QUANTILE`]
    /// (seconds of simulated time; `-∞` none or off road, `+∞` nothing closes within the
    /// horizon): the app's departure layer.
    pub latest_departure_s: Option<Grid<f32>>,
    /// The ways out of some members, evenly spaced through the ensemble (see
    /// [`crate::sim::robust::MEMBER_ROUTES`]).
    pub escape_trees: Vec<EscapeTree>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fire::model::FireModel as _;
    use crate::fire::paper::{PaperFire, PaperFireParams, PaperModel, Source};
    use crate::grid::BitGrid;
    use crate::smoke::Particle;
    use crate::weather::{Weather, WeatherEntry};

    fn paper_model(w: u32, h: u32) -> PaperModel {
        let sources = vec![
            Source {
                x: 40.0,
                y: 60.0,
                radius_cells: 4.0,
                turn_rad: 0.0,
                starts_in_steps: 0,
            },
            Source {
                x: 30.0,
                y: 20.0,
                radius_cells: 3.0,
                turn_rad: 0.0,
                starts_in_steps: 2,
            },
        ];
        PaperModel::new(
            PaperFire::new(w, h, sources, PaperFireParams::default(), 5),
            10.0,
            30,
        )
    }

    fn weather() -> Weather {
        Weather::new(vec![
            WeatherEntry {
                time_s: 0.0,
                wind_speed_mps: 1.0,
                wind_from_deg: 250.0,
            },
            WeatherEntry {
                time_s: 400.0,
                wind_speed_mps: 1.5,
                wind_from_deg: 300.0,
            },
        ])
    }

    fn ensemble(params: &ForecastParams) -> Ensemble {
        let (w, h) = (160, 120);
        let fire = paper_model(w, h);
        let burn = Grid::new(w, h, f64::INFINITY);
        let blocked = BitGrid::new(w, h);
        let weather = weather();
        let particles = vec![Particle {
            x_m: 500.0,
            y_m: 500.0,
            z_m: 0.0,
            age_s: 0.0,
        }];
        let start = ForecastStart {
            now_s: 0.0,
            step_s: 30.0,
            cell_size_m: 10.0,
            fire: &fire,
            burn_time_s: &burn,
            unusable_now: &blocked,
            weather: &weather,
            smoke: Some(SmokeStart {
                particles: &particles,
                threshold: 2.0,
                lifetime_s: 300.0,
                particles_per_burning_cell: 0.05,
            }),
            run_seed: 9,
            step: 0,
        };
        Ensemble::run(&start, params).expect("valid parameters")
    }

    #[test]
    /// (One thread runs the members one at a time, two in waves of two.)
    fn the_forecast_is_the_same_with_one_and_two_threads() {
        let params = ForecastParams {
            members: 6,
            horizon_s: 900.0,
            ..ForecastParams::default()
        };
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("a thread pool")
        };
        let one = pool(1).install(|| ensemble(&params));
        let two = pool(2).install(|| ensemble(&params));
        assert_eq!(one, two);
        // And the members differ from each other: the perturbations are real.
        assert_ne!(one.member_ticks(0), one.member_ticks(1));
        assert!(one.member_ticks(0).iter().any(|&t| t != NEVER));
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // i is a cell index into every member's row
    fn quantiles_match_a_sort_of_the_members() {
        let params = ForecastParams {
            members: 9,
            horizon_s: 1200.0,
            ..ForecastParams::default()
        };
        let e = ensemble(&params);
        let qs = [0.0, 0.1, 0.25, 0.5, 0.9];
        let levels = e.quantile_ticks(&qs, |i| i % 3 != 1);
        let n = (e.width() * e.height()) as usize;
        let mut checked = 0;
        for i in 0..n {
            let mut v: Vec<u16> = (0..e.members()).map(|k| e.member_ticks(k)[i]).collect();
            v.sort();
            for (l, q) in qs.iter().enumerate() {
                let want = if i % 3 == 1 {
                    NEVER
                } else {
                    v[(q * (v.len() - 1) as f64).floor() as usize]
                };
                assert_eq!(levels[l][i], want, "cell {i}, q {q}");
            }
            checked += usize::from(v[0] != NEVER);
        }
        assert!(checked > 100, "only {checked} cells ever unusable");
        // The fraction unusable by a time agrees with the sorted values too.
        let i = (0..n)
            .find(|&i| e.member_ticks(0)[i] != NEVER)
            .expect("a burned cell");
        let t = e.unusable_s(0, i);
        let by_sort = (0..e.members())
            .filter(|&k| e.unusable_s(k, i) <= t)
            .count();
        assert_eq!(
            e.fraction_unusable_by(i, t),
            by_sort as f64 / e.members() as f64
        );
    }

    #[test]
    fn a_member_without_perturbation_is_the_time_aware_prediction() {
        let params = ForecastParams {
            members: 1,
            horizon_s: 30.0 * 30.0,
            wind_dir_sigma_deg: 0.0,
            wind_speed_sigma: 0.0,
            shift_time_sigma_s: 0.0,
            ros_sigma: 0.0,
            random_fire: false,
            ..ForecastParams::default()
        };
        let (w, h) = (160, 120);
        let fire = paper_model(w, h);
        let burn = Grid::new(w, h, f64::INFINITY);
        let blocked = BitGrid::new(w, h);
        let weather = Weather::new(vec![WeatherEntry {
            time_s: 0.0,
            wind_speed_mps: 1.0,
            wind_from_deg: 250.0,
        }]);
        let start = ForecastStart {
            now_s: 0.0,
            step_s: 30.0,
            cell_size_m: 10.0,
            fire: &fire,
            burn_time_s: &burn,
            unusable_now: &blocked,
            weather: &weather,
            smoke: None,
            run_seed: 1,
            step: 0,
        };
        let e = Ensemble::run(&start, &params).expect("valid");
        let predicted = fire.predicted_arrival_s(&burn, 0.0, 30.0, weather.wind_at(0.0));
        let member = e.quantile_s(0.0);
        assert_eq!(member.as_slice(), predicted.as_slice());
    }

    #[test]
    fn p_safe_counts_the_members_a_route_outruns() {
        let params = ForecastParams {
            members: 12,
            horizon_s: 1500.0,
            ..ForecastParams::default()
        };
        let e = ensemble(&params);
        // A straight east-west route through the fire's path, walked at 1 m/s.
        let cells: Vec<Cell> = (10..150).map(|x| Cell::new(x, 60)).collect();
        for (t0, margin) in [(0.0, 0.0), (100.0, 60.0), (300.0, 0.0)] {
            let times: Vec<f64> = (0..cells.len()).map(|i| t0 + 10.0 * i as f64).collect();
            // Brute force: replay the walk against each member's grid, cell by cell.
            let mut safe = 0;
            for k in 0..e.members() {
                let mut ok = true;
                for (i, c) in cells.iter().enumerate().skip(1) {
                    let u = e.member_ticks(k)[(c.y * e.width() + c.x) as usize];
                    let u_s = if u == NEVER {
                        f64::INFINITY
                    } else {
                        f64::from(u) * 10.0
                    };
                    if times[i] + margin > u_s {
                        ok = false;
                        break;
                    }
                }
                safe += usize::from(ok);
            }
            let p = e.p_safe(&cells, &times, margin);
            assert_eq!(p, safe as f64 / e.members() as f64);
        }
        let late: Vec<f64> = (0..cells.len()).map(|i| 600.0 + 10.0 * i as f64).collect();
        assert!(
            e.p_safe(&cells, &late, 0.0) < 1.0,
            "the fire crosses this road"
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_field() {
        for (params, field) in [
            (
                ForecastParams {
                    members: 0,
                    ..ForecastParams::default()
                },
                "members",
            ),
            (
                ForecastParams {
                    horizon_s: 0.0,
                    ..ForecastParams::default()
                },
                "horizon_s",
            ),
            (
                ForecastParams {
                    horizon_s: -5.0,
                    ..ForecastParams::default()
                },
                "horizon_s",
            ),
            (
                ForecastParams {
                    ros_sigma: -0.1,
                    ..ForecastParams::default()
                },
                "ros_sigma",
            ),
            (
                ForecastParams {
                    wind_dir_sigma_deg: f64::NAN,
                    ..ForecastParams::default()
                },
                "wind_dir_sigma_deg",
            ),
            (
                ForecastParams {
                    every_s: 0.0,
                    ..ForecastParams::default()
                },
                "every_s",
            ),
        ] {
            assert_eq!(params.check().map_err(|e| e.0), Err(field));
        }
        assert!(ForecastParams::default().check().is_ok());
    }
}
