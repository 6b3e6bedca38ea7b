//! The drawn ground: the terrain mesh at a few levels of detail, the level a view needs, and the
//! height of the drawn surface itself, so that what lies on the ground (the route ribbon, the fire
//! circles) follows the triangles that are drawn rather than the cells under them.
//!
//! A software rasteriser (lavapipe) spends most of a frame on the terrain's triangles: at
//! 640×360 on two cores, 512² vertices cost 180 ms a frame, 128² 35 ms. Triangles of a pixel or
//! less show nothing more, and the roads, the fire and the risk are in the cell texture, sampled
//! per pixel whatever the mesh; so each frame draws the coarsest level whose quads are at most
//! [`MAX_PX_PER_QUAD`] pixels across on screen. What that costs is relief finer than 8 pixels
//! (ridges are a little rounder); zooming in brings the finer levels back.

use glam::{Mat4, Vec3};

use super::gpu_data::TerrainVertex;
use super::world_space::{VERTICAL_EXAGGERATION, world_from_cell};
use crate::grid::Cell;
use crate::terrain::Heightfield;

/// The finest mesh keeps at most this many vertices a side (larger maps are sampled).
pub const MAX_MESH_SIDE: u32 = 512;

/// Coarser levels are made while they keep at least this many vertices a side.
pub const MIN_MESH_SIDE: u32 = 64;

/// A view draws the coarsest level whose quads span at most this many pixels on screen.
pub const MAX_PX_PER_QUAD: f32 = 8.0;

/// The vertex columns (or rows) of a mesh of `stride` over `n` cells: every `stride`-th cell
/// and the last, and twice the only one of a map one cell across (an empty index buffer cannot
/// be drawn).
fn axis(n: u32, stride: u32) -> Vec<u32> {
    let mut v: Vec<u32> = (0..n).step_by(stride.max(1) as usize).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    if v.len() == 1 {
        v.push(v[0]);
    }
    v
}

/// The strides of the levels of detail for a `width` × `height` map, finest first: the finest
/// within [`MAX_MESH_SIDE`], then each twice the last while it keeps [`MIN_MESH_SIDE`] vertices.
pub fn lod_strides(width: u32, height: u32) -> Vec<u32> {
    let side = width.max(height);
    let mut stride = side.div_ceil(MAX_MESH_SIDE).max(1);
    let mut out = vec![stride];
    while side.div_ceil(stride * 2) >= MIN_MESH_SIDE {
        stride *= 2;
        out.push(stride);
    }
    out
}

/// The level (index into `strides`) to draw a map `side_cells` across that spans `extent_px`
/// on screen: the coarsest whose quads are at most [`MAX_PX_PER_QUAD`] pixels, else the finest.
pub fn choose_lod(strides: &[u32], side_cells: u32, extent_px: f32) -> usize {
    (0..strides.len())
        .rev()
        .find(|&k| {
            let quads = side_cells.div_ceil(strides[k]).max(1) as f32;
            extent_px / quads <= MAX_PX_PER_QUAD
        })
        .unwrap_or(0)
}

/// How many pixels the terrain spans on screen (the longer of its two diagonals over √2, so a
/// square map seen from straight above gives its side), or `None` when a corner is behind the
/// camera (then the finest level is wanted).
pub fn extent_px(terrain: &Heightfield, clip_from_world: Mat4, size_px: (u32, u32)) -> Option<f32> {
    let g = terrain.elevations();
    let s = terrain.cell_size_m() as f32;
    let (w_m, h_m) = (g.width() as f32 * s, g.height() as f32 * s);
    let mid_y = {
        let (lo, hi) = g
            .as_slice()
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &z| {
                (a.min(z), b.max(z))
            });
        if lo.is_finite() {
            (lo + hi) / 2.0 * VERTICAL_EXAGGERATION
        } else {
            0.0
        }
    };
    let screen = |x: f32, z: f32| {
        let clip = clip_from_world * Vec3::new(x, mid_y, z).extend(1.0);
        (clip.w > 0.0).then(|| {
            glam::Vec2::new(
                clip.x / clip.w * size_px.0 as f32 / 2.0,
                clip.y / clip.w * size_px.1 as f32 / 2.0,
            )
        })
    };
    let (a, b, c, d) = (
        screen(0.0, 0.0)?,
        screen(w_m, h_m)?,
        screen(w_m, 0.0)?,
        screen(0.0, h_m)?,
    );
    Some(a.distance(b).max(c.distance(d)) / std::f32::consts::SQRT_2)
}

/// The terrain mesh of `stride`: vertices on every `stride`-th cell (and the last row and
/// column), two triangles a quad, split along the diagonal from its top-right to its bottom-left
/// corner (as [`Surface::y_at`] interpolates).
pub fn terrain_mesh(terrain: &Heightfield, stride: u32) -> (Vec<TerrainVertex>, Vec<u32>) {
    let (w, h) = (terrain.elevations().width(), terrain.elevations().height());
    let (xs, ys) = (axis(w, stride), axis(h, stride));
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

/// The ground as the mesh of one stride draws it.
#[derive(Clone, Copy)]
pub struct Surface<'a> {
    terrain: &'a Heightfield,
    stride: u32,
}

impl<'a> Surface<'a> {
    /// The surface of the mesh of `stride` (1: a vertex at every cell centre).
    pub fn new(terrain: &'a Heightfield, stride: u32) -> Self {
        Self {
            terrain,
            stride: stride.max(1),
        }
    }

    pub fn terrain(&self) -> &'a Heightfield {
        self.terrain
    }

    /// The vertices either side of `u` (cells, from the first cell's centre) on an axis of `n`
    /// cells, and how far along between them `u` lies (0–1).
    fn span(&self, u: f32, n: u32) -> (u32, u32, f32) {
        let last = n.saturating_sub(1);
        let u = u.clamp(0.0, last as f32);
        let s = self.stride;
        // The last vertex before the end: where the final, possibly shorter, span starts.
        let before_end = if last == 0 { 0 } else { (last - 1) / s * s };
        let i0 = ((u / s as f32).floor() as u32 * s).min(before_end);
        let i1 = (i0 + s).min(last);
        let t = if i1 > i0 {
            ((u - i0 as f32) / (i1 - i0) as f32).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (i0, i1, t)
    }

    /// The height of the drawn (exaggerated) surface over (`x_m`, `z_m`), if that is on the
    /// terrain: interpolated on the mesh triangle that covers it.
    pub fn y_at(&self, x_m: f32, z_m: f32) -> Option<f32> {
        let g = self.terrain.elevations();
        let s = self.terrain.cell_size_m() as f32;
        let (w, h) = (g.width(), g.height());
        if !(x_m >= 0.0 && z_m >= 0.0 && x_m < w as f32 * s && z_m < h as f32 * s) {
            return None;
        }
        let (x0, x1, tx) = self.span(x_m / s - 0.5, w);
        let (y0, y1, ty) = self.span(z_m / s - 0.5, h);
        let at = |x: u32, y: u32| self.terrain.elevation_m(Cell::new(x, y)) as f32;
        let (h00, h10, h01, h11) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
        let height = if tx + ty <= 1.0 {
            h00 + tx * (h10 - h00) + ty * (h01 - h00)
        } else {
            h11 + (1.0 - tx) * (h01 - h11) + (1.0 - ty) * (h10 - h11)
        };
        Some(height * VERTICAL_EXAGGERATION)
    }

    /// The point of the drawn surface over `cell`'s centre.
    pub fn at_cell(&self, cell: Cell) -> Vec3 {
        let p = world_from_cell(self.terrain, cell);
        Vec3::new(p.x, self.y_at(p.x, p.z).unwrap_or(p.y), p.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    fn hilly(w: u32, h: u32) -> Heightfield {
        let cells = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                50.0 + 20.0 * (x * 0.3).sin() + 7.0 * (y * 0.17).cos() + x * y * 0.01
            })
            .collect();
        Heightfield::new(Grid::from_vec(w, h, cells).expect("w × h cells"), 10.0)
    }

    #[test]
    fn the_mesh_covers_the_map_with_two_triangles_a_quad() {
        let terrain = Heightfield::new(Grid::new(5, 4, 10.0f32), 2.0);
        let (vertices, indices) = terrain_mesh(&terrain, 1);
        assert_eq!(vertices.len(), 20);
        assert_eq!(indices.len(), 4 * 3 * 6);
        assert!(indices.iter().all(|&i| (i as usize) < vertices.len()));
        let first = vertices[0];
        assert_eq!(first.position, [1.0, 15.0, 1.0]);
        assert_eq!(first.normal, [0.0, 1.0, 0.0], "flat ground faces up");
        assert_eq!(vertices[19].uv, [0.9, 0.875]);
    }

    #[test]
    fn a_map_one_cell_wide_or_high_still_has_triangles() {
        for (w, h) in [(1, 1), (1, 5), (7, 1)] {
            let terrain = Heightfield::new(Grid::new(w, h, 0.0f32), 2.0);
            for stride in lod_strides(w, h) {
                let (vertices, indices) = terrain_mesh(&terrain, stride);
                assert!(!indices.is_empty(), "{w}×{h}");
                assert!(indices.iter().all(|&i| (i as usize) < vertices.len()));
            }
            let s = Surface::new(&terrain, 1);
            assert_eq!(s.y_at(1.0, 1.0), Some(0.0));
        }
    }

    #[test]
    fn large_maps_are_sampled_but_keep_their_edges() {
        let terrain = Heightfield::flat(1500, 700, 10.0);
        assert_eq!(lod_strides(1500, 700), vec![3, 6, 12]);
        let (vertices, _) = terrain_mesh(&terrain, 3);
        // Stride 3: 500 + the last column, 234 rows with the last.
        let cols = vertices.iter().filter(|v| v.position[2] == 5.0).count();
        assert_eq!(cols, 501);
        let last = vertices.last().expect("vertices");
        assert_eq!((last.position[0], last.position[2]), (14_995.0, 6_995.0));
        assert_eq!(lod_strides(1024, 1024), vec![2, 4, 8, 16]);
        assert_eq!(lod_strides(100, 30), vec![1]);
    }

    #[test]
    fn the_level_drawn_keeps_quads_within_the_pixels_allowed() {
        let strides = lod_strides(1024, 1024);
        // 1024 cells over 640 px: stride 8 (128 quads, 5 px each) is the coarsest allowed.
        assert_eq!(choose_lod(&strides, 1024, 640.0), 2);
        assert_eq!(choose_lod(&strides, 1024, 300.0), 3);
        assert_eq!(
            choose_lod(&strides, 1024, 1920.0),
            1,
            "stride 4: 7.5 px quads"
        );
        assert_eq!(
            choose_lod(&strides, 1024, 2100.0),
            0,
            "stride 4 would be 8.2 px"
        );
        assert_eq!(
            choose_lod(&strides, 1024, 20_000.0),
            0,
            "past the finest: the finest"
        );
        for px in [10.0f32, 200.0, 641.0, 1300.0, 2560.0] {
            let k = choose_lod(&strides, 1024, px);
            let quad_px = px / 1024u32.div_ceil(strides[k]) as f32;
            assert!(quad_px <= MAX_PX_PER_QUAD || k == 0, "{px} px: level {k}");
            if k + 1 < strides.len() {
                let coarser = px / 1024u32.div_ceil(strides[k + 1]) as f32;
                assert!(
                    coarser > MAX_PX_PER_QUAD,
                    "{px} px: level {k} is not the coarsest"
                );
            }
        }
    }

    /// The surface passes through every vertex of its mesh and, inside each triangle, through
    /// the plane of its three vertices: checked against the mesh's own triangles.
    #[test]
    fn the_surface_is_the_drawn_mesh() {
        let terrain = hilly(37, 23);
        for stride in [1u32, 2, 4, 5, 16] {
            let (vertices, indices) = terrain_mesh(&terrain, stride);
            let surface = Surface::new(&terrain, stride);
            for v in &vertices {
                let [x, y, z] = v.position;
                let got = surface.y_at(x, z).expect("on the terrain");
                assert!(
                    (got - y).abs() < 1e-3,
                    "stride {stride}: vertex {x},{z}: {got} vs {y}"
                );
            }
            for tri in indices.chunks(3) {
                let p: Vec<Vec3> = tri
                    .iter()
                    .map(|&i| Vec3::from(vertices[i as usize].position))
                    .collect();
                // A point inside: the centroid and one nearer a corner.
                for (a, b, c) in [(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0), (0.6, 0.25, 0.15)] {
                    let q = p[0] * a + p[1] * b + p[2] * c;
                    let got = surface.y_at(q.x, q.z).expect("on the terrain");
                    assert!((got - q.y).abs() < 1e-3, "stride {stride}: {q}: {got}");
                }
            }
        }
    }

    #[test]
    fn at_stride_one_cell_centres_keep_their_own_height_and_off_the_map_is_none() {
        let terrain = hilly(12, 9);
        let surface = Surface::new(&terrain, 1);
        for (c, _) in terrain.elevations().iter_cells() {
            let exact = world_from_cell(&terrain, c);
            assert!((surface.at_cell(c) - exact).length() < 1e-3, "{c:?}");
        }
        assert_eq!(surface.y_at(-1.0, 5.0), None);
        assert_eq!(surface.y_at(5.0, 90.0), None);
        assert_eq!(surface.y_at(f32::NAN, 5.0), None);
    }

    #[test]
    fn a_top_down_view_spans_about_its_pixels() {
        let terrain = Heightfield::flat(200, 200, 10.0);
        let camera = super::super::camera::OrbitCamera::top_down(&terrain);
        let size = (800u32, 800u32);
        let px = extent_px(&terrain, camera.clip_from_world(1.0), size).expect("in view");
        assert!(px > 100.0 && px <= 1200.0, "{px}");
        // Projecting the corners directly agrees.
        let a = camera
            .project(Vec3::new(0.0, 0.0, 0.0), (800.0, 800.0))
            .expect("a");
        let b = camera
            .project(Vec3::new(2000.0, 0.0, 0.0), (800.0, 800.0))
            .expect("b");
        let side = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        assert!((px - side).abs() / side < 0.02, "{px} vs {side}");
    }
}
