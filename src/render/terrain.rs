//! The terrain: its mesh (sampled to at most [`MAX_MESH_SIDE`] vertices a side) and the colour
//! of every cell (road class, palette, fire), built on the CPU for the GPU to draw.

use glam::Vec3;

use super::frame::{Layers, Palette};
use super::gpu_data::TerrainVertex;
use super::world_space::{VERTICAL_EXAGGERATION, world_from_cell};
use crate::grid::Cell;
use crate::roads::RoadClass;
use crate::sim::{FireState, World};
use crate::style;
use crate::terrain::Heightfield;

/// Terrain meshes keep at most this many vertices a side (larger maps are sampled).
pub const MAX_MESH_SIDE: u32 = 512;

/// Alpha of a burning cell's colour: the shader makes such cells glow and flicker.
pub const BURNING_ALPHA: u8 = 128;

/// The terrain mesh: vertices on every `stride`-th cell (and the last row and column), two
/// triangles a quad.
pub fn terrain_mesh(terrain: &Heightfield) -> (Vec<TerrainVertex>, Vec<u32>) {
    let (w, h) = (terrain.elevations().width(), terrain.elevations().height());
    let stride = w.max(h).div_ceil(MAX_MESH_SIDE).max(1);
    let axis = |n: u32| {
        let mut v: Vec<u32> = (0..n).step_by(stride as usize).collect();
        if v.last() != Some(&(n - 1)) {
            v.push(n - 1);
        }
        // A map one cell wide or high still gets a (flat) quad: an empty index buffer cannot
        // be drawn.
        if v.len() == 1 {
            v.push(v[0]);
        }
        v
    };
    let (xs, ys) = (axis(w), axis(h));
    let mut vertices = Vec::with_capacity(xs.len() * ys.len());
    for &y in &ys {
        for &x in &xs {
            let cell = Cell::new(x, y);
            let p = world_from_cell(terrain, cell);
            let (gx, gy) = terrain.gradient(cell);
            let n = Vec3::new(
                -gx as f32 * VERTICAL_EXAGGERATION,
                1.0,
                -gy as f32 * VERTICAL_EXAGGERATION,
            )
            .normalize_or_zero();
            vertices.push(TerrainVertex {
                position: p.to_array(),
                normal: n.to_array(),
                uv: [(x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32],
            });
        }
    }
    let cols = xs.len() as u32;
    let mut indices = Vec::with_capacity(xs.len() * ys.len() * 6);
    for r in 0..ys.len().saturating_sub(1) as u32 {
        for c in 0..cols.saturating_sub(1) {
            let i = r * cols + c;
            indices.extend([i, i + cols, i + 1, i + 1, i + cols, i + cols + 1]);
        }
    }
    (vertices, indices)
}

/// The colour of every cell into `out` (RGBA, row-major); alpha [`BURNING_ALPHA`] marks a
/// burning cell. Where the World has a forecast, unburned road cells take the colour of the
/// minutes left to leave them with `layers.departure`, else of the forecast's risk with
/// `layers.risk`.
pub fn fill_cell_colours(out: &mut Vec<u8>, world: &World, palette: Palette, layers: &Layers) {
    let fire = layers.fire;
    let departure = world.latest_departure().filter(|_| layers.departure);
    let risk_map = world
        .risk_on_arrival()
        .filter(|_| layers.risk && departure.is_none());
    let now_s = world.time_s();
    let scenario = world.scenario();
    let classes = scenario.map.classes();
    let terrain = scenario.terrain.elevations();
    let (lo, hi) = terrain
        .as_slice()
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    let span = (hi - lo).max(1.0);
    out.clear();
    out.reserve(classes.as_slice().len() * 4);
    for (cell, class) in classes.iter_cells() {
        let state = if fire {
            world.fire_state(cell)
        } else {
            FireState::Unburned
        };
        let (rgb, alpha) = match state {
            FireState::Burning => (style::BURNING_RGB, BURNING_ALPHA),
            FireState::Burned => (style::BURNED_RGB, 255),
            FireState::Unburned if class.is_road() && departure.is_some() => {
                let latest = departure
                    .and_then(|d| d.get(cell))
                    .copied()
                    .unwrap_or(f32::NEG_INFINITY);
                // −∞ (no safe way out) stays negative, +∞ (never threatened) stays infinite.
                let minutes = ((f64::from(latest) - now_s) / 60.0) as f32;
                (style::departure_rgb(minutes), 255)
            }
            FireState::Unburned if class.is_road() && risk_map.is_some() => {
                let p = risk_map
                    .and_then(|r| r.get(cell))
                    .copied()
                    .unwrap_or(f32::NAN);
                let rgb = if p.is_nan() {
                    style::PAPER_GROUND_RGB
                } else {
                    style::risk_rgb(p)
                };
                (rgb, 255)
            }
            FireState::Unburned => {
                let rgb = match (palette, class) {
                    (Palette::Paper, RoadClass::Good) => style::PAPER_GOOD_RGB,
                    (Palette::Paper, RoadClass::Bad) => style::PAPER_BAD_RGB,
                    (Palette::Paper, _) => style::PAPER_GROUND_RGB,
                    (Palette::Natural, RoadClass::Good) => style::NATURAL_GOOD_RGB,
                    (Palette::Natural, RoadClass::Bad) => style::NATURAL_BAD_RGB,
                    (Palette::Natural, _) => {
                        let z = terrain.get(cell).copied().unwrap_or(lo);
                        style::natural_ground((z - lo) / span)
                    }
                };
                (rgb, 255)
            }
        };
        out.extend([rgb[0], rgb[1], rgb[2], alpha]);
    }
}

/// Cells a side of one texel when a map is larger than the GPU's largest texture (`max_side`
/// texels a side): 1 when it fits.
pub fn cells_per_texel(width: u32, height: u32, max_side: u32) -> u32 {
    width.max(height).div_ceil(max_side.max(1)).max(1)
}

/// The cell colours `full` (from [`fill_cell_colours`]) reduced to one texel per `k`×`k`
/// block, each taking the colour of its most telling cell (burning, burned, good road, bad
/// road, ground): a plain subsample would lose the roads, which are one cell wide.
pub fn reduce_cell_colours(full: &[u8], world: &World, k: u32, out: &mut Vec<u8>) {
    let classes = world.scenario().map.classes();
    let (w, h) = (classes.width(), classes.height());
    let rank = |cell: Cell, i: usize| -> u8 {
        match world.fire_state(cell) {
            FireState::Burning => 4,
            FireState::Burned => 3,
            FireState::Unburned => match classes.as_slice()[i] {
                RoadClass::Good => 2,
                RoadClass::Bad => 1,
                _ => 0,
            },
        }
    };
    out.clear();
    out.reserve(w.div_ceil(k) as usize * h.div_ceil(k) as usize * 4);
    for ty in 0..h.div_ceil(k) {
        for tx in 0..w.div_ceil(k) {
            let mut best: Option<(u8, usize)> = None;
            for y in ty * k..((ty + 1) * k).min(h) {
                for x in tx * k..((tx + 1) * k).min(w) {
                    let i = y as usize * w as usize + x as usize;
                    let r = rank(Cell::new(x, y), i);
                    if best.is_none_or(|(b, _)| r > b) {
                        best = Some((r, i));
                    }
                }
            }
            let i = best.map_or(0, |(_, i)| i);
            out.extend_from_slice(&full[i * 4..i * 4 + 4]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    #[test]
    fn the_mesh_covers_the_map_with_two_triangles_a_quad() {
        let terrain = Heightfield::new(Grid::new(5, 4, 10.0f32), 2.0);
        let (vertices, indices) = terrain_mesh(&terrain);
        assert_eq!(vertices.len(), 20);
        assert_eq!(indices.len(), 4 * 3 * 6);
        assert!(indices.iter().all(|&i| (i as usize) < vertices.len()));
        let first = vertices[0];
        assert_eq!(first.position, [1.0, 15.0, 1.0]);
        assert_eq!(first.normal, [0.0, 1.0, 0.0], "flat ground faces up");
        assert_eq!(vertices[19].uv, [0.9, 0.875]);
    }

    #[test]
    fn a_map_past_the_largest_texture_keeps_its_roads_in_the_reduced_texels() {
        assert_eq!(cells_per_texel(8192, 100, 8192), 1);
        assert_eq!(cells_per_texel(8193, 100, 8192), 2);
        assert_eq!(cells_per_texel(100, 20000, 8192), 3);
        let scenario = crate::scenario::Scenario::default_scene().expect("default scene");
        let world = World::new(scenario).expect("world");
        let mut full = Vec::new();
        fill_cell_colours(&mut full, &world, Palette::Paper, &Layers::default());
        let classes = world.scenario().map.classes();
        let (w, h) = (classes.width(), classes.height());
        let k = 5;
        let mut reduced = Vec::new();
        reduce_cell_colours(&full, &world, k, &mut reduced);
        let tw = w.div_ceil(k);
        assert_eq!(reduced.len(), (tw * h.div_ceil(k) * 4) as usize);
        let mut road_blocks = 0;
        for ty in 0..h.div_ceil(k) {
            for tx in 0..tw {
                let block = (ty * k..((ty + 1) * k).min(h))
                    .flat_map(|y| (tx * k..((tx + 1) * k).min(w)).map(move |x| Cell::new(x, y)));
                let (mut good, mut unburned) = (false, true);
                for c in block {
                    good |= classes.get(c) == Some(&RoadClass::Good);
                    unburned &= world.fire_state(c) == FireState::Unburned;
                }
                let i = ((ty * tw + tx) * 4) as usize;
                if good && unburned {
                    road_blocks += 1;
                    assert_eq!(reduced[i..i + 3], style::PAPER_GOOD_RGB, "block {tx},{ty}");
                }
            }
        }
        assert!(road_blocks > 100, "{road_blocks} blocks with a good road");
    }

    #[test]
    fn a_map_one_cell_wide_or_high_still_has_triangles() {
        for (w, h) in [(1, 1), (1, 5), (7, 1)] {
            let terrain = Heightfield::new(Grid::new(w, h, 0.0f32), 2.0);
            let (vertices, indices) = terrain_mesh(&terrain);
            assert!(!indices.is_empty(), "{w}×{h}");
            assert!(indices.iter().all(|&i| (i as usize) < vertices.len()));
        }
    }

    #[test]
    fn large_maps_are_sampled_but_keep_their_edges() {
        let terrain = Heightfield::flat(1500, 700, 10.0);
        let (vertices, _) = terrain_mesh(&terrain);
        // Stride 3: 500 + the last column, 234 rows with the last.
        let cols = vertices.iter().filter(|v| v.position[2] == 5.0).count();
        assert_eq!(cols, 501);
        let last = vertices.last().expect("vertices");
        assert_eq!((last.position[0], last.position[2]), (14_995.0, 6_995.0));
    }
}
