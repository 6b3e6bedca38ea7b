//! The fire models behind one trait, so the simulation (and whatever shows it) treats the paper's
//! circles and the physical Rothermel spread alike: advance to a time under a wind, say which
//! cells caught fire and how much smoke each gives off, and predict where fire will be.

use std::fmt::Debug;

use crate::fire::source::Source;
use crate::grid::{Cell, Grid};
use crate::weather::Wind;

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

/// What makes one member of a forecast ensemble differ from the fire it starts from
/// (`forecast`): its own random stream and a factor on the spread rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberSpec {
    pub seed: u64,
    /// Multiplies the spread rate (Rothermel); 1 leaves it.
    pub ros_factor: f64,
    /// Whether the member draws the paper model's random turns and mask (false: the circles
    /// as the time-aware prediction projects them).
    pub random_fire: bool,
    /// The member is not asked past this time, seconds (a bound on its spread computation).
    pub horizon_end_s: f64,
}

/// A fire model as the simulation drives it.
pub trait FireModel: Debug + Send + Sync {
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

    /// Whether `advance` reads its `burn_time_s` (a forecast member that says no is spared a copy
    /// of the map's burn times).
    fn reads_burn_times(&self) -> bool {
        true
    }

    /// Whether the cells beside a burning cell are closed too (a fire that stops at roads still
    /// makes the road beside it impassable).
    fn blocks_neighbours(&self) -> bool;

    /// The paper model's moving sources (empty for other models), for drawing their circles.
    fn paper_sources(&self) -> &[Source] {
        &[]
    }

    /// How each cell reached burns, where the model knows: 1 surface, 2 torching, 3
    /// conditional crown, 4 crowning, 0 not reached ([`crate::fire::surface::fire_type_code`]).
    fn fire_types(&self) -> Option<&Grid<u8>> {
        None
    }

    /// Cells lit by spot fires (firebrands ahead of the front), burning or forecast: row-major
    /// indices, ascending. None by default.
    fn spot_fires(&self) -> &[u32] {
        &[]
    }

    /// How cell `i` (row-major) burns, for its colour: whether a spot fire lit it, and its
    /// fire-type code where the model tells.
    fn how_it_burns(&self, i: usize) -> (bool, Option<u8>) {
        (
            self.spot_fires().binary_search(&(i as u32)).is_ok(),
            self.fire_types().and_then(|t| t.as_slice().get(i).copied()),
        )
    }

    /// A copy of the model in its present state with a forecast member's randomness and spread
    /// factor: the fire as it might go on from here.
    fn forecast_member(&self, member: &MemberSpec) -> Box<dyn FireModel>;

    /// A copy of the model in its present state (the app's snapshots of a `World`).
    fn boxed_clone(&self) -> Box<dyn FireModel>;

    /// Bytes a copy of the model holds on the heap, apart from what copies share (a timeline's
    /// memory budget).
    fn heap_bytes(&self) -> usize;

    /// What the memory budget charges this model per map cell.
    fn memory_per_cell(&self) -> MemoryPerCell;
}

/// What the memory budget charges a fire model, bytes per map cell, at most (peak resident
/// memory measured, rounded up; each model's constant says how).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryPerCell {
    /// A running World of this model.
    pub world: u64,
    /// One forecast member at its peak: its copy of the model and of the burn times, and its
    /// own updates.
    pub member: u64,
}

impl Clone for Box<dyn FireModel> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

pub(crate) fn clamp_weight(w: f64) -> f64 {
    w.clamp(SMOKE_WEIGHT_RANGE.0, SMOKE_WEIGHT_RANGE.1)
}

/// Smoke weight of a cell lit by a paper source of radius `radius_cells`.
pub fn paper_smoke_weight(radius_cells: f64) -> f64 {
    clamp_weight(radius_cells / REFERENCE_RADIUS_CELLS)
}
