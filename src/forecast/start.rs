//! What a forecast starts from (the present state of a run) and how its times are kept.

use crate::fire::model::FireModel;
use crate::grid::{BitGrid, Grid};
use crate::smoke::Particle;
use crate::weather::Weather;

/// The resolution of the unusable times, seconds.
pub const TICK_S: f64 = 10.0;
/// The tick of a cell that no member saw become unusable within the horizon.
pub const NEVER: u16 = u16::MAX;

/// The smoke of the present, for the members to carry on.
#[derive(Clone, Copy, Debug)]
pub struct SmokeStart<'a> {
    pub particles: &'a [Particle],
    pub threshold: f32,
    pub lifetime_s: f64,
    pub particles_per_burning_cell: f64,
}

/// The present state a forecast starts from.
#[derive(Clone, Copy, Debug)]
pub struct ForecastStart<'a> {
    pub now_s: f64,
    pub step_s: f64,
    pub cell_size_m: f64,
    pub fire: &'a dyn FireModel,
    /// When each cell caught fire so far (infinity where it has not).
    pub burn_time_s: &'a Grid<f64>,
    /// Cells unusable now (fire and smoke).
    pub unusable_now: &'a BitGrid,
    pub weather: &'a Weather,
    pub smoke: Option<SmokeStart<'a>>,
    /// The run's seed and step: with the member's index, its seed.
    pub run_seed: u64,
    pub step: u64,
}

/// Ticks after the start, rounded down, for `dt_s` seconds.
pub(crate) fn ticks_after(dt_s: f64) -> u16 {
    (dt_s / TICK_S).floor().clamp(0.0, f64::from(NEVER - 1)) as u16
}
