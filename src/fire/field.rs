//! The Rothermel spread over a landscape as the arrival-time search reads it: computed for a
//! cell only when the search first reaches it, and once per class of fuel, canopy, slope and
//! aspect ([`super::classes`]; the wind is the same everywhere in one search), so that an
//! update touches only the cells the fire can reach within the horizon, and a cell whose class
//! is already computed costs a table lookup.
//!
//! Each class keeps its rate as the search reads it ([`CellRate`]: no trigonometry in the
//! search's inner loop), and the search keeps each cell's once it is asked. The columns the
//! search and the firebrands read at every cell (rate, whether it lofts) are kept apart from
//! the rest of a class's fire, so that they stay in cache. On a large map a thread beside the
//! search computes the classes ahead of the front ([`super::ahead`]); the field keeps what it
//! sends and hands its cells' rates to the search.

use std::thread::Scope;

use crate::fire::ahead::Ahead;
use crate::fire::behavior::FireContext;
pub use crate::fire::class_fire::ClassOutcome;
use crate::fire::class_fire::{ClassFire, ClassFires, FIRST_CLASS};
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
    spotting: Option<Spotting>,
    /// Every cell with a fuel model burns in this update (see [`SpreadField::bare_cells`]).
    fuel_always_burns: bool,
    /// The thread computing classes ahead of the front, if started, and the rates of cells it
    /// computed that the search has not yet taken.
    ahead: Option<Ahead>,
    computed_cells: Vec<(u32, CellRate)>,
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
            self.computed_cells.extend_from_slice(&computed.cells);
        }
        self.ahead = Some(ahead);
    }

    /// What the update reports of cell `i`, if the search asked for its spread (every cell it
    /// reached) and it burns.
    pub fn outcome(&self, i: usize) -> Option<ClassOutcome> {
        let k = self.fires.landscape_classes.class_of(i)?;
        ClassOutcome::unpacked(*self.tables.outcomes.get(k)?)
    }

    /// The fire classes among `cells` (row-major indices).
    pub fn classes_among(&self, cells: &[u32]) -> usize {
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

    fn computed_ahead(&mut self, out: &mut Vec<(u32, CellRate)>) {
        self.take_computed();
        out.append(&mut self.computed_cells);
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

    fn lofted(&mut self, i: usize, c: u32, t_s: f64) -> Option<Lofted> {
        if t_s < self.spotting?.emit_after_s {
            return None;
        }
        let k = c.checked_sub(FIRST_CLASS)? as usize;
        // Numbered in the order the classes were kept: dense, for the firebrands' table of
        // each class's jumps.
        let slot = self.tables.lofts.get(k)?.checked_sub(1)?;
        Some(Lofted {
            cell: i as u32,
            t_s,
            class: slot,
            lofting: *self.lofting.get(slot as usize)?,
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fire::firebrands::SpotParams;
    use crate::fire::landscape::{CanopyCell, CanopyLayers};
    use crate::fire::spread::{Stencil, arrival_in};
    use crate::grid::{Cell, Grid};

    /// A map large enough for a thread beside: grass and timber under canopies of their own,
    /// a road, on rough terrain (a class for most cells), in dry fuels.
    pub(crate) fn rough(side: u32) -> (Landscape, Heightfield) {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut random = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut fuel = Grid::new(side, side, 1u8);
        let mut canopy = CanopyLayers::open(side, side);
        let mut elevation = Grid::new(side, side, 0f32);
        for y in 0..side {
            for x in 0..side {
                let c = Cell::new(x, y);
                let r = random();
                if x > side / 3 {
                    fuel[c] = 165; // TU5
                    canopy.set(
                        c,
                        CanopyCell {
                            cover_pct: 40 + (r % 50) as u8,
                            height_dm: 150 + ((r >> 8) % 100) as u16,
                            base_height_dm: 10 + ((r >> 16) % 30) as u16,
                            bulk_density_cg_per_m3: 10 + ((r >> 24) % 20) as u16,
                        },
                    );
                }
                if y == side / 2 {
                    fuel[c] = 0;
                }
                elevation[c] = ((r >> 32) % 500) as f32 / 100.0 + x as f32 * 0.4;
            }
        }
        let mut landscape = Landscape::surface(fuel).with_canopy(Some(canopy));
        landscape.moisture = Moisture {
            one_hour: 0.03,
            ten_hour: 0.03,
            hundred_hour: 0.03,
            live_herb: 0.3,
            live_woody: 0.6,
        };
        (landscape, Heightfield::new(elevation, 30.0))
    }

    fn field<'a>(
        landscape: &'a Landscape,
        terrain: &'a Heightfield,
        classes: &'a LandscapeClasses,
    ) -> RothermelField<'a> {
        let cell_m = terrain.cell_size_m();
        let spotting = Spotting {
            brands: Firebrands {
                params: SpotParams::default(),
                wind_heading_rad: 1.2,
                wind20_mps: 7.0,
                fine_moisture: landscape.moisture.one_hour,
                cell_area_m2: cell_m * cell_m,
                seed: 3,
            },
            emit_after_s: f64::NEG_INFINITY,
            not_before_s: 0.0,
        };
        RothermelField::new(
            landscape,
            terrain,
            classes,
            &landscape.moisture,
            7.0,
            1.2,
            1.0,
            Some(spotting),
            ClassTables::default(),
        )
    }

    /// The thread beside gives a tile's cells and the eight tiles around it, each cell the
    /// rate the field gives it, each class once.
    #[test]
    fn the_thread_beside_computes_the_tiles_around_a_cell_as_the_field_does() {
        let (landscape, terrain) = rough(256);
        let classes = LandscapeClasses::of(&landscape, &terrain);
        let mut own = field(&landscape, &terrain, &classes);
        let beside = field(&landscape, &terrain, &classes);
        let (cells, class_count) = std::thread::scope(|scope| {
            let ahead = Ahead::spawn(scope, beside.fires, beside.context.clone(), 256, 256);
            let mut ahead = ahead;
            // Cell (85, 130) lies in tile (10, 16): tiles 9–11 × 15–17, cells 72–95 × 120–143.
            ahead.reached(85, 130);
            ahead.reached(86, 131); // the same tile: asked once
            let mut cells = Vec::new();
            let mut class_count = 0;
            for _ in 0..9 {
                let computed = ahead.wait().expect("a tile");
                class_count += computed.classes.len();
                for (k, fire) in &computed.classes {
                    assert_eq!(*fire, own.fires.fire(&mut own.context, *k as usize));
                }
                cells.extend(computed.cells);
            }
            (cells, class_count)
        });
        let mut indices: Vec<u32> = cells.iter().map(|&(i, _)| i).collect();
        indices.sort_unstable();
        let block: Vec<u32> = (120..144)
            .flat_map(|y| (72..96).map(move |x| y * 256 + x))
            .collect();
        assert_eq!(
            indices, block,
            "the 3 × 3 tiles around the cell, each cell once"
        );
        for &(i, rate) in &cells {
            assert_eq!(rate, own.rate(i as usize), "cell {i}");
        }
        let distinct = own.classes_among(&indices);
        assert_eq!(class_count, distinct, "each class computed once");
    }

    /// With the thread beside computing ahead, a search gives the same times, spot fires and
    /// outcomes, bit for bit, as the search computing every class itself.
    #[test]
    fn computing_ahead_changes_nothing_the_search_finds() {
        let (landscape, terrain) = rough(320);
        let classes = LandscapeClasses::of(&landscape, &terrain);
        let sources = [(Cell::new(60, 100), 0.0), (Cell::new(200, 250), 30.0)];
        let search = |ahead: bool| {
            std::thread::scope(|scope| {
                let mut f = field(&landscape, &terrain, &classes);
                if ahead {
                    f.compute_ahead(scope);
                    assert!(f.ahead.is_some(), "started");
                }
                let arrival = arrival_in(&mut f, 30.0, &sources, 0.0, Stencil::THIRTY_TWO, 5400.0);
                f.stop_ahead();
                let outcomes: Vec<Option<ClassOutcome>> = arrival
                    .reached
                    .iter()
                    .map(|&i| f.outcome(i as usize))
                    .collect();
                (arrival, outcomes)
            })
        };
        let (alone, alone_outcomes) = search(false);
        let (beside, beside_outcomes) = search(true);
        assert!(
            alone.reached.len() > 20_000,
            "{} reached",
            alone.reached.len()
        );
        assert!(!alone.spot_fires.is_empty(), "spot fires lit");
        let same_bits = |a: &Grid<f64>, b: &Grid<f64>| {
            a.as_slice()
                .iter()
                .zip(b.as_slice())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        };
        assert!(same_bits(&alone.time_s, &beside.time_s), "times differ");
        assert_eq!(alone.spot_fires, beside.spot_fires);
        assert_eq!(alone.firebrands_landed, beside.firebrands_landed);
        assert_eq!(alone.reached, beside.reached);
        assert_eq!(alone_outcomes, beside_outcomes);
    }

    /// The bare cells the field tells are exactly those whose rates are bare, at any moisture
    /// (soaked fuel keeps a vanishing rate: Rothermel's damping only nears zero), and a
    /// member whose rates are scaled to nothing tells none.
    #[test]
    fn bare_cells_told_are_the_bare_rates() {
        let mut fuel = Grid::new(8, 8, 1u8);
        fuel[Cell::new(3, 3)] = 0;
        fuel[Cell::new(5, 5)] = 10;
        fuel[Cell::new(6, 1)] = 165;
        let landscape = Landscape::surface(fuel);
        let terrain = Heightfield::flat(8, 8, 10.0);
        let classes = LandscapeClasses::of(&landscape, &terrain);
        for wet in [0.03, 0.08, 0.2, 0.6] {
            let moisture = Moisture {
                one_hour: wet,
                ten_hour: wet,
                hundred_hour: wet,
                live_herb: 3.0 * wet,
                live_woody: 3.0 * wet,
            };
            let mut field = RothermelField::new(
                &landscape,
                &terrain,
                &classes,
                &moisture,
                3.0,
                0.0,
                1.0,
                None,
                ClassTables::default(),
            );
            if let Some(bare) = field.bare_cells().cloned() {
                for i in 0..64 {
                    assert_eq!(
                        bare.get_index(i),
                        !field.rate(i).burns(),
                        "cell {i} at {wet}"
                    );
                }
            }
        }
        let told = |ros_factor: f64| -> Option<Vec<usize>> {
            let field = RothermelField::new(
                &landscape,
                &terrain,
                &classes,
                &Moisture::REFERENCE,
                3.0,
                0.0,
                ros_factor,
                None,
                ClassTables::default(),
            );
            field.bare_cells().map(|b| b.ones().collect())
        };
        assert_eq!(told(1.0), Some(vec![3 * 8 + 3]));
        assert_eq!(told(0.0), None, "rates scaled to nothing");
    }
}
