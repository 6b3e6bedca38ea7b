//! The paper's fire model, as its published code (`dynamic_fire_smoke_by_wind.py`) runs it:
//! each step every source moves `round(wind_speed · heading)` cells, its heading then turns by a
//! random whole number of degrees in [−max_turn, max_turn] (a random walk; 0 keeps it steady), a
//! filled circle of the current radius intersected with a random mask (cells with `rand < p`,
//! p = 0.2, dilated 3×3, so about 87 % of the circle) catches fire and stays burned, and the
//! radius grows by one cell. Seeded: the same seed gives the same fire.
//!
//! [`PaperModel`] drives it as a [`FireModel`]: the paper gives its wind speed in cells per step,
//! which the model derives from the scenario's m/s, the step and the cell size.

pub use crate::fire::source::Source;

use crate::fire::model::{FireModel, Ignition, MemberSpec, MemoryPerCell, paper_smoke_weight};
use crate::grid::{BitGrid, Cell, Grid};
use crate::rng::{Rng as _, SimRng, seeded};
use crate::weather::Wind;

/// Parameters of the paper's model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperFireParams {
    /// Probability of a cell in the random mask before dilation.
    pub spread_probability: f64,
    /// Largest random turn of a source's heading per step, degrees.
    pub max_turn_deg: f64,
    /// Growth of the radius per step, cells.
    pub growth_cells_per_step: f64,
}

impl Default for PaperFireParams {
    fn default() -> Self {
        Self {
            spread_probability: 0.2,
            max_turn_deg: 45.0,
            growth_cells_per_step: 1.0,
        }
    }
}

/// How the random mask of a step is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaskDraw {
    /// As the published code: one draw from the run's stream for every cell of the circle's box.
    Stream,
    /// The same distribution (independent seeds with probability p, dilated 3×3) from a
    /// counter-based hash of (seed, step, source, cell), drawn only where a cell could still
    /// catch fire: what a forecast member uses, many times faster on large circles.
    Hashed { seed: u64 },
}

/// The paper's fire: sources and the cells they have burned.
#[derive(Clone, Debug)]
pub struct PaperFire {
    params: PaperFireParams,
    sources: Vec<Source>,
    burned: BitGrid,
    rng: SimRng,
    mask: MaskDraw,
    steps: u64,
}

/// Where a source at (`x`, `y`) stands after one step along `heading_rad` (clockwise from north)
/// at `speed_cells_per_step`: the published code moves it by whole cells.
fn moved(x: f64, y: f64, heading_rad: f64, speed_cells_per_step: f64) -> (f64, f64) {
    // Clockwise from north with y growing south: east is +x, north is −y.
    (
        x + (speed_cells_per_step * heading_rad.sin()).round(),
        y - (speed_cells_per_step * heading_rad.cos()).round(),
    )
}

/// The columns of row `cy` (clipped to `0..w`) whose cell centres lie in the disk of radius `r`
/// around (`x`, `y`) by the test `dx² + dy² ≤ r²` (a row of a disk is one run: the square root
/// gives its ends, and the exact test settles the cells at them).
fn disk_row_span(x: f64, y: f64, r: f64, cy: i64, w: i64) -> Option<(i64, i64)> {
    let dy = cy as f64 - y;
    let inside = |cx: i64| {
        let dx = cx as f64 - x;
        dx * dx + dy * dy <= r * r
    };
    let half = (r * r - dy * dy).max(0.0).sqrt();
    let (lo, hi) = ((x - r).floor() as i64, (x + r).ceil() as i64);
    let (lo, hi) = (lo.max(0), hi.min(w - 1));
    let mut a = ((x - half).ceil() as i64).clamp(lo, hi.max(lo));
    let mut b = ((x + half).floor() as i64).clamp(lo, hi.max(lo));
    while a > lo && inside(a - 1) {
        a -= 1;
    }
    while a <= b && !inside(a) {
        a += 1;
    }
    while b < hi && inside(b + 1) {
        b += 1;
    }
    while b >= a && !inside(b) {
        b -= 1;
    }
    (a <= b && lo <= hi).then_some((a, b))
}

impl PaperFire {
    pub fn new(
        width: u32,
        height: u32,
        sources: Vec<Source>,
        params: PaperFireParams,
        seed: u64,
    ) -> Self {
        Self {
            params,
            sources,
            burned: BitGrid::new(width, height),
            rng: seeded(seed),
            mask: MaskDraw::Stream,
            steps: 0,
        }
    }

    pub fn params(&self) -> &PaperFireParams {
        &self.params
    }

    /// The same fire from here on with other randomness: a new stream for the turns, and the
    /// mask drawn as `mask` says (a forecast member's own seed).
    pub fn reseeded(&self, seed: u64, mask: MaskDraw, params: PaperFireParams) -> Self {
        Self {
            params,
            sources: self.sources.clone(),
            burned: self.burned.clone(),
            rng: seeded(seed),
            mask,
            steps: self.steps,
        }
    }

    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    pub fn burned(&self) -> &BitGrid {
        &self.burned
    }

    /// Advances one step with the wind heading `wind_heading_rad` (the direction the wind blows
    /// towards, clockwise from north) at `wind_speed_cells_per_step`. Returns the cells that
    /// caught fire in this step, each smoking by the radius of the source that lit it.
    pub fn step(&mut self, wind_heading_rad: f64, wind_speed_cells_per_step: f64) -> Vec<Ignition> {
        self.steps += 1;
        if let MaskDraw::Hashed { seed } = self.mask {
            return self.step_hashed(wind_heading_rad, wind_speed_cells_per_step, seed);
        }
        let mut caught = Vec::new();
        let (w, h) = (self.burned.width(), self.burned.height());
        let max_turn = self.params.max_turn_deg.round() as i64;
        for s in &mut self.sources {
            if s.starts_in_steps > 0 {
                s.starts_in_steps -= 1;
                continue;
            }
            (s.x, s.y) = moved(
                s.x,
                s.y,
                wind_heading_rad + s.turn_rad,
                wind_speed_cells_per_step,
            );
            if max_turn > 0 {
                let turn = self.rng.random_range(-max_turn..=max_turn) as f64;
                s.turn_rad += turn.to_radians();
            }
            // Random mask over the circle's box (one cell wider for the dilation), dilated 3×3.
            let r = s.radius_cells;
            let (x0, x1) = ((s.x - r).floor() as i64 - 1, (s.x + r).ceil() as i64 + 1);
            let (y0, y1) = ((s.y - r).floor() as i64 - 1, (s.y + r).ceil() as i64 + 1);
            let bw = (x1 - x0 + 1) as usize;
            let bh = (y1 - y0 + 1) as usize;
            let seeds: Vec<bool> = (0..bw * bh)
                .map(|_| self.rng.random::<f64>() < self.params.spread_probability)
                .collect();
            for by in 0..bh {
                for bx in 0..bw {
                    let (x, y) = (x0 + bx as i64, y0 + by as i64);
                    let (dx, dy) = (x as f64 - s.x, y as f64 - s.y);
                    if dx * dx + dy * dy > r * r
                        || x < 0
                        || y < 0
                        || x >= i64::from(w)
                        || y >= i64::from(h)
                    {
                        continue;
                    }
                    let dilated = (by.saturating_sub(1)..(by + 2).min(bh)).any(|yy| {
                        (bx.saturating_sub(1)..(bx + 2).min(bw)).any(|xx| seeds[yy * bw + xx])
                    });
                    let cell = Cell::new(x as u32, y as u32);
                    if dilated && !self.burned.get(cell) {
                        self.burned.set(cell, true);
                        caught.push(Ignition {
                            cell,
                            smoke_weight: paper_smoke_weight(r),
                        });
                    }
                }
            }
            s.radius_cells += self.params.growth_cells_per_step;
        }
        caught
    }

    /// [`PaperFire::step`] with the mask from a hash: the circle's rows are scanned a word of
    /// the burned mask at a time, and only cells not yet burned draw their 3×3 seeds.
    fn step_hashed(&mut self, heading_rad: f64, speed: f64, seed: u64) -> Vec<Ignition> {
        let mut caught = Vec::new();
        let (w, h) = (
            i64::from(self.burned.width()),
            i64::from(self.burned.height()),
        );
        let max_turn = self.params.max_turn_deg.round() as i64;
        let p = self.params.spread_probability;
        // Seeds below this 53-bit threshold are on (p ≥ 1: every cell).
        let threshold = (p.clamp(0.0, 1.0) * (1u64 << 53) as f64) as u64;
        let step = self.steps;
        const UNKNOWN: u8 = 2;
        let mut columns: Vec<u8> = Vec::new();
        for (k, s) in self.sources.iter_mut().enumerate() {
            if s.starts_in_steps > 0 {
                s.starts_in_steps -= 1;
                continue;
            }
            (s.x, s.y) = moved(s.x, s.y, heading_rad + s.turn_rad, speed);
            if max_turn > 0 {
                let turn = self.rng.random_range(-max_turn..=max_turn) as f64;
                s.turn_rad += turn.to_radians();
            }
            let r = s.radius_cells;
            let key = mix(seed ^ mix(step.wrapping_mul(0x9E37_79B9) ^ (k as u64) << 48));
            let on = |x: i64, y: i64| p >= 1.0 || mix_cell(key, x, y) >> 11 < threshold;
            let y0 = ((s.y - r).ceil() as i64).max(0);
            let y1 = ((s.y + r).floor() as i64).min(h - 1);
            for y in y0..=y1 {
                let dy = y as f64 - s.y;
                let half = (r * r - dy * dy).max(0.0).sqrt();
                let xa = ((s.x - half).ceil() as i64).max(0);
                let xb = ((s.x + half).floor() as i64).min(w - 1);
                if xa > xb {
                    continue;
                }
                // Whether any seed is on in column xx of rows y−1..=y+1, drawn once per column
                // of the row (neighbouring open cells share two of their three columns).
                columns.clear();
                columns.resize((xb - xa + 3) as usize, UNKNOWN);
                let mut column = |xx: i64| {
                    let slot = &mut columns[(xx - xa + 1) as usize];
                    if *slot == UNKNOWN {
                        *slot = u8::from((y - 1..=y + 1).any(|yy| on(xx, yy)));
                    }
                    *slot == 1
                };
                // The row's span a word of the burned mask at a time: only its clear bits can
                // catch fire.
                let (ia, ib) = ((y * w + xa) as usize, (y * w + xb) as usize);
                for word_i in ia / 64..=ib / 64 {
                    let lo = (word_i * 64).max(ia);
                    let hi = (word_i * 64 + 63).min(ib);
                    let span = if hi - lo == 63 {
                        u64::MAX
                    } else {
                        ((1u64 << (hi - lo + 1)) - 1) << (lo - word_i * 64)
                    };
                    let mut open = !self.burned.word(word_i) & span;
                    while open != 0 {
                        let i = word_i * 64 + open.trailing_zeros() as usize;
                        open &= open - 1;
                        let x = i as i64 - y * w;
                        if column(x) || column(x - 1) || column(x + 1) {
                            let cell = Cell::new(x as u32, y as u32);
                            self.burned.set(cell, true);
                            caught.push(Ignition {
                                cell,
                                smoke_weight: paper_smoke_weight(r),
                            });
                        }
                    }
                }
            }
            s.radius_cells += self.params.growth_cells_per_step;
        }
        caught
    }
}

/// SplitMix64's finaliser: a counter-based hash whose bits are evenly spread.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A cheaper mix for the per-cell mask draws, whose key is already mixed: two multiply-xorshift
/// rounds (the top bits, which the draw uses, depend on every input bit).
#[inline]
fn mix_cell(key: u64, x: i64, y: i64) -> u64 {
    let mut z = key ^ ((y as u64) << 32 | (x as u64 & 0xFFFF_FFFF));
    z = (z ^ (z >> 32)).wrapping_mul(0xD6E8_FEB8_6659_FD93);
    z = (z ^ (z >> 32)).wrapping_mul(0xD6E8_FEB8_6659_FD93);
    z ^ (z >> 32)
}

/// The paper's moving, growing circles as a [`FireModel`].
#[derive(Clone, Debug)]
pub struct PaperModel {
    fire: PaperFire,
    cell_size_m: f64,
    /// How far ahead the circles are projected for a prediction, steps.
    prediction_steps: u32,
}

impl PaperModel {
    /// `cell_size_m` turns the wind's m/s into the paper's cells per step.
    pub fn new(fire: PaperFire, cell_size_m: f64, prediction_steps: u32) -> Self {
        Self {
            fire,
            cell_size_m,
            prediction_steps,
        }
    }

    /// The wind's speed in the paper's unit: cells per step of `dt_s`.
    fn cells_per_step(&self, wind: Wind, dt_s: f64) -> f64 {
        wind.speed_mps * dt_s / self.cell_size_m
    }
}

impl FireModel for PaperModel {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn advance(&mut self, _now_s: f64, dt_s: f64, wind: Wind, _: &Grid<f64>) -> Vec<Ignition> {
        let speed = self.cells_per_step(wind, dt_s);
        self.fire.step(wind.heading_rad(), speed)
    }

    /// What has burned keeps its time; the circles are projected forward along the present wind
    /// (no random turns) for the model's prediction horizon.
    fn predicted_arrival_s(
        &self,
        burn_time_s: &Grid<f64>,
        now_s: f64,
        dt_s: f64,
        wind: Wind,
    ) -> Grid<f64> {
        let mut predicted = burn_time_s.clone();
        let (w, h) = (i64::from(predicted.width()), i64::from(predicted.height()));
        let speed = self.cells_per_step(wind, dt_s);
        for s in self.fire.sources() {
            let heading = wind.heading_rad() + s.turn_rad;
            let (mut x, mut y) = (s.x, s.y);
            let mut r = s.radius_cells;
            // The disk drawn at the step before: its cells already hold an earlier time, so
            // only the part of each row outside it is written (the disks overlap heavily).
            let mut previous: Option<(f64, f64, f64)> = None;
            for k in 1..=self.prediction_steps {
                if k <= s.starts_in_steps {
                    continue;
                }
                (x, y) = moved(x, y, heading, speed);
                let t = now_s + f64::from(k) * dt_s;
                let (y0, y1) = ((y - r).floor() as i64, (y + r).ceil() as i64);
                for cy in y0.max(0)..=y1.min(h - 1) {
                    let Some((a, b)) = disk_row_span(x, y, r, cy, w) else {
                        continue;
                    };
                    let (skip_a, skip_b) = previous
                        .and_then(|(px, py, pr)| disk_row_span(px, py, pr, cy, w))
                        .unwrap_or((i64::MAX, i64::MIN));
                    let row = predicted.as_mut_slice();
                    let base = (cy * w) as usize;
                    for cx in (a..=b).filter(|cx| !(skip_a..=skip_b).contains(cx)) {
                        let i = base + cx as usize;
                        row[i] = row[i].min(t);
                    }
                }
                previous = Some((x, y, r));
                r += self.fire.params.growth_cells_per_step;
            }
        }
        predicted
    }

    fn blocks_neighbours(&self) -> bool {
        false
    }

    fn reads_burn_times(&self) -> bool {
        false
    }

    fn paper_sources(&self) -> &[Source] {
        self.fire.sources()
    }

    fn forecast_member(&self, member: &MemberSpec) -> Box<dyn FireModel> {
        let params = if member.random_fire {
            self.fire.params
        } else {
            // The circles as the time-aware prediction projects them: no turns, no holes.
            PaperFireParams {
                max_turn_deg: 0.0,
                spread_probability: 1.0,
                ..self.fire.params
            }
        };
        Box::new(Self {
            fire: self
                .fire
                .reseeded(member.seed, MaskDraw::Hashed { seed: member.seed }, params),
            cell_size_m: self.cell_size_m,
            prediction_steps: self.prediction_steps,
        })
    }

    fn boxed_clone(&self) -> Box<dyn FireModel> {
        Box::new(self.clone())
    }

    fn heap_bytes(&self) -> usize {
        self.fire.burned.heap_bytes() + std::mem::size_of_val(self.fire.sources.as_slice())
    }

    fn memory_per_cell(&self) -> MemoryPerCell {
        PAPER_MEMORY
    }
}

/// The paper model's charge: a World peaked at 9.9 bytes per cell on a 10000² map; a member
/// holds a copy of the model (at most that) and of the burn times (8).
pub const PAPER_MEMORY: MemoryPerCell = MemoryPerCell {
    world: 12,
    member: 20,
};

#[cfg(test)]
mod tests {
    use super::*;

    fn one_source(radius_cells: f64) -> PaperFire {
        let params = PaperFireParams {
            max_turn_deg: 0.0,
            ..PaperFireParams::default()
        };
        let source = Source {
            x: 100.0,
            y: 100.0,
            radius_cells,
            turn_rad: 0.0,
            starts_in_steps: 0,
        };
        PaperFire::new(200, 200, vec![source], params, 1)
    }

    /// The prediction written a row run at a time, outside the previous disk, equals every
    /// disk's every cell tested one by one: sources near and over the edges, growing and not,
    /// fast and slow winds.
    #[test]
    fn the_prediction_equals_disks_drawn_cell_by_cell() {
        let (w, h) = (90u32, 70u32);
        let mut state = 12_345u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..40 {
            let sources: Vec<Source> = (0..3)
                .map(|k| Source {
                    x: next() * 110.0 - 10.0,
                    y: next() * 90.0 - 10.0,
                    radius_cells: next() * 9.0,
                    turn_rad: next() * 6.0,
                    starts_in_steps: (k * case) % 4,
                })
                .collect();
            let params = PaperFireParams {
                max_turn_deg: 0.0,
                growth_cells_per_step: next() * 1.5,
                ..PaperFireParams::default()
            };
            let fire = PaperFire::new(w, h, sources, params, 7);
            let model = PaperModel::new(fire, 10.0, 12);
            let mut burn = Grid::new(w, h, f64::INFINITY);
            burn[Cell::new(3, 4)] = 5.0;
            let wind = Wind {
                speed_mps: next() * 2.0,
                from_deg: next() * 360.0,
            };
            let (now, dt) = (100.0, 10.0);
            let fast = model.predicted_arrival_s(&burn, now, dt, wind);
            // Every cell of every disk, as it was drawn before.
            let mut slow = burn.clone();
            let speed = model.cells_per_step(wind, dt);
            for s in model.fire.sources() {
                let heading = wind.heading_rad() + s.turn_rad;
                let (mut x, mut y, mut r) = (s.x, s.y, s.radius_cells);
                for k in 1..=model.prediction_steps {
                    if k <= s.starts_in_steps {
                        continue;
                    }
                    (x, y) = moved(x, y, heading, speed);
                    let t = now + f64::from(k) * dt;
                    for (c, v) in slow.as_mut_slice().iter_mut().enumerate() {
                        let (cx, cy) = ((c as u32 % w) as f64, (c as u32 / w) as f64);
                        if (cx - x).powi(2) + (cy - y).powi(2) <= r * r {
                            *v = v.min(t);
                        }
                    }
                    r += model.fire.params.growth_cells_per_step;
                }
            }
            assert_eq!(fast, slow, "case {case}");
        }
    }

    #[test]
    fn paper_smoke_grows_with_the_source_radius() {
        let mut model = PaperModel::new(one_source(5.0), 1.0, 10);
        let burn = Grid::new(200, 200, f64::INFINITY);
        let wind = Wind {
            speed_mps: 1.0,
            from_deg: 270.0,
        };
        let first = model.advance(1.0, 1.0, wind, &burn);
        for _ in 0..30 {
            model.advance(1.0, 1.0, wind, &burn);
        }
        let later = model.advance(1.0, 1.0, wind, &burn);
        assert!((first[0].smoke_weight - paper_smoke_weight(5.0)).abs() < 1e-12);
        assert!((later[0].smoke_weight - paper_smoke_weight(36.0)).abs() < 1e-12);
        assert!(later[0].smoke_weight > 5.0 * first[0].smoke_weight);
        assert_eq!(model.paper_sources().len(), 1);
        assert!(!model.blocks_neighbours());
    }

    #[test]
    fn sources_move_by_the_wind_in_metres_per_second() {
        // 2 m/s for a 30 s step on 10 m cells: 6 cells a step, east for a west wind.
        let mut model = PaperModel::new(one_source(2.0), 10.0, 10);
        let burn = Grid::new(200, 200, f64::INFINITY);
        let wind = Wind {
            speed_mps: 2.0,
            from_deg: 270.0,
        };
        model.advance(30.0, 30.0, wind, &burn);
        let s = model.paper_sources()[0];
        assert_eq!((s.x, s.y), (106.0, 100.0));
        // The prediction moves the circle the same way: 3 steps ahead its centre is 18 cells on.
        let predicted = model.predicted_arrival_s(&burn, 30.0, 30.0, wind);
        assert!(predicted[Cell::new(124, 100)] <= 30.0 + 3.0 * 30.0);
        assert!(predicted[Cell::new(124, 100)] > 30.0 + 2.0 * 30.0);
    }
}
