//! The Rothermel spread over a landscape as the arrival-time search reads it: computed for a
//! cell only when the search first reaches it, and once per class of fuel, canopy, slope and
//! aspect ([`super::classes`]; the wind is the same everywhere in one search), so that an
//! update touches only the cells the fire can reach within the horizon, and a cell whose class
//! is already computed costs a table lookup.
//!
//! Each class keeps its rate as the search reads it ([`CellRate`]: no trigonometry in the
//! search's inner loop), and the search keeps each cell's once it is asked. The columns the
//! search and the firebrands read at every cell (rate, whether it lofts) are kept apart from
//! the rest of a class's fire, so that they stay in cache.

use crate::fire::behavior::{FireContext, cell_fire_in};
use crate::fire::classes::{ClassKey, LandscapeClasses};
use crate::fire::crown::FireType;
use crate::fire::firebrands::{EmberSampler, Firebrands, Lofted, Lofting};
use crate::fire::fuel_models;
use crate::fire::landscape::Landscape;
use crate::fire::rothermel::Moisture;
use crate::fire::spread::{CellRate, CellSpread, SpreadField};
use crate::grid::BitGrid;
use crate::terrain::Heightfield;
use crate::units::{FT_PER_MIN_PER_MPS, M_PER_FT};

/// A class with nothing to burn.
const BARE: u32 = 1;
/// Slot of the first class.
const FIRST_CLASS: u32 = 2;

/// What an update reports of the cells of one class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassOutcome {
    /// The head fire's intensity (the crown fire's where crowns burn), kW/m.
    pub fireline_kw_per_m: f32,
    pub fire_type: FireType,
}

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

/// The spread of a landscape under one wind, computed as the search asks for it.
pub struct RothermelField<'a> {
    landscape: &'a Landscape,
    terrain: &'a Heightfield,
    context: FireContext,
    wind_heading_rad: f64,
    ros_factor: f64,
    /// Per class, what the update reports of its cells (all of a class's fire it keeps: a
    /// landscape may hold a class for nearly every cell, so 8 bytes here, not a
    /// [`crate::fire::behavior::CellFire`]'s 64).
    outcomes: Vec<ClassOutcome>,
    /// Each class's rate, with the class's slot as the search's class.
    rates: Vec<CellRate>,
    /// What each class lofts, where it lofts firebrands (its crowns burn, or surface fires spot).
    lofting: Vec<Option<Lofting>>,
    /// The landscape's classes, and this update's rate for each (its class the slot): all
    /// zero until reached, so the table comes zeroed from the allocator and one read serves a
    /// cell.
    landscape_classes: &'a LandscapeClasses,
    class_rates: Vec<[u32; 4]>,
    spotting: Option<Spotting>,
    /// Every cell with a fuel model burns in this update (see [`SpreadField::bare_cells`]).
    fuel_always_burns: bool,
}

impl<'a> RothermelField<'a> {
    /// `wind20_mps` towards `wind_heading_rad` (clockwise from north); `ros_factor` multiplies
    /// every rate (a forecast member's error).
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
        Self {
            landscape,
            terrain,
            context,
            wind_heading_rad,
            ros_factor,
            outcomes: Vec::new(),
            rates: Vec::new(),
            lofting: Vec::new(),
            landscape_classes,
            class_rates: vec![[0; 4]; landscape_classes.len()],
            spotting,
            fuel_always_burns,
        }
    }

    fn add_class(&mut self, key: ClassKey) -> u32 {
        let Some(fuel) = fuel_models::by_number(key.fuel) else {
            return BARE;
        };
        let slope = key.slope_fraction();
        let upslope = key.upslope_heading_rad();
        let fire = cell_fire_in(
            &mut self.context,
            fuel,
            key.canopy,
            self.wind_heading_rad - upslope,
            slope,
        );
        let head = upslope + fire.head_from_upslope_rad;
        let ros = fire.head_ros_mps * self.ros_factor;
        let e = fire.eccentricity();
        let id = self.outcomes.len() as u32 + FIRST_CLASS;
        let rate = CellRate::of(
            &CellSpread {
                head_ros_mps: ros,
                head_heading_rad: head,
                eccentricity: e,
            },
            id,
        );
        self.outcomes.push(ClassOutcome {
            fireline_kw_per_m: fire.fireline_kw_per_m as f32,
            fire_type: fire.fire_type,
        });
        self.rates.push(rate);
        let lofts = self
            .spotting
            .is_some_and(|s| fire.crowns_burn() || s.brands.params.surface_fire_spotting);
        self.lofting.push(lofts.then(|| Lofting {
            fireline_kw_per_m: fire.fireline_kw_per_m,
            heat_per_area_kj_per_m2: fire.heat_per_area_kj_per_m2,
            flame_length_m: fire.flame_length_m,
            // The cover downwind: the canopy, or the fuel bed.
            cover_height_m: if key.canopy.height_dm > 0 {
                f64::from(key.canopy.height_dm) / 10.0
            } else {
                fuel.depth_ft * M_PER_FT
            },
        }));
        id
    }

    /// What the update reports of cell `i`, if the search asked for its spread (every cell it
    /// reached) and it burns.
    pub fn outcome(&self, i: usize) -> Option<ClassOutcome> {
        let k = self.landscape_classes.class_of(i)?;
        let slot = self.class_rates.get(k)?[3].checked_sub(FIRST_CLASS)?;
        self.outcomes.get(slot as usize).copied()
    }

    /// Fire classes computed (each one Rothermel, and crown fire where crowns are).
    pub fn classes(&self) -> usize {
        self.outcomes.len()
    }
}

impl SpreadField for RothermelField<'_> {
    fn size(&self) -> (u32, u32) {
        (self.landscape.fuel.width(), self.landscape.fuel.height())
    }

    fn rate(&mut self, i: usize) -> CellRate {
        let Some(k) = self.landscape_classes.class_of(i) else {
            return CellRate::BARE;
        };
        match self.class_rates[k] {
            [0, ..] => {
                let c = self.add_class(self.landscape_classes.key(k));
                let r = match c.checked_sub(FIRST_CLASS) {
                    Some(slot) => self.rates[slot as usize],
                    None => CellRate::BARE,
                };
                self.class_rates[k] = [
                    r.inv_s_per_m.to_bits(),
                    r.e_east.to_bits(),
                    r.e_south.to_bits(),
                    r.class,
                ];
                r
            }
            [inv, east, south, class] => CellRate {
                inv_s_per_m: f32::from_bits(inv),
                e_east: f32::from_bits(east),
                e_south: f32::from_bits(south),
                class,
            },
        }
    }

    fn bare_cells(&self) -> Option<&BitGrid> {
        self.fuel_always_burns
            .then(|| self.landscape_classes.no_fuel())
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
        let k = c.checked_sub(FIRST_CLASS)?;
        Some(Lofted {
            cell: i as u32,
            t_s,
            class: k,
            lofting: self.lofting[k as usize]?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, Grid};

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
                &landscape, &terrain, &classes, &moisture, 3.0, 0.0, 1.0, None,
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
            );
            field.bare_cells().map(|b| b.ones().collect())
        };
        assert_eq!(told(1.0), Some(vec![3 * 8 + 3]));
        assert_eq!(told(0.0), None, "rates scaled to nothing");
    }
}
