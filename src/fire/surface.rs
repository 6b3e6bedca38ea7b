//! Rothermel surface spread over a map: a [`FireModel`] whose arrival-time map comes from the
//! surface rate of spread of each cell's fuel, slope and wind ([`super::rothermel`]) by minimum
//! travel time ([`super::spread`]), recomputed from everything already burning when the wind
//! changes.

use std::sync::Arc;

use crate::fire::classes::LandscapeClasses;
use crate::fire::crown::FireType;
use crate::fire::field::{ClassTables, RothermelField, Spotting};
use crate::fire::firebrands::{Firebrands, SpotParams};
use crate::fire::landscape::Landscape;
use crate::fire::model::{
    FireModel, Ignition, MemberSpec, MemoryPerCell, REFERENCE_INTENSITY_KW_PER_M, clamp_weight,
};
use crate::fire::spread::{SearchScratch, Stencil, arrival_into};
use crate::grid::{Cell, Grid};
use crate::terrain::Heightfield;
use crate::weather::Wind;

/// The stencil of the spread: 32 directions (see [`Stencil`] for its contour error).
const STENCIL: Stencil = Stencil::THIRTY_TWO;
/// A cell lofts firebrands for this long after it catches fire (the time a cell counts as
/// burning, [`crate::sim`]'s rule); after a wind change only those still burning loft again.
const EMBER_WINDOW_S: f64 = 120.0;

/// Rothermel's charge. Its updates' memory depends on how much of the map they reach and how
/// many fire classes they hold, so the worst measured (2026-12-18) is taken: a landscape with a
/// class for every cell (timber under a canopy of its own, rough terrain) in dry fuels under a
/// 9 m/s wind, reached whole with 20 firebrands per cell, peaked at 271 bytes per cell for the
/// model and its update (1024²; 228 at 2048² with 92 % reached), beside 52 for the rest of a
/// World (a 2048² run whose fire stayed small). A member is the model and its update, and a
/// copy of the burn times (8). The generated scene, dry, a day under the same wind, peaked at 84
/// for the whole World (4096²). `tests/memory.rs` spreads that worst case as a run's model and
/// as a forecast member (257 on 2026-12-21; 220 and 177 on 2026-12-22, once each class's fire
/// was kept in tables by landscape class), and holds each peak within its charge.
pub const ROTHERMEL_MEMORY: MemoryPerCell = MemoryPerCell {
    world: 328,
    member: 280,
};

/// What one update of the arrival map did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateStats {
    /// Cells the search gave an arrival time (within the horizon).
    pub reached: usize,
    /// Fire classes among the cells reached (one Rothermel and crown computation each; the
    /// update also computes those of cells around them, ahead of the front).
    pub classes: usize,
    /// Firebrands that landed on fuel and lit.
    pub firebrands_landed: usize,
}

/// Rothermel surface spread on fuel and terrain, with crown fire where there is a canopy and
/// spot fires from firebrands: an arrival-time map by minimum travel time, recomputed from
/// everything already burning when the wind changes.
#[derive(Clone, Debug)]
pub struct RothermelModel {
    /// Shared with every copy of the model (the app's snapshots): they never change.
    landscape: Landscape,
    terrain: Arc<Heightfield>,
    /// Each cell's fire class, found once (fuel, canopy and terrain never change).
    classes: Arc<LandscapeClasses>,
    horizon_s: f64,
    wind: Wind,
    arrival_s: Grid<f64>,
    /// The cells the last update gave a time (the others' are infinite), so that the next
    /// clears only those in the grid it reuses.
    reached: Vec<u32>,
    /// The last update's class tables and search records, for the next to fill again; kept
    /// only where `keep_scratch` (a run's model, not a forecast's members: 32 bytes a cell
    /// and 28 a class for each of them would multiply a forecast's memory).
    tables: ClassTables,
    scratch: SearchScratch,
    keep_scratch: bool,
    /// Head fireline intensity per cell under the present wind, kW/m (cells reached).
    intensity_kw_per_m: Grid<f32>,
    /// The fire type per cell reached ([`fire_type_code`]), 0 elsewhere.
    fire_type: Grid<u8>,
    /// Cells lit by spot fires (row-major indices, ascending): those of the last update, and
    /// those of earlier ones that had caught fire when it was made.
    spot_fires: Vec<u32>,
    /// Multiplies every cell's spread rate (a forecast member's error; 1 in a run).
    ros_factor: f64,
    spotting: Option<SpotParams>,
    /// Seeds the firebrands (a run's fire stream, or a forecast member's own).
    seed: u64,
    stats: UpdateStats,
}

/// A fire type as stored per cell: 1 surface, 2 torching, 3 conditional crown, 4 crowning.
pub fn fire_type_code(t: FireType) -> u8 {
    match t {
        FireType::Surface => 1,
        FireType::Torching => 2,
        FireType::ConditionalCrown => 3,
        FireType::Crowning => 4,
    }
}

impl RothermelModel {
    /// Surface fire on `fuel` with no canopy and no spotting. `ignitions`: cells and the time
    /// they start burning; `horizon_s`: the time (s, on the ignitions' clock) up to which
    /// arrival times are computed, by this spread and by every later update.
    pub fn new(
        fuel: impl Into<Arc<Grid<u8>>>,
        terrain: impl Into<Arc<Heightfield>>,
        ignitions: &[(Cell, f64)],
        wind: Wind,
        horizon_s: f64,
    ) -> Self {
        Self::on(
            Landscape::surface(fuel),
            terrain,
            ignitions,
            wind,
            horizon_s,
            None,
        )
    }

    /// The fire on a whole `landscape` (crown fire where it has a canopy), with firebrands
    /// when `spotting` is given (its parameters and seed).
    pub fn on(
        landscape: Landscape,
        terrain: impl Into<Arc<Heightfield>>,
        ignitions: &[(Cell, f64)],
        wind: Wind,
        horizon_s: f64,
        spotting: Option<(SpotParams, u64)>,
    ) -> Self {
        let terrain = terrain.into();
        let (w, h) = (landscape.fuel.width(), landscape.fuel.height());
        let classes = Arc::new(LandscapeClasses::of(&landscape, &terrain));
        let mut model = Self {
            landscape,
            terrain,
            classes,
            horizon_s,
            wind,
            arrival_s: Grid::new(w, h, f64::INFINITY),
            reached: Vec::new(),
            tables: ClassTables::default(),
            scratch: SearchScratch::default(),
            keep_scratch: true,
            intensity_kw_per_m: Grid::new(w, h, 0.0),
            fire_type: Grid::new(w, h, 0),
            spot_fires: Vec::new(),
            ros_factor: 1.0,
            spotting: spotting.map(|(p, _)| p).filter(|p| p.enabled),
            seed: spotting.map_or(0, |(_, seed)| seed),
            stats: UpdateStats::default(),
        };
        let start = ignitions
            .iter()
            .map(|&(_, t)| t)
            .fold(f64::INFINITY, f64::min);
        model.spread_from(ignitions, if start.is_finite() { start } else { 0.0 });
        model
    }

    /// Arrival times under the present wind from the given burning cells, the search starting
    /// at `now_s`. The scenario's wind is the 20-ft wind; each cell's midflame wind is it
    /// times the wind adjustment factor of its fuel bed and canopy.
    fn spread_from(&mut self, burning: &[(Cell, f64)], now_s: f64) {
        let heading = self.wind.heading_rad();
        let cell_m = self.terrain.cell_size_m();
        let spotting = self.spotting.map(|params| Spotting {
            brands: Firebrands {
                params,
                wind_heading_rad: heading,
                wind20_mps: self.wind.speed_mps,
                fine_moisture: self.landscape.moisture.one_hour,
                cell_area_m2: cell_m * cell_m,
                seed: self.seed,
            },
            emit_after_s: now_s - EMBER_WINDOW_S,
            not_before_s: now_s,
        });
        // Spot fires already burning stay so; what had not caught fire is forecast anew.
        let before = std::mem::take(&mut self.spot_fires);
        let alight: Vec<u32> = before
            .into_iter()
            .filter(|&i| self.arrival_s.as_slice()[i as usize] <= now_s)
            .collect();
        // The last update's grid and tables are filled again, not allocated anew.
        let earlier = std::mem::replace(&mut self.arrival_s, Grid::new(0, 0, f64::INFINITY));
        let given = std::mem::take(&mut self.reached);
        let tables = std::mem::take(&mut self.tables);
        let scratch = &mut self.scratch;
        let (landscape, terrain, classes) = (&self.landscape, &*self.terrain, &*self.classes);
        let (wind_mps, ros_factor, horizon_s) =
            (self.wind.speed_mps, self.ros_factor, self.horizon_s);
        let (intensity, fire_type) = (
            self.intensity_kw_per_m.as_mut_slice(),
            self.fire_type.as_mut_slice(),
        );
        // Once the search is over, beside the time grid's filling: the intensity and fire type
        // of the cells reached (only the cells the last update reached hold a value: cleared
        // first), and the fire classes among them.
        let outcomes = |field: &mut RothermelField, reached: &[u32]| {
            field.stop_ahead();
            for &i in &given {
                if let Some(v) = intensity.get_mut(i as usize) {
                    *v = 0.0;
                }
                if let Some(v) = fire_type.get_mut(i as usize) {
                    *v = 0;
                }
            }
            field.outcomes_among(reached, |i, fire| {
                intensity[i as usize] = fire.fireline_kw_per_m;
                fire_type[i as usize] = fire_type_code(fire.fire_type);
            })
        };
        // The scope ends with the thread that computes classes ahead of the search.
        let (arrival, classes, field) = std::thread::scope(|scope| {
            let mut field = RothermelField::new(
                landscape,
                terrain,
                classes,
                &landscape.moisture,
                wind_mps,
                heading,
                ros_factor,
                spotting,
                tables,
            );
            field.compute_ahead(scope);
            let earlier = Some((earlier, given.as_slice()));
            let (arrival, classes) = arrival_into(
                &mut field,
                cell_m,
                burning,
                now_s,
                STENCIL,
                horizon_s,
                earlier,
                scratch,
                Some(outcomes),
            );
            // `outcomes` stopped the thread beside, for the scope to end.
            (arrival, classes.unwrap_or(0), field)
        });
        self.spot_fires = merge_ascending(&alight, &arrival.spot_fires);
        self.arrival_s = arrival.time_s;
        self.stats = UpdateStats {
            reached: arrival.reached.len(),
            classes,
            firebrands_landed: arrival.firebrands_landed,
        };
        self.reached = arrival.reached;
        let tables = field.into_tables();
        if self.keep_scratch {
            self.tables = tables;
        } else {
            self.scratch = SearchScratch::default();
        }
    }

    pub fn arrival_s(&self) -> &Grid<f64> {
        &self.arrival_s
    }

    pub fn intensity_kw_per_m(&self) -> &Grid<f32> {
        &self.intensity_kw_per_m
    }

    /// The fire type per cell reached by the last update ([`fire_type_code`]; 0 elsewhere).
    pub fn fire_types(&self) -> &Grid<u8> {
        &self.fire_type
    }

    /// Cells lit by spot fires, burning or forecast (row-major indices, ascending).
    pub fn spot_fires(&self) -> &[u32] {
        &self.spot_fires
    }

    /// What the last update of the arrival map did.
    pub fn last_update(&self) -> UpdateStats {
        self.stats
    }

    /// The arrival map again from everything burning at `now_s`, under `wind` (what a wind
    /// change does; public for the benchmark).
    pub fn respread(&mut self, now_s: f64, wind: Wind) {
        // Only the cells the last update reached have a time (a scan of the whole grid read
        // 8 MB on the default map); in row-major order, as a scan would give them.
        let times = self.arrival_s.as_slice();
        let mut burning: Vec<u32> = (self.reached.iter().copied())
            .filter(|&i| times.get(i as usize).is_some_and(|&t| t <= now_s))
            .collect();
        burning.sort_unstable();
        let width = self.arrival_s.width() as usize;
        let burning: Vec<(Cell, f64)> = (burning.into_iter())
            .map(|i| {
                let i = i as usize;
                let cell = Cell::new((i % width) as u32, (i / width) as u32);
                (cell, times[i])
            })
            .collect();
        self.wind = wind;
        self.spread_from(&burning, now_s);
    }
}

/// The union of two ascending lists, ascending, each index once.
fn merge_ascending(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(&x), Some(&y)) if x <= y => x,
            (Some(_), Some(&y)) => y,
            (Some(&x), None) => x,
            (None, Some(&y)) => y,
            (None, None) => break,
        };
        i += usize::from(a.get(i) == Some(&next));
        j += usize::from(b.get(j) == Some(&next));
        if out.last() != Some(&next) {
            out.push(next);
        }
    }
    out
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
            self.respread(now_s, wind);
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

    fn fire_types(&self) -> Option<&Grid<u8>> {
        Some(&self.fire_type)
    }

    fn spot_fires(&self) -> &[u32] {
        &self.spot_fires
    }

    fn forecast_member(&self, member: &MemberSpec) -> Box<dyn FireModel> {
        let mut m = self.clone();
        m.ros_factor = self.ros_factor * member.ros_factor;
        m.horizon_s = member.horizon_end_s;
        // The member's own firebrands: spotting is sampled like the rest of its fire.
        m.seed = member.seed;
        m.keep_scratch = false;
        // An impossible wind, so that the member's first step spreads anew from what burns then
        // under its own wind and spread factor.
        m.wind = Wind {
            speed_mps: -1.0,
            from_deg: 0.0,
        };
        Box::new(m)
    }

    fn boxed_clone(&self) -> Box<dyn FireModel> {
        Box::new(self.clone())
    }

    fn heap_bytes(&self) -> usize {
        // Fuel, canopy, terrain and classes are shared (`Arc`) by every copy.
        self.arrival_s.heap_bytes()
            + self.intensity_kw_per_m.heap_bytes()
            + self.fire_type.heap_bytes()
            + self.spot_fires.capacity() * size_of::<u32>()
            + self.reached.capacity() * size_of::<u32>()
            + self.tables.heap_bytes()
            + self.scratch.heap_bytes()
    }

    fn memory_per_cell(&self) -> MemoryPerCell {
        ROTHERMEL_MEMORY
    }
}

#[cfg(test)]
mod tests;
