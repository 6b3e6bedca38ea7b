//! The Rothermel spread over a landscape as the arrival-time search reads it: computed for a
//! cell only when the search first reaches it, and once per class of fuel, canopy, slope and
//! aspect (the wind is the same everywhere in one search), so that an update touches only the
//! cells the fire can reach within the horizon and most of them cost a table lookup.
//!
//! Classes: slope in steps of 1 % and upslope direction in steps of 2° (none on flat ground):
//! the head's direction is then within 1° and its rate within about 1 % of the cell's own.
//! Each class keeps its slowness along every stencil move, so the search's inner loop does no
//! trigonometry.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::fire::behavior::{CellFire, FireContext, cell_fire_in};
use crate::fire::firebrands::{Firebrands, Jumps, Lofting};
use crate::fire::fuel_models;
use crate::fire::landscape::{CanopyCell, Landscape};
use crate::fire::rothermel::Moisture;
use crate::fire::spread::SpreadField;
use crate::grid::Cell;
use crate::terrain::Heightfield;
use crate::units::{FT_PER_MIN_PER_MPS, M_PER_FT};

/// Slope class width, rise over run.
const SLOPE_STEP: f64 = 0.01;
/// Aspect class width, degrees.
const ASPECT_STEP_DEG: f64 = 2.0;
/// A cell not yet reached by the search (zero, so that the slots come zeroed from the
/// allocator and a short update touches only the pages it reaches).
const UNSET: u32 = 0;
/// A cell with nothing to burn.
const BARE: u32 = 1;
/// Slot of the first class.
const FIRST_CLASS: u32 = 2;

/// A fire class: the same fuel, canopy, slope class and aspect class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Key {
    fuel: u8,
    canopy: CanopyCell,
    slope: u16,
    aspect: u16,
}

/// A small multiplicative hasher: the keys are a few integers, and the default SipHash would
/// cost more than the lookup saves.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u8(&mut self, n: u8) {
        self.write_u64(u64::from(n));
    }
    fn write_u16(&mut self, n: u16) {
        self.write_u64(u64::from(n));
    }
    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(5) ^ n).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// One class's fire.
#[derive(Clone, Debug)]
struct Class {
    fire: CellFire,
    rate: Rate,
    /// The firebrands it lofts (computed when it first lofts): `Some(None)` for none.
    jumps: Option<Option<Jumps>>,
}

/// How fast fire crosses a cell in any direction, compact and kept per cell in grid order (the
/// search reads its neighbours' at every move): a straight run of length L at angle ψ from the
/// head takes `L (1 − e cos ψ) / (R (1 − e))`. All zeros: not yet computed; `inv` below zero:
/// it does not burn.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rate {
    /// `1 / (R (1 − e))`, s/m, R the head rate times the member's factor.
    inv: f32,
    eccentricity: f32,
    /// The head's unit vector (east, south).
    head_east: f32,
    head_south: f32,
}

impl Rate {
    fn from_array([inv, eccentricity, head_east, head_south]: [f32; 4]) -> Self {
        Rate {
            inv,
            eccentricity,
            head_east,
            head_south,
        }
    }

    fn to_array(self) -> [f32; 4] {
        [self.inv, self.eccentricity, self.head_east, self.head_south]
    }

    const BARE: Rate = Rate {
        inv: -1.0,
        eccentricity: 0.0,
        head_east: 0.0,
        head_south: 0.0,
    };

    /// Slowness along the unit vector (east, south), s/m.
    #[inline]
    fn slowness(&self, east: f32, south: f32) -> f64 {
        f64::from(
            self.inv
                * (1.0 - self.eccentricity * (east * self.head_east + south * self.head_south)),
        )
    }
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
    /// Unit vectors (east, south) of the stencil's moves.
    moves: Vec<(f32, f32)>,
    slot: Vec<u32>,
    /// Each cell's [`Rate`] as plain floats: zeroed by the allocator, untouched pages stay free.
    rates: Vec<[f32; 4]>,
    classes: Vec<Class>,
    keys: HashMap<Key, u32, BuildHasherDefault<KeyHasher>>,
    spotting: Option<Spotting>,
    landings: Vec<(f64, f64, f64)>,
    landed: usize,
}

impl<'a> RothermelField<'a> {
    /// `wind20_mps` towards `wind_heading_rad` (clockwise from north); `ros_factor` multiplies
    /// every rate (a forecast member's error); `headings` are the stencil's moves.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        landscape: &'a Landscape,
        terrain: &'a Heightfield,
        moisture: &'a Moisture,
        wind20_mps: f64,
        wind_heading_rad: f64,
        ros_factor: f64,
        headings: Vec<f64>,
        spotting: Option<Spotting>,
    ) -> Self {
        let cells = landscape.fuel.as_slice().len();
        Self {
            landscape,
            terrain,
            context: FireContext::new(
                *moisture,
                landscape.foliar_moisture,
                wind20_mps.max(0.0) * FT_PER_MIN_PER_MPS,
            ),
            wind_heading_rad,
            ros_factor,
            moves: headings
                .iter()
                .map(|h| (h.sin() as f32, -h.cos() as f32))
                .collect(),
            slot: vec![UNSET; cells],
            rates: vec![[0.0; 4]; cells],
            classes: Vec::new(),
            keys: HashMap::default(),
            spotting,
            landings: Vec::new(),
            landed: 0,
        }
    }

    /// The class of cell `i`, computing it on first use; `BARE` where nothing burns.
    fn class_of(&mut self, i: usize) -> u32 {
        let s = self.slot[i];
        if s != UNSET {
            return s;
        }
        let fuel = self.landscape.fuel.as_slice()[i];
        let cell = self.landscape.fuel.cell_at(i);
        let class = match fuel_models::by_number(fuel) {
            None => BARE,
            Some(_) => {
                let slope = self.terrain.slope_fraction(cell);
                let slope_class = (slope / SLOPE_STEP).round().clamp(0.0, 65_000.0) as u16;
                let aspect = if slope_class == 0 {
                    0
                } else {
                    ((self.terrain.upslope_heading_rad(cell).to_degrees() / ASPECT_STEP_DEG).round()
                        as i64)
                        .rem_euclid((360.0 / ASPECT_STEP_DEG) as i64) as u16
                };
                let key = Key {
                    fuel,
                    canopy: self.landscape.canopy_at(cell),
                    slope: slope_class,
                    aspect,
                };
                match self.keys.get(&key) {
                    Some(&c) => c,
                    None => self.add_class(key),
                }
            }
        };
        self.slot[i] = class;
        self.rates[i] = if class == BARE {
            Rate::BARE
        } else {
            self.classes[(class - FIRST_CLASS) as usize].rate
        }
        .to_array();
        class
    }

    /// The rate of cell `i`, computing its class on first use.
    #[inline]
    fn rate(&mut self, i: usize) -> Rate {
        let r = Rate::from_array(self.rates[i]);
        if r.inv != 0.0 {
            return r;
        }
        self.class_of(i);
        Rate::from_array(self.rates[i])
    }

    fn class_at_slot(&self, slot: u32) -> &Class {
        &self.classes[(slot - FIRST_CLASS) as usize]
    }

    fn add_class(&mut self, key: Key) -> u32 {
        let Some(fuel) = fuel_models::by_number(key.fuel) else {
            return BARE;
        };
        let slope = f64::from(key.slope) * SLOPE_STEP;
        let upslope = (f64::from(key.aspect) * ASPECT_STEP_DEG).to_radians();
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
        let rate = if ros > 0.0 {
            Rate {
                inv: (1.0 / (ros * (1.0 - e))) as f32,
                eccentricity: e as f32,
                head_east: head.sin() as f32,
                head_south: -head.cos() as f32,
            }
        } else {
            Rate::BARE
        };
        let id = self.classes.len() as u32 + FIRST_CLASS;
        self.classes.push(Class {
            fire,
            rate,
            jumps: None,
        });
        self.keys.insert(key, id);
        id
    }

    /// The fire of every cell the search reached, by cell index.
    pub fn reached(&self) -> impl Iterator<Item = (usize, &CellFire)> {
        self.slot
            .iter()
            .enumerate()
            .filter(|&(_, &s)| s >= FIRST_CLASS)
            .map(|(i, &s)| (i, &self.classes[(s - FIRST_CLASS) as usize].fire))
    }

    /// Distinct fire classes computed (each one Rothermel, and crown fire where crowns are).
    pub fn classes(&self) -> usize {
        self.classes.len()
    }

    /// Firebrands that landed on the map and lit (whether or not the fire had got there first).
    pub fn landed(&self) -> usize {
        self.landed
    }
}

impl SpreadField for RothermelField<'_> {
    fn size(&self) -> (u32, u32) {
        (self.landscape.fuel.width(), self.landscape.fuel.height())
    }

    #[inline]
    fn burns(&mut self, i: usize) -> bool {
        self.rate(i).inv > 0.0
    }

    #[inline]
    fn slowness(&mut self, i: usize, k: usize) -> f64 {
        let r = self.rate(i);
        if r.inv <= 0.0 {
            return f64::INFINITY;
        }
        let (east, south) = self.moves[k];
        r.slowness(east, south)
    }

    fn class(&mut self, i: usize) -> Option<u32> {
        let c = self.class_of(i);
        (c >= FIRST_CLASS).then_some(c)
    }

    fn straight_time_s(&mut self, class: u32, east_m: f64, south_m: f64) -> f64 {
        let Some(c) = class
            .checked_sub(FIRST_CLASS)
            .and_then(|k| self.classes.get(k as usize))
        else {
            return f64::INFINITY;
        };
        let r = c.rate;
        if r.inv <= 0.0 {
            return f64::INFINITY;
        }
        let along = east_m * f64::from(r.head_east) + south_m * f64::from(r.head_south);
        (east_m.hypot(south_m) - f64::from(r.eccentricity) * along) * f64::from(r.inv)
    }

    fn embers(&mut self, i: usize, t_s: f64, out: &mut Vec<(usize, f64)>) {
        let Some(spotting) = self.spotting else {
            return;
        };
        if t_s < spotting.emit_after_s {
            return;
        }
        let c = self.class_of(i);
        if c < FIRST_CLASS {
            return;
        }
        let fire = self.class_at_slot(c).fire;
        if !(fire.crowns_burn() || spotting.brands.params.surface_fire_spotting) {
            return;
        }
        let cell = self.landscape.fuel.cell_at(i);
        let k = (c - FIRST_CLASS) as usize;
        let jumps = match self.classes[k].jumps {
            Some(j) => j,
            None => {
                let canopy = self.landscape.canopy_at(cell);
                let cover_height_m = if canopy.height_dm > 0 {
                    f64::from(canopy.height_dm) / 10.0
                } else {
                    fuel_models::by_number(self.landscape.fuel.as_slice()[i])
                        .map_or(0.0, |f| f.depth_ft * M_PER_FT)
                };
                let j = spotting.brands.jumps(&Lofting {
                    fireline_kw_per_m: fire.fireline_kw_per_m,
                    heat_per_area_kj_per_m2: fire.heat_per_area_kj_per_m2,
                    flame_length_m: fire.flame_length_m,
                    cover_height_m,
                });
                self.classes[k].jumps = Some(j);
                j
            }
        };
        let Some(jumps) = jumps else {
            return;
        };
        self.landings.clear();
        let mut landings = std::mem::take(&mut self.landings);
        spotting.brands.landings_from(i, &jumps, &mut landings);
        let cell_m = self.terrain.cell_size_m();
        let (w, h) = self.size();
        for &(east, south, delay) in &landings {
            let x = (f64::from(cell.x) + 0.5 + east / cell_m).floor();
            let y = (f64::from(cell.y) + 0.5 + south / cell_m).floor();
            if x < 0.0 || y < 0.0 || x >= f64::from(w) || y >= f64::from(h) {
                continue;
            }
            let j = Cell::new(x as u32, y as u32);
            let j = self.landscape.fuel.index(j);
            if j == i {
                continue;
            }
            self.landed += 1;
            out.push((j, (t_s + delay).max(spotting.not_before_s)));
        }
        self.landings = landings;
    }
}
