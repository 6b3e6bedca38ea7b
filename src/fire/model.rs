//! The fire models behind one trait, so the simulation (and whatever shows it) treats the paper's
//! circles and the physical Rothermel spread alike: advance to a time under a wind, say which
//! cells caught fire and how much smoke each gives off, and predict where fire will be.

use std::fmt::Debug;

use crate::fire::fuel_models;
use crate::fire::paper::{PaperFire, Source};
use crate::fire::rothermel::{Moisture, surface_fire};
use crate::fire::spread::{CellSpread, Stencil, arrival_times};
use crate::grid::{Cell, Grid};
use crate::terrain::Heightfield;

/// The wind of a moment: its speed and the direction it blows *from*, degrees clockwise from north.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    pub speed_mps: f64,
    pub from_deg: f64,
}

impl Wind {
    /// The direction the wind blows towards, radians clockwise from north.
    pub fn heading_rad(self) -> f64 {
        (self.from_deg + 180.0).to_radians()
    }
}

/// A cell that caught fire, and how strongly it smokes relative to the reference fire
/// (1.0: [`REFERENCE_INTENSITY_KW_PER_M`] for Rothermel, [`REFERENCE_RADIUS_CELLS`] for the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ignition {
    pub cell: Cell,
    pub smoke_weight: f64,
}

/// Fireline intensity at which a Rothermel cell emits the scenario's base smoke rate.
pub const REFERENCE_INTENSITY_KW_PER_M: f64 = 2000.0;
/// Source radius at which a paper source's cells emit the scenario's base smoke rate.
pub const REFERENCE_RADIUS_CELLS: f64 = 40.0;
/// Smoke weights are kept within this range so that a smouldering litter fire still shows and a
/// crown-like brush fire does not flood the particle budget.
const SMOKE_WEIGHT_RANGE: (f64, f64) = (0.1, 10.0);

/// kW/m per BTU/ft/s.
const KW_PER_M_PER_BTU_PER_FT_S: f64 = 3.461_478;
/// Meters per second to feet per minute.
const FT_PER_MIN_PER_MPS: f64 = 196.850_393_7;
/// Midflame wind as a share of the scenario's (20-ft) wind: a mid-range wind adjustment factor.
pub const WIND_ADJUSTMENT: f64 = 0.4;

/// A fire model as the simulation drives it.
pub trait FireModel: Debug + Send {
    /// The model's name, as scenarios spell it.
    fn name(&self) -> &'static str;

    /// Advances to `now_s` (one step of `dt_s`) under `wind`. `burn_time_s` says when each cell
    /// caught fire so far (infinity where it has not). Returns the cells that caught fire now.
    fn advance(
        &mut self,
        now_s: f64,
        dt_s: f64,
        wind: Wind,
        burn_time_s: &Grid<f64>,
    ) -> Vec<Ignition>;

    /// Predicted fire arrival per cell, seconds, from `now_s` on with the present `wind`.
    fn predicted_arrival_s(
        &self,
        burn_time_s: &Grid<f64>,
        now_s: f64,
        dt_s: f64,
        wind: Wind,
    ) -> Grid<f64>;

    /// Whether the cells beside a burning cell are closed too (a fire that stops at roads still
    /// makes the road beside it impassable).
    fn blocks_neighbours(&self) -> bool;

    /// The paper model's moving sources (empty for other models), for drawing their circles.
    fn paper_sources(&self) -> &[Source] {
        &[]
    }
}

fn clamp_weight(w: f64) -> f64 {
    w.clamp(SMOKE_WEIGHT_RANGE.0, SMOKE_WEIGHT_RANGE.1)
}

/// Smoke weight of a cell lit by a paper source of radius `radius_cells`.
pub fn paper_smoke_weight(radius_cells: f64) -> f64 {
    clamp_weight(radius_cells / REFERENCE_RADIUS_CELLS)
}

/// The paper's moving, growing circles.
#[derive(Clone, Debug)]
pub struct PaperModel {
    fire: PaperFire,
    /// How far ahead the circles are projected for a prediction, steps.
    prediction_steps: u32,
}

impl PaperModel {
    pub fn new(fire: PaperFire, prediction_steps: u32) -> Self {
        Self {
            fire,
            prediction_steps,
        }
    }
}

impl FireModel for PaperModel {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn advance(&mut self, _now_s: f64, _dt_s: f64, wind: Wind, _: &Grid<f64>) -> Vec<Ignition> {
        // The paper's wind speed is in cells per step.
        self.fire.step(wind.heading_rad(), wind.speed_mps)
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
        for s in self.fire.sources() {
            let heading = wind.heading_rad() + s.turn_rad;
            let (mut x, mut y) = (s.x, s.y);
            let mut r = s.radius_cells;
            for k in 1..=self.prediction_steps {
                if k <= s.starts_in_steps {
                    continue;
                }
                x += (wind.speed_mps * heading.sin()).round();
                y -= (wind.speed_mps * heading.cos()).round();
                let t = now_s + f64::from(k) * dt_s;
                let (x0, x1) = ((x - r).floor() as i64, (x + r).ceil() as i64);
                let (y0, y1) = ((y - r).floor() as i64, (y + r).ceil() as i64);
                for cy in y0.max(0)..=y1.min(h - 1) {
                    for cx in x0.max(0)..=x1.min(w - 1) {
                        let (dx, dy) = (cx as f64 - x, cy as f64 - y);
                        if dx * dx + dy * dy <= r * r {
                            let c = Cell::new(cx as u32, cy as u32);
                            predicted[c] = predicted[c].min(t);
                        }
                    }
                }
                r += 1.0;
            }
        }
        predicted
    }

    fn blocks_neighbours(&self) -> bool {
        false
    }

    fn paper_sources(&self) -> &[Source] {
        self.fire.sources()
    }
}

/// Rothermel surface spread on fuel and terrain: an arrival-time map by minimum travel time,
/// recomputed from everything already burning when the wind changes.
#[derive(Clone, Debug)]
pub struct RothermelModel {
    fuel: Grid<u8>,
    terrain: Heightfield,
    moisture: Moisture,
    horizon_s: f64,
    wind: Wind,
    arrival_s: Grid<f64>,
    /// Head fireline intensity per cell under the present wind, kW/m.
    intensity_kw_per_m: Grid<f32>,
}

impl RothermelModel {
    /// `ignitions`: cells and the time they start burning; `horizon_s`: how far ahead arrival
    /// times are computed (the run's duration).
    pub fn new(
        fuel: Grid<u8>,
        terrain: Heightfield,
        ignitions: &[(Cell, f64)],
        wind: Wind,
        horizon_s: f64,
    ) -> Self {
        let (w, h) = (fuel.width(), fuel.height());
        let mut model = Self {
            fuel,
            terrain,
            moisture: Moisture::REFERENCE,
            horizon_s,
            wind,
            arrival_s: Grid::new(w, h, f64::INFINITY),
            intensity_kw_per_m: Grid::new(w, h, 0.0),
        };
        model.spread_from(ignitions);
        model
    }

    /// Arrival times under the present wind from the given burning cells.
    fn spread_from(&mut self, burning: &[(Cell, f64)]) {
        let (w, h) = (self.fuel.width(), self.fuel.height());
        let heading = self.wind.heading_rad();
        let midflame = self.wind.speed_mps * WIND_ADJUSTMENT * FT_PER_MIN_PER_MPS;
        let mut spread = Grid::new(w, h, CellSpread::default());
        for y in 0..h {
            for x in 0..w {
                let c = Cell::new(x, y);
                let Some(fuel) = fuel_models::standard(self.fuel[c]) else {
                    self.intensity_kw_per_m[c] = 0.0;
                    continue;
                };
                let upslope = self.terrain.upslope_heading_rad(c);
                let slope = self.terrain.slope_fraction(c);
                let fire = surface_fire(fuel, &self.moisture, midflame, heading - upslope, slope);
                spread[c] = CellSpread {
                    head_ros_mps: fire.head_ros_m_per_min() / 60.0,
                    head_heading_rad: upslope + fire.head_from_upslope_rad,
                    eccentricity: fire.eccentricity(),
                };
                self.intensity_kw_per_m[c] =
                    (fire.fireline_intensity_btu_per_ft_s * KW_PER_M_PER_BTU_PER_FT_S) as f32;
            }
        }
        self.arrival_s = arrival_times(
            &spread,
            self.terrain.cell_size_m(),
            burning,
            Stencil::THIRTY_TWO,
            self.horizon_s,
        );
    }

    pub fn arrival_s(&self) -> &Grid<f64> {
        &self.arrival_s
    }

    pub fn intensity_kw_per_m(&self) -> &Grid<f32> {
        &self.intensity_kw_per_m
    }
}

impl FireModel for RothermelModel {
    fn name(&self) -> &'static str {
        "rothermel"
    }

    fn advance(
        &mut self,
        now_s: f64,
        _dt_s: f64,
        wind: Wind,
        burn_time_s: &Grid<f64>,
    ) -> Vec<Ignition> {
        if wind != self.wind {
            // A new wind: spread again from the current perimeter (everything burning by now).
            let burning: Vec<(Cell, f64)> = self
                .arrival_s
                .iter_cells()
                .filter(|(_, t)| **t <= now_s)
                .map(|(c, t)| (c, *t))
                .collect();
            self.wind = wind;
            self.spread_from(&burning);
        }
        self.arrival_s
            .iter_cells()
            .filter(|&(c, &t)| t <= now_s && burn_time_s[c] == f64::INFINITY)
            .map(|(cell, _)| Ignition {
                cell,
                smoke_weight: clamp_weight(
                    f64::from(self.intensity_kw_per_m[cell]) / REFERENCE_INTENSITY_KW_PER_M,
                ),
            })
            .collect()
    }

    fn predicted_arrival_s(&self, _: &Grid<f64>, _: f64, _: f64, _: Wind) -> Grid<f64> {
        self.arrival_s.clone()
    }

    fn blocks_neighbours(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fire::paper::PaperFireParams;

    #[test]
    fn rothermel_smoke_grows_with_fireline_intensity() {
        // Left half short grass (FM 1), right half chaparral (FM 4), flat; one ignition on each.
        let (w, h) = (60u32, 30u32);
        let mut fuel = Grid::new(w, h, 1u8);
        for y in 0..h {
            for x in w / 2..w {
                fuel[Cell::new(x, y)] = 4;
            }
        }
        let wind = Wind {
            speed_mps: 2.0,
            from_deg: 0.0,
        };
        let ignitions = [(Cell::new(15, 15), 0.0), (Cell::new(45, 15), 0.0)];
        let mut model = RothermelModel::new(
            fuel,
            Heightfield::flat(w, h, 10.0),
            &ignitions,
            wind,
            3600.0,
        );
        let burn = Grid::new(w, h, f64::INFINITY);
        let lit = model.advance(600.0, 600.0, wind, &burn);
        let mean = |left: bool| {
            let side: Vec<f64> = lit
                .iter()
                .filter(|i| (i.cell.x < w / 2) == left)
                .map(|i| i.smoke_weight)
                .collect();
            assert!(!side.is_empty());
            side.iter().sum::<f64>() / side.len() as f64
        };
        let (grass, brush) = (mean(true), mean(false));
        let ratio = f64::from(model.intensity_kw_per_m()[Cell::new(45, 15)])
            / f64::from(model.intensity_kw_per_m()[Cell::new(15, 15)]);
        assert!(ratio > 2.0, "chaparral burns hotter: {ratio}");
        assert!(brush > 2.0 * grass, "grass {grass}, brush {brush}");
    }

    #[test]
    fn paper_smoke_grows_with_the_source_radius() {
        let params = PaperFireParams {
            max_turn_deg: 0.0,
            ..PaperFireParams::default()
        };
        let source = Source {
            x: 100.0,
            y: 100.0,
            radius_cells: 5.0,
            turn_rad: 0.0,
            starts_in_steps: 0,
        };
        let mut model = PaperModel::new(PaperFire::new(200, 200, vec![source], params, 1), 10);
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
}
