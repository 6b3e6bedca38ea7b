//! The fire classes of a landscape on its terrain: cells of the same fuel, canopy, slope class
//! and upslope-direction class burn alike under any wind, so each cell is given its class once,
//! when a fire model is made, and an update computes one fire per class it reaches.
//!
//! Classes: slope in steps of 1 % and upslope direction in steps of 2° (none on flat ground):
//! the head's direction is then within 1° and its rate within about 1 % of the cell's own. The
//! canopy is kept as it comes (LANDFIRE's integer units).
//!
//! Finding them reads every cell once and sorts the keys (in place, in parallel), a fraction of
//! a second on a 1024² map; an update then reads one class number per cell it reaches instead of the
//! fuel, the four canopy layers and the elevations around it.

use rayon::prelude::*;

use crate::fire::fuel_models;
use crate::fire::landscape::{CanopyCell, Landscape};
use crate::grid::{BitGrid, Cell};
use crate::terrain::Heightfield;

/// Slope class width, rise over run.
const SLOPE_STEP: f64 = 0.01;
/// Upslope direction class width, degrees.
const ASPECT_STEP_DEG: f64 = 2.0;

/// Classes are numbered tile by tile, tiles of 2^this cells a side: the tiles the thread
/// beside the search computes at a time ([`super::ahead`]). 16 × 16: in one process beside
/// 8 × 8 tiles (the dry what-ifs, the two in turn), 3.5 % less time and CPU over the 12 (fewer
/// tiles to name, hand over and look up; small updates compute more around the front for
/// nothing, on the thread beside); 4 × 4 took 9 % more, 32 × 32 as much as 8 × 8.
pub(crate) const TILE_SHIFT: u32 = 4;

/// Upslope direction classes: a key's `aspect` is below this.
pub const ASPECTS: u16 = (360.0 / ASPECT_STEP_DEG) as u16;

/// The upslope direction of upslope direction class `aspect`, radians clockwise from north.
pub fn aspect_heading_rad(aspect: u16) -> f64 {
    (f64::from(aspect) * ASPECT_STEP_DEG).to_radians()
}

/// What makes a class: the same fuel, canopy, slope class and upslope class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClassKey {
    pub fuel: u8,
    pub canopy: CanopyCell,
    /// Slope in steps of [`SLOPE_STEP`].
    pub slope: u16,
    /// Upslope direction (clockwise from north) in steps of [`ASPECT_STEP_DEG`]; 0 on flat ground.
    pub aspect: u16,
}

impl ClassKey {
    /// The key as one integer (its low 96 bits), for sorting.
    fn packed(&self) -> u128 {
        let c = self.canopy;
        u128::from(self.fuel)
            | u128::from(c.cover_pct) << 8
            | u128::from(c.height_dm) << 16
            | u128::from(c.base_height_dm) << 32
            | u128::from(c.bulk_density_cg_per_m3) << 48
            | u128::from(self.slope) << 64
            | u128::from(self.aspect) << 80
    }

    fn unpacked(k: u128) -> Self {
        let field = |shift: u32, bits: u32| (k >> shift) & ((1u128 << bits) - 1);
        ClassKey {
            fuel: field(0, 8) as u8,
            canopy: CanopyCell {
                cover_pct: field(8, 8) as u8,
                height_dm: field(16, 16) as u16,
                base_height_dm: field(32, 16) as u16,
                bulk_density_cg_per_m3: field(48, 16) as u16,
            },
            slope: field(64, 16) as u16,
            aspect: field(80, 16) as u16,
        }
    }

    /// The slope, rise over run.
    pub fn slope_fraction(&self) -> f64 {
        f64::from(self.slope) * SLOPE_STEP
    }

    /// The upslope direction, radians clockwise from north.
    pub fn upslope_heading_rad(&self) -> f64 {
        aspect_heading_rad(self.aspect)
    }
}

/// Each cell's class over a landscape.
#[derive(Clone, Debug, PartialEq)]
pub struct LandscapeClasses {
    /// Per cell, row-major: 0 where nothing burns (no fuel model), else 1 + the class's index.
    cell_class: Vec<u32>,
    keys: Vec<ClassKey>,
    /// The cells with no fuel model (class 0), a bit each: the search tests a long move's path
    /// with a few reads of these where every fuel burns ([`super::spread::SpreadField::bare_cells`]).
    no_fuel: BitGrid,
    /// The fuel numbers the classes hold, ascending, each once.
    fuels: Vec<u8>,
}

impl LandscapeClasses {
    /// The classes of `landscape` on `terrain` (the same size, under 2³² cells).
    pub fn of(landscape: &Landscape, terrain: &Heightfield) -> Self {
        let (w, h) = (
            landscape.fuel.width() as usize,
            landscape.fuel.height() as usize,
        );
        let cells = w * h;
        // Each cell's key (96 bits) above its index (32 bits) in one integer, so that sorting
        // (in place, in parallel) puts equal keys together, each key's cells in order; cells
        // with nothing to burn are u128::MAX and sort last. 16 bytes a cell while it lasts.
        let mut entries = vec![u128::MAX; cells];
        entries
            .par_chunks_mut(w.max(1))
            .enumerate()
            .for_each(|(y, row)| {
                for (x, e) in row.iter_mut().enumerate() {
                    if let Some(k) = key_of(landscape, terrain, Cell::new(x as u32, y as u32)) {
                        *e = k.packed() << 32 | (y * w + x) as u128;
                    }
                }
            });
        entries.par_sort_unstable();
        let burnable = entries.partition_point(|&e| e != u128::MAX);
        let entries = &entries[..burnable];
        // The distinct keys in key order, each with its first cell in the order of tiles;
        // then numbered in the order of those first cells, so that neighbouring cells' classes
        // lie near each other in an update's tables: a tile's, and the next tile's, together
        // (in row order alone, a tile's rows lay a map's row of classes apart, and nearly every
        // cell of a dry update's tile was a cache miss in each table).
        let starts: Vec<usize> = (0..entries.len())
            .filter(|&n| n == 0 || entries[n] >> 32 != entries[n - 1] >> 32)
            .collect();
        let tiles_wide = w.div_ceil(1 << TILE_SHIFT);
        let tile_order = |e: u128| {
            let i = e as u32 as usize;
            let (x, y) = (i % w, i / w);
            let tile = (y >> TILE_SHIFT) * tiles_wide + (x >> TILE_SHIFT);
            let mask = (1 << TILE_SHIFT) - 1;
            (tile << (2 * TILE_SHIFT) | (y & mask) << TILE_SHIFT | (x & mask)) as u64
        };
        let mut firsts: Vec<u64> = (starts.iter().enumerate())
            .map(|(group, &n)| {
                let end = starts.get(group + 1).copied().unwrap_or(entries.len());
                let first = entries[n..end].iter().map(|&e| tile_order(e)).min();
                first.unwrap_or(0) << 32 | group as u64
            })
            .collect();
        firsts.par_sort_unstable();
        let mut class_of_group = vec![0u32; starts.len()];
        let mut keys = Vec::with_capacity(starts.len());
        for (class, &f) in firsts.iter().enumerate() {
            let group = (f & u64::from(u32::MAX)) as usize;
            class_of_group[group] = class as u32 + 1;
            keys.push(ClassKey::unpacked(entries[starts[group]] >> 32));
        }
        let mut cell_class = vec![0u32; cells];
        for (group, &start) in starts.iter().enumerate() {
            let end = starts.get(group + 1).copied().unwrap_or(entries.len());
            for &e in &entries[start..end] {
                cell_class[e as u32 as usize] = class_of_group[group];
            }
        }
        let mut no_fuel = BitGrid::new(w as u32, h as u32);
        for (i, _) in cell_class.iter().enumerate().filter(|(_, c)| **c == 0) {
            no_fuel.set_index(i, true);
        }
        let mut fuels: Vec<u8> = keys.iter().map(|k| k.fuel).collect();
        fuels.sort_unstable();
        fuels.dedup();
        Self {
            cell_class,
            keys,
            no_fuel,
            fuels,
        }
    }

    /// The cells with no fuel model, a bit each.
    pub fn no_fuel(&self) -> &BitGrid {
        &self.no_fuel
    }

    /// The fuel numbers the classes hold, ascending, each once.
    pub fn fuels(&self) -> &[u8] {
        &self.fuels
    }

    /// The class of cell `i` (row-major index), as an index into [`Self::key`]; `None` where
    /// nothing burns.
    #[inline]
    pub fn class_of(&self, i: usize) -> Option<usize> {
        match self.cell_class[i] {
            0 => None,
            c => Some(c as usize - 1),
        }
    }

    pub fn key(&self, class: usize) -> ClassKey {
        self.keys[class]
    }

    /// Number of classes.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    pub fn heap_bytes(&self) -> usize {
        self.cell_class.capacity() * size_of::<u32>()
            + self.keys.capacity() * size_of::<ClassKey>()
            + self.no_fuel.heap_bytes()
            + self.fuels.capacity()
    }
}

/// The class key of `cell`; `None` where nothing burns.
fn key_of(landscape: &Landscape, terrain: &Heightfield, cell: Cell) -> Option<ClassKey> {
    let fuel = landscape.fuel[cell];
    fuel_models::by_number(fuel)?;
    let (gx, gy) = terrain.gradient(cell);
    let slope = (gx.hypot(gy) / SLOPE_STEP).round().clamp(0.0, 65_000.0) as u16;
    // The upslope direction clockwise from north (−y), as Heightfield::upslope_heading_rad.
    let aspect = if slope == 0 {
        0
    } else {
        ((gx.atan2(-gy).to_degrees() / ASPECT_STEP_DEG).round() as i64)
            .rem_euclid(i64::from(ASPECTS)) as u16
    };
    Some(ClassKey {
        fuel,
        canopy: landscape.canopy_at(cell),
        slope,
        aspect,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    /// Cells alike share a class, bare cells have none, and a slope or a canopy sets a class
    /// apart.
    #[test]
    fn alike_cells_share_a_class() {
        let (w, h) = (6u32, 4u32);
        let mut fuel = Grid::new(w, h, 1u8);
        fuel[Cell::new(0, 0)] = 0;
        let mut elevation = Grid::new(w, h, 0.0f32);
        for y in 0..h {
            for x in 4..w {
                elevation[Cell::new(x, y)] = 3.0 * (x - 3) as f32;
            }
        }
        let terrain = Heightfield::new(elevation, 10.0);
        let mut layers = crate::fire::landscape::CanopyLayers::open(w, h);
        layers.set(
            Cell::new(1, 3),
            CanopyCell {
                cover_pct: 50,
                height_dm: 150,
                base_height_dm: 20,
                bulk_density_cg_per_m3: 12,
            },
        );
        let landscape = Landscape::surface(fuel).with_canopy(Some(layers));
        let c = LandscapeClasses::of(&landscape, &terrain);
        let at = |x: u32, y: u32| c.class_of((y * w + x) as usize);
        assert_eq!(at(0, 0), None);
        let no_fuel: Vec<usize> = c.no_fuel().ones().collect();
        assert_eq!(no_fuel, vec![0], "the one cell without fuel");
        assert_eq!(c.fuels(), &[1]);
        assert_eq!(
            at(1, 0),
            Some(0),
            "numbered in the order of their first cells"
        );
        assert_eq!(at(1, 0), at(2, 2));
        assert_eq!(at(3, 0), Some(1));
        assert_ne!(at(1, 3), at(1, 0), "a canopy is its own class");
        assert_ne!(at(5, 1), at(1, 0), "a slope is its own class");
        let sloped = c.key(at(5, 1).expect("fuel"));
        assert!((sloped.slope_fraction() - 0.3).abs() < 1e-9, "{sloped:?}");
        // Rising eastwards: upslope is east.
        assert!((sloped.upslope_heading_rad() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(
            c.len(),
            4,
            "plain, canopy, the slope's foot (15 %), its face (30 %)"
        );
    }

    /// Classes are numbered tile by tile (the tiles in row order, each tile's cells in row
    /// order), by the first cell of each: a map whose every cell is a class of its own gives
    /// 0, 1, 2, … in that order, and a class met again in a later tile keeps its first number.
    #[test]
    fn classes_are_numbered_tile_by_tile() {
        let (w, h) = (19u32, 11u32);
        let side = 1u32 << TILE_SHIFT;
        let fuel = Grid::new(w, h, 1u8);
        let terrain = Heightfield::new(Grid::new(w, h, 0.0f32), 10.0);
        let mut layers = crate::fire::landscape::CanopyLayers::open(w, h);
        let canopy = |n: u32| CanopyCell {
            cover_pct: 50,
            height_dm: 100 + n as u16,
            base_height_dm: 20,
            bulk_density_cg_per_m3: 12,
        };
        for y in 0..h {
            for x in 0..w {
                layers.set(Cell::new(x, y), canopy(y * w + x));
            }
        }
        // The last cell takes the first cell's canopy: its class is the first's.
        layers.set(Cell::new(w - 1, h - 1), canopy(0));
        let landscape = Landscape::surface(fuel).with_canopy(Some(layers));
        let c = LandscapeClasses::of(&landscape, &terrain);
        let mut next = 0;
        for ty in 0..h.div_ceil(side) {
            for tx in 0..w.div_ceil(side) {
                for y in (ty * side)..((ty + 1) * side).min(h) {
                    for x in (tx * side)..((tx + 1) * side).min(w) {
                        let got = c.class_of((y * w + x) as usize);
                        if (x, y) == (w - 1, h - 1) {
                            assert_eq!(got, Some(0), "the first cell's canopy again");
                        } else {
                            assert_eq!(got, Some(next), "cell ({x}, {y})");
                            next += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(c.len(), next);
    }
}
