//! The Rothermel spread over a landscape as the arrival-time search reads it: computed for a
//! cell only when the search first reaches it, and once per class of fuel, canopy, slope and
//! aspect ([`super::classes`]; the wind is the same everywhere in one search), so that an
//! update touches only the cells the fire can reach within the horizon, and a cell whose class
//! is already computed costs a table lookup.
//!
//! Each class keeps its rate as the search reads it ([`CellRate`]: no trigonometry in the
//! search's inner loop, and a flag in its class where it lofts), and the search keeps each
//! cell's once it is asked. The column the search reads at every cell (the rate) is kept apart
//! from the rest of a class's fire, so that it stays in cache; each class's lofting is also
//! given once to the thread that draws the firebrands ([`SpreadField::new_loftings`]). On a
//! large map a thread beside the search computes the classes ahead of the front
//! ([`super::ahead`]); the field keeps what it sends and hands its cells' rates to the search.

use std::thread::Scope;

use crate::fire::ahead::Ahead;
use crate::fire::behavior::FireContext;
pub use crate::fire::class_fire::ClassOutcome;
use crate::fire::class_fire::{ClassFire, ClassFires};
use crate::fire::classes::LandscapeClasses;
use crate::fire::firebrands::{EmberSampler, Firebrands, Lofted, Lofting};
use crate::fire::fuel_models;
use crate::fire::landscape::Landscape;
use crate::fire::rothermel::Moisture;
use crate::fire::spread::{CellRate, SpreadField};
use crate::grid::BitGrid;
use crate::terrain::Heightfield;
use crate::units::FT_PER_MIN_PER_MPS;

/// Firebrands, when the run spots.
#[derive(Clone, Copy, Debug)]
pub struct Spotting {
    pub brands: Firebrands,
    /// Cells that caught fire before this time loft nothing (their firebrands were lofted in
    /// an earlier search, or they have burned out).
    pub emit_after_s: f64,
    /// No spot fire is lit before this time (the search's start).
    pub not_before_s: f64,
}

/// Below this many cells a search is too short for a thread beside it to get ahead.
const MIN_CELLS_AHEAD: usize = 1 << 16;

/// An update's rate of each landscape class (zero until computed), so that one read serves a
/// cell; with what the update reports of its cells ([`ClassOutcome::packed`], zero: none) and
/// where it lofts, 1 + its index in the field's lofting (all of a class's fire kept: a
/// landscape may hold a class for nearly every cell, so 28 bytes each, not a
/// [`crate::fire::behavior::CellFire`]'s 64). A model keeps them from one update to the next
/// and clears only the classes it filled: new zeroed tables cost a page fault for each page
/// the update touches (the classes reached lie all over them: some 2 000 faults in a dry
/// update).
#[derive(Default)]
pub struct ClassTables {
    class_rates: Vec<[u32; 4]>,
    outcomes: Vec<u64>,
    lofts: Vec<u32>,
    /// The classes filled, in the order kept.
    kept: Vec<u32>,
}

impl ClassTables {
    /// The tables for `n` classes, all zero: these cleared where filled, or new ones.
    fn zeroed(mut self, n: usize) -> Self {
        if self.class_rates.len() != n {
            return ClassTables {
                class_rates: vec![[0; 4]; n],
                outcomes: vec![0; n],
                lofts: vec![0; n],
                kept: Vec::new(),
            };
        }
        for &k in &self.kept {
            let k = k as usize;
            self.class_rates[k] = [0; 4];
            self.outcomes[k] = 0;
            self.lofts[k] = 0;
        }
        self.kept.clear();
        self
    }

    pub(crate) fn heap_bytes(&self) -> usize {
        self.class_rates.capacity() * size_of::<[u32; 4]>()
            + self.outcomes.capacity() * size_of::<u64>()
            + (self.lofts.capacity() + self.kept.capacity()) * size_of::<u32>()
    }
}

/// A copy starts with tables of its own (a forecast member's model is a copy).
impl Clone for ClassTables {
    fn clone(&self) -> Self {
        ClassTables::default()
    }
}

impl std::fmt::Debug for ClassTables {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ClassTables({} classes)", self.class_rates.len())
    }
}

/// The spread of a landscape under one wind, computed as the search asks for it.
pub struct RothermelField<'a> {
    landscape: &'a Landscape,
    terrain: &'a Heightfield,
    fires: ClassFires<'a>,
    context: FireContext,
    tables: ClassTables,
    lofting: Vec<Lofting>,
    /// The loftings of the classes kept since the search last asked (landscape class,
    /// lofting), for the firebrands' thread.
    fresh_loftings: Vec<(u32, Lofting)>,
    spotting: Option<Spotting>,
    /// Every cell with a fuel model burns in this update (see [`SpreadField::bare_cells`]).
    fuel_always_burns: bool,
    /// The thread computing classes ahead of the front, if started, and the rates of cells it
    /// computed that the search has not yet taken.
    ahead: Option<Ahead>,
    computed_cells: Vec<Vec<(u32, CellRate)>>,
}

impl<'a> RothermelField<'a> {
    /// `wind20_mps` towards `wind_heading_rad` (clockwise from north); `ros_factor` multiplies
    /// every rate (a forecast member's error); `tables`: an earlier update's, to fill again
    /// ([`ClassTables::default`] for new ones).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        landscape: &'a Landscape,
        terrain: &'a Heightfield,
        landscape_classes: &'a LandscapeClasses,
        moisture: &'a Moisture,
        wind20_mps: f64,
        wind_heading_rad: f64,
        ros_factor: f64,
        spotting: Option<Spotting>,
        tables: ClassTables,
    ) -> Self {
        let mut context = FireContext::new(
            *moisture,
            landscape.foliar_moisture,
            wind20_mps.max(0.0) * FT_PER_MIN_PER_MPS,
        );
        // A rate is bare where nothing spreads: a cell's rate is its fuel's times positive
        // factors, so whether it burns is its fuel's (checked on each fuel's bed, a few).
        let fuel_always_burns = ros_factor > 0.0
            && ros_factor.is_finite()
            && landscape_classes.fuels().iter().all(|&f| {
                fuel_models::by_number(f).is_some_and(|fuel| context.fuel_always_burns(fuel))
            });
        let n = landscape_classes.len();
        Self {
            landscape,
            terrain,
            fires: ClassFires::new(
                landscape_classes,
                wind_heading_rad,
                ros_factor,
                spotting.map(|s| s.brands.params.surface_fire_spotting),
            ),
            context,
            tables: tables.zeroed(n),
            lofting: Vec::new(),
            fresh_loftings: Vec::new(),
            spotting,
            fuel_always_burns,
            ahead: None,
            computed_cells: Vec::new(),
        }
    }

    /// Starts a thread in `scope` that computes classes ahead of the front (where the map is
    /// large enough for it to pay, and a second core is there). The field must be dropped, or
    /// [`Self::stop_ahead`] called, for the scope to end.
    pub fn compute_ahead<'scope>(&mut self, scope: &'scope Scope<'scope, 'a>) {
        let (w, h) = self.size();
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        // Inside a pool (a forecast's members) the cores are already busy, and the tiles it
        // computes around the front would be work added.
        let in_pool = rayon::current_thread_index().is_some();
        if self.ahead.is_none()
            && cores >= 2
            && !in_pool
            && w as usize * h as usize >= MIN_CELLS_AHEAD
        {
            self.ahead = Some(Ahead::spawn(scope, self.fires, self.context.clone(), w, h));
        }
    }

    /// Stops the thread beside, if any (it ends after the tile it is on).
    pub fn stop_ahead(&mut self) {
        self.ahead = None;
    }

    /// Keeps a class's fire, unless already kept (by whichever thread computed it first).
    fn keep(&mut self, k: usize, fire: &ClassFire) {
        let t = &mut self.tables;
        if t.class_rates[k][0] != 0 {
            return;
        }
        t.class_rates[k] = fire.rate.bits();
        t.kept.push(k as u32);
        if let Some(o) = fire.outcome {
            t.outcomes[k] = o.packed();
        }
        if let Some(l) = fire.lofting {
            self.lofting.push(l);
            t.lofts[k] = self.lofting.len() as u32;
            self.fresh_loftings.push((k as u32, l));
        }
    }

    /// The class tables, for the next update to fill again.
    pub(crate) fn into_tables(self) -> ClassTables {
        self.tables
    }

    /// Keeps what the thread beside has computed, its cells' rates until the search takes them.
    fn take_computed(&mut self) {
        let Some(ahead) = self.ahead.take() else {
            return;
        };
        for computed in ahead.computed() {
            for (k, fire) in &computed.classes {
                self.keep(*k as usize, fire);
            }
            // Kept as sent (no copy), until the search takes them.
            self.computed_cells.push(computed.cells);
        }
        self.ahead = Some(ahead);
    }

    /// What the update reports of cell `i`, if the search asked for its spread (every cell it
    /// reached) and it burns.
    pub fn outcome(&self, i: usize) -> Option<ClassOutcome> {
        let k = self.fires.landscape_classes.class_of(i)?;
        ClassOutcome::unpacked(*self.tables.outcomes.get(k)?)
    }

    /// [`Self::outcome`] of each of `cells` (row-major indices) that has one, given to `each`
    /// with its cell; and the number of fire classes among them (one pass: each cell's class is
    /// read once).
    pub fn outcomes_among(&self, cells: &[u32], mut each: impl FnMut(u32, ClassOutcome)) -> usize {
        let classes = self.fires.landscape_classes;
        let mut seen = BitGrid::new(classes.len() as u32, 1);
        let mut count = 0;
        for &i in cells {
            let Some(k) = classes.class_of(i as usize) else {
                continue;
            };
            if !seen.get_index(k) {
                seen.set_index(k, true);
                count += 1;
            }
            let packed = self.tables.outcomes.get(k).copied().unwrap_or(0);
            if let Some(outcome) = ClassOutcome::unpacked(packed) {
                each(i, outcome);
            }
        }
        count
    }

    /// The fire classes among `cells` (row-major indices), counted alone: the tests' check of
    /// [`Self::outcomes_among`]'s count.
    #[cfg(test)]
    pub(crate) fn classes_among(&self, cells: &[u32]) -> usize {
        let classes = self.fires.landscape_classes;
        let mut seen = BitGrid::new(classes.len() as u32, 1);
        let mut count = 0;
        for k in cells.iter().filter_map(|&i| classes.class_of(i as usize)) {
            if !seen.get_index(k) {
                seen.set_index(k, true);
                count += 1;
            }
        }
        count
    }
}

impl SpreadField for RothermelField<'_> {
    fn size(&self) -> (u32, u32) {
        (self.landscape.fuel.width(), self.landscape.fuel.height())
    }

    fn rate(&mut self, i: usize) -> CellRate {
        let Some(k) = self.fires.landscape_classes.class_of(i) else {
            return CellRate::BARE;
        };
        if self.tables.class_rates[k][0] == 0 {
            // Perhaps computed beside meanwhile; if not, here.
            self.take_computed();
            if self.tables.class_rates[k][0] == 0 {
                let fire = self.fires.fire(&mut self.context, k);
                self.keep(k, &fire);
            }
        }
        CellRate::from_bits(self.tables.class_rates[k])
    }

    #[inline]
    fn reached(&mut self, _i: usize, x: u32, y: u32) {
        if let Some(ahead) = self.ahead.as_mut() {
            ahead.reached(x, y);
        }
    }

    fn computed_ahead(&mut self, mut keep: impl FnMut(u32, CellRate)) {
        self.take_computed();
        for cells in self.computed_cells.drain(..) {
            for (j, r) in cells {
                keep(j, r);
            }
        }
    }

    fn bare_cells(&self) -> Option<&BitGrid> {
        self.fuel_always_burns
            .then(|| self.fires.landscape_classes.no_fuel())
    }

    fn straight_time_s(&mut self, rate: &CellRate, east_m: f64, south_m: f64) -> f64 {
        // A cell's rate is its class's, so the line needs no look-up in the classes' table.
        if !rate.burns() {
            return f64::INFINITY;
        }
        let along_e = east_m * f64::from(rate.e_east) + south_m * f64::from(rate.e_south);
        (east_m.hypot(south_m) - along_e) * f64::from(rate.inv_s_per_m)
    }

    fn ember_sampler(&self) -> Option<EmberSampler> {
        let spotting = self.spotting?;
        let (width, height) = self.size();
        Some(EmberSampler {
            brands: spotting.brands,
            width,
            height,
            cell_size_m: self.terrain.cell_size_m(),
            not_before_s: spotting.not_before_s,
        })
    }

    fn lofting_class_bits(&self) -> u32 {
        self.fires.lofting_bits()
    }

    fn lofted(&mut self, i: usize, c: u32, t_s: f64) -> Option<Lofted> {
        if t_s < self.spotting?.emit_after_s || c & self.fires.lofting_bits() == 0 {
            return None;
        }
        let k = self.fires.landscape_class(c)?;
        // Flagged, the class lofts; else its table says so.
        let lofts = self.fires.lofting_bits() != u32::MAX
            || self.tables.lofts.get(k as usize).is_some_and(|&l| l != 0);
        lofts.then_some(Lofted {
            cell: i as u32,
            t_s,
            class: k,
        })
    }

    fn new_loftings(&mut self, out: &mut Vec<(u32, Lofting)>) {
        out.append(&mut self.fresh_loftings);
    }

    fn lofting_of(&self, k: u32) -> Option<(u32, Lofting)> {
        // Numbered in the order the classes were kept: dense, for the firebrands' table of
        // each class's jumps.
        let slot = self.tables.lofts.get(k as usize)?.checked_sub(1)?;
        Some((slot, *self.lofting.get(slot as usize)?))
    }
}

#[cfg(test)]
pub(crate) mod tests;
