//! The embedded default scene: a deterministic mountain landscape with its roads and fuels.
//!
//! - Terrain: fractal value noise (six octaves) with a ridged component, 200–1600 m.
//! - Towns: the lowest points of a 3×3 partition of the map, valleys all.
//! - Main roads (good): a minimum spanning tree of the towns, each edge routed by least cost
//!   where steepness costs a lot, so they follow valleys. Tracks (bad): a few more town links
//!   routed where steepness costs little, so they climb over the slopes.
//! - Fuel (standard model numbers; 0 does not burn): grass in the valleys, brush and chaparral
//!   on the mid slopes (chaparral where steep), timber higher up, bare rock on the tops; roads
//!   are fuel breaks.
//! - Ignitions on mid slopes, and a start and goal in two far-apart towns.

use std::collections::BinaryHeap;

use crate::fire::landscape::{CanopyCell, CanopyLayers};
use crate::grid::{Cell, Grid};
use crate::queue::Smallest;
use crate::rng::{Rng as _, seeded};
use crate::roads::demo::draw_line_4;
use crate::roads::{RoadClass, RoadMap};
use crate::terrain::Heightfield;

/// Side of the default scene, cells.
pub const DEFAULT_SIZE: u32 = 1024;
/// The smallest and largest generated scenes, cells a side (a larger one takes minutes and
/// gigabytes to make; real areas come from files).
pub const MIN_SIZE: u32 = 64;
pub const MAX_SIZE: u32 = 4096;
/// Cell size of the default scene: 10 m, a 10 km square.
pub const DEFAULT_CELL_SIZE_M: f64 = 10.0;

/// What the generator makes.
#[derive(Clone, Debug)]
pub struct GeneratedScene {
    pub map: RoadMap,
    pub terrain: Heightfield,
    /// Standard fuel model number per cell; 0 where nothing burns.
    pub fuel: Grid<u8>,
    /// Canopy over the timber (fuel models 10 and 8); open elsewhere.
    pub canopy: CanopyLayers,
    pub towns: Vec<Cell>,
    pub ignitions: Vec<Cell>,
    pub start: Cell,
    pub goal: Cell,
}

/// Smooth value noise: random values on the integer points of a lattice, blended smoothly
/// between them. The values are drawn once, row by row, from a seeded stream.
struct ValueNoise {
    /// Lattice points a side.
    side: usize,
    values: Vec<f64>,
}

impl ValueNoise {
    /// Noise over `[0, extent]²` in lattice units.
    fn new(seed: u64, extent: f64) -> Self {
        let side = extent.ceil() as usize + 2;
        let mut rng = seeded(seed);
        let values = (0..side * side).map(|_| rng.random::<f64>()).collect();
        Self { side, values }
    }

    fn at(&self, ix: usize, iy: usize) -> f64 {
        let (ix, iy) = (ix.min(self.side - 1), iy.min(self.side - 1));
        self.values[iy * self.side + ix]
    }

    /// The noise at (`x`, `y`) ≥ 0, lattice units: in [0, 1].
    fn sample(&self, x: f64, y: f64) -> f64 {
        let (ix, iy) = (x.floor() as usize, y.floor() as usize);
        let (fx, fy) = (x - x.floor(), y - y.floor());
        let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
        let (sx, sy) = (smooth(fx), smooth(fy));
        let a = self.at(ix, iy) + (self.at(ix + 1, iy) - self.at(ix, iy)) * sx;
        let b = self.at(ix, iy + 1) + (self.at(ix + 1, iy + 1) - self.at(ix, iy + 1)) * sx;
        a + (b - a) * sy
    }
}

fn terrain(size: u32, cell_size_m: f64, seed: u64) -> Heightfield {
    const OCTAVES: u64 = 6;
    const BASE_FREQUENCY: f64 = 1.0 / 256.0;
    let octaves: Vec<(ValueNoise, f64)> = (0..OCTAVES)
        .map(|octave| {
            let freq = BASE_FREQUENCY * f64::from(1u32 << octave);
            (
                ValueNoise::new(seed.wrapping_add(octave), f64::from(size) * freq),
                freq,
            )
        })
        .collect();
    let cells = (0..size * size)
        .map(|i| {
            let (x, y) = (f64::from(i % size), f64::from(i / size));
            let mut fbm = 0.0;
            let mut ridge = 0.0;
            let mut amp = 1.0;
            for (noise, freq) in &octaves {
                let n = noise.sample(x * freq, y * freq);
                fbm += amp * n;
                ridge += amp * (1.0 - (2.0 * n - 1.0).abs());
                amp *= 0.5;
            }
            // Both sums lie in [0, 1.97]; mix and map onto 200–1600 m.
            let t = (0.55 * fbm + 0.45 * ridge) / 1.97;
            (200.0 + 1400.0 * t.clamp(0.0, 1.0).powf(1.3)) as f32
        })
        .collect();
    Heightfield::new(
        Grid::from_vec(size, size, cells).unwrap_or_else(|| Grid::new(size, size, 0.0)),
        cell_size_m,
    )
}

/// Least-cost 8-connected route between two cells of a coarse grid, where a step costs its
/// length × (1 + `slope_weight` × slope²).
fn route(coarse: &Heightfield, a: Cell, b: Cell, slope_weight: f64) -> Vec<Cell> {
    let g = coarse.elevations();
    let (w, h) = (g.width() as i64, g.height() as i64);
    let mut dist = vec![f64::INFINITY; g.len()];
    let mut parent = vec![u32::MAX; g.len()];
    let mut heap = BinaryHeap::new();
    let ai = g.index(a);
    dist[ai] = 0.0;
    heap.push(Smallest(0.0, ai as u32));
    let goal = g.index(b);
    while let Some(Smallest(d, i)) = heap.pop() {
        let i = i as usize;
        if i == goal {
            break;
        }
        if d > dist[i] {
            continue;
        }
        let c = g.cell_at(i);
        for (dx, dy) in [
            (-1, 0),
            (1, 0),
            (0, -1),
            (0, 1),
            (-1, -1),
            (1, -1),
            (-1, 1),
            (1, 1),
        ] {
            let (nx, ny) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
            if nx < 0 || ny < 0 || nx >= w || ny >= h {
                continue;
            }
            let n = Cell::new(nx as u32, ny as u32);
            let run = f64::from((dx * dx + dy * dy) as u8).sqrt() * coarse.cell_size_m();
            let slope = (coarse.elevation_m(n) - coarse.elevation_m(c)).abs() / run;
            let nd = d + run * (1.0 + slope_weight * slope * slope);
            let ni = g.index(n);
            if nd < dist[ni] {
                dist[ni] = nd;
                parent[ni] = i as u32;
                heap.push(Smallest(nd, ni as u32));
            }
        }
    }
    let mut path = vec![b];
    let mut i = goal;
    while parent[i] != u32::MAX {
        i = parent[i] as usize;
        path.push(g.cell_at(i));
    }
    path.reverse();
    path
}

/// The default scene of `size` × `size` cells (use [`DEFAULT_SIZE`]), `size` taken into
/// [`MIN_SIZE`]–[`MAX_SIZE`].
pub fn generate(size: u32, seed: u64) -> GeneratedScene {
    let size = size.clamp(MIN_SIZE, MAX_SIZE);
    let terrain = terrain(size, DEFAULT_CELL_SIZE_M, seed);
    // Route on a 4× coarser grid: the roads need the valleys' shape, not every cell.
    const COARSE: u32 = 4;
    let cw = size / COARSE;
    let coarse_cells = (0..cw * cw)
        .map(|i| terrain.elevations()[Cell::new((i % cw) * COARSE, (i / cw) * COARSE)])
        .collect();
    let coarse = Heightfield::new(
        Grid::from_vec(cw, cw, coarse_cells).unwrap_or_else(|| Grid::new(cw, cw, 0.0)),
        DEFAULT_CELL_SIZE_M * f64::from(COARSE),
    );

    // Towns: the lowest coarse cell of each block of a 3×3 partition (away from the border).
    let mut towns = Vec::new();
    for by in 0..3 {
        for bx in 0..3 {
            let (x0, y0) = (bx * cw / 3 + cw / 12, by * cw / 3 + cw / 12);
            let (x1, y1) = ((bx + 1) * cw / 3 - cw / 12, (by + 1) * cw / 3 - cw / 12);
            let mut best = Cell::new(x0, y0);
            for y in y0..y1 {
                for x in x0..x1 {
                    if coarse.elevation_m(Cell::new(x, y)) < coarse.elevation_m(best) {
                        best = Cell::new(x, y);
                    }
                }
            }
            towns.push(best);
        }
    }
    // Minimum spanning tree of the towns by straight distance (Prim).
    let mut in_tree = vec![false; towns.len()];
    in_tree[0] = true;
    let mut main_edges = Vec::new();
    for _ in 1..towns.len() {
        let mut best: Option<(f64, usize, usize)> = None;
        for (i, a) in towns.iter().enumerate().filter(|(i, _)| in_tree[*i]) {
            for (j, b) in towns.iter().enumerate().filter(|(j, _)| !in_tree[*j]) {
                let d = a.distance(*b);
                if best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, i, j));
                }
            }
        }
        if let Some((_, i, j)) = best {
            in_tree[j] = true;
            main_edges.push((i, j));
        }
    }
    // Tracks: links between neighbouring towns (3×3 blocks, across and diagonally) that the tree
    // does not join directly, so the network has loops and a blocked road has a way round.
    let mut track_edges = Vec::new();
    for a in 0..9usize {
        for b in a + 1..9 {
            let (ax, ay, bx, by) = (a % 3, a / 3, b % 3, b / 3);
            let neighbours = ax.abs_diff(bx) <= 1 && ay.abs_diff(by) <= 1;
            if neighbours && !main_edges.contains(&(a, b)) && !main_edges.contains(&(b, a)) {
                track_edges.push((a, b));
            }
        }
    }
    let mut classes = Grid::new(size, size, RoadClass::Background);
    let full = |c: Cell| Cell::new(c.x * COARSE + COARSE / 2, c.y * COARSE + COARSE / 2);
    // Tracks first, so main roads drawn later keep their class where the two share cells.
    for (edges, class, slope_weight) in [
        (&track_edges, RoadClass::Bad, 2.0),
        (&main_edges, RoadClass::Good, 400.0),
    ] {
        for &(i, j) in edges.iter() {
            let path = route(&coarse, towns[i], towns[j], slope_weight);
            for pair in path.windows(2) {
                draw_line_4(&mut classes, full(pair[0]), full(pair[1]), class, 2);
            }
        }
    }
    let map = RoadMap::new(classes, DEFAULT_CELL_SIZE_M);

    let fuel_cells = (0..size * size)
        .map(|i| {
            let c = Cell::new(i % size, i / size);
            if map.class(c).is_road() {
                return 0;
            }
            let z = terrain.elevation_m(c);
            let slope = terrain.slope_fraction(c);
            match z {
                z if z < 450.0 => 1,
                z if z < 800.0 => {
                    if slope > 0.45 {
                        4
                    } else {
                        5
                    }
                }
                z if z < 1250.0 => 10,
                z if z < 1450.0 => 8,
                _ => 0,
            }
        })
        .collect();
    let fuel = Grid::from_vec(size, size, fuel_cells).unwrap_or_else(|| Grid::new(size, size, 0));

    let towns: Vec<Cell> = towns.into_iter().map(full).collect();
    // Start and goal: the two towns farthest apart; ignitions: burnable mid-slope cells near
    // the middle of the line between them, so the fire threatens the direct way.
    let (mut start, mut goal) = (towns[0], towns[1]);
    for &a in &towns {
        for &b in &towns {
            if a.distance(b) > start.distance(goal) {
                (start, goal) = (a, b);
            }
        }
    }
    let mut rng = seeded(crate::rng::substream(seed, 0xF1E));
    let mut ignitions = Vec::new();
    let mid = Cell::new((start.x + goal.x) / 2, (start.y + goal.y) / 2);
    let mut tries = 0;
    while ignitions.len() < 3 && tries < 10_000 {
        tries += 1;
        let r = f64::from(size) * 0.15;
        let x = (f64::from(mid.x) + r * (2.0 * rng.random::<f64>() - 1.0))
            .clamp(0.0, f64::from(size - 1)) as u32;
        let y = (f64::from(mid.y) + r * (2.0 * rng.random::<f64>() - 1.0))
            .clamp(0.0, f64::from(size - 1)) as u32;
        let c = Cell::new(x, y);
        if fuel[c] != 0
            && ignitions
                .iter()
                .all(|i: &Cell| i.distance(c) > f64::from(size) * 0.08)
        {
            ignitions.push(c);
        }
    }
    let canopy = timber_canopy(&fuel, seed);
    GeneratedScene {
        map,
        terrain,
        fuel,
        canopy,
        towns,
        ignitions,
        start,
        goal,
    }
}

/// Canopy layers over the generated timber, varying smoothly over a few hundred metres: the
/// mid-elevation mixed conifer (fuel model 10, heavy understory) has low crowns (base
/// 1–4 m) that a surface fire reaches in a strong wind and bulk densities of 0.10–0.20 kg/m³; the
/// subalpine stands above (fuel model 8, litter) are sparser and their crowns higher (base
/// 2–5 m, 0.06–0.12 kg/m³). Values in LANDFIRE's units.
fn timber_canopy(fuel: &Grid<u8>, seed: u64) -> CanopyLayers {
    let (w, h) = (fuel.width(), fuel.height());
    let noise = ValueNoise::new(
        crate::rng::substream(seed, 0xCA0),
        f64::from(w.max(h)) / 32.0,
    );
    let mut canopy = CanopyLayers::open(w, h);
    for (cell, &model) in fuel.iter_cells() {
        let n = noise.sample(f64::from(cell.x) / 32.0, f64::from(cell.y) / 32.0);
        // Binned as LANDFIRE's products are (cover in 5 %, heights in 0.5 m, density in
        // 0.02 kg/m³), so that stands of a kind share their fire class.
        let lerp = |lo: f64, hi: f64, bin: f64| ((lo + (hi - lo) * n) / bin).round() * bin;
        let c = match model {
            10 => CanopyCell {
                cover_pct: lerp(35.0, 70.0, 5.0) as u8,
                height_dm: lerp(150.0, 250.0, 5.0) as u16,
                base_height_dm: lerp(10.0, 40.0, 5.0) as u16,
                bulk_density_cg_per_m3: lerp(10.0, 20.0, 2.0) as u16,
            },
            8 => CanopyCell {
                cover_pct: lerp(35.0, 60.0, 5.0) as u8,
                height_dm: lerp(100.0, 180.0, 5.0) as u16,
                base_height_dm: lerp(20.0, 50.0, 5.0) as u16,
                bulk_density_cg_per_m3: lerp(6.0, 12.0, 2.0) as u16,
            },
            _ => continue,
        };
        canopy.set(cell, c);
    }
    canopy
}

/// A made-up name for the generated scene's `k`-th town: two syllables drawn from the scene's
/// seed and the town's number (the same scene always names its towns alike), distinct for the
/// first 12 × 11 towns of a seed.
pub fn town_name(seed: u64, k: usize) -> String {
    const FIRST: [&str; 12] = [
        "Ash", "Bram", "Cal", "Dun", "Elm", "Fen", "Glen", "Hart", "Kil", "Lark", "Mor", "Pine",
    ];
    const SECOND: [&str; 11] = [
        "ford", "wick", "ridge", "dale", "moor", "ton", "crest", "vale", "brook", "stead", "field",
    ];
    let shift = (seed % 132) as usize;
    let i = (k + shift) % (FIRST.len() * SECOND.len());
    // Walk the pairs so that neighbouring numbers differ in both syllables.
    let (a, b) = (i % FIRST.len(), (i / FIRST.len() + i) % SECOND.len());
    format!("{}{}", FIRST[a], SECOND[b])
}

#[cfg(test)]
mod tests {
    use super::town_name;

    #[test]
    fn town_names_are_distinct_and_stable() {
        let names: std::collections::BTreeSet<String> = (0..132).map(|k| town_name(1, k)).collect();
        assert_eq!(names.len(), 132);
        assert_eq!(town_name(7, 3), town_name(7, 3));
        let scene = crate::scenario::Scenario::default_scene().expect("default scene");
        assert!(scene.places.len() >= 2, "the default scene names its towns");
        assert!(
            scene.places.iter().any(|p| p.cell == scene.start),
            "the start is a town"
        );
    }
}
