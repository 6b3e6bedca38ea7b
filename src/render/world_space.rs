//! The render frame and the ways into it from the grid (no GPU here).
//!
//! | frame | axes | units |
//! |---|---|---|
//! | grid | x column (east), y row (south), (0,0) top left | cells |
//! | render world | x east, y up, z south | metres; heights × [`VERTICAL_EXAGGERATION`] |
//!
//! Cell (x, y) covers `[x·s, (x+1)·s] × [y·s, (y+1)·s]` in (x, z) for cell size `s`:
//! [`world_from_cell`] goes one way, [`cell_at`] and [`pick_cell`] (a ray) the other.

use glam::Vec3;

use crate::grid::Cell;
use crate::terrain::Heightfield;

/// How much the terrain's heights are stretched, so that relief reads on a 10 km scene.
pub const VERTICAL_EXAGGERATION: f32 = 1.5;

/// The cell under the render-world point (`x_m`, `z_m`), if it is on the terrain.
pub fn cell_at(terrain: &Heightfield, x_m: f32, z_m: f32) -> Option<Cell> {
    let s = terrain.cell_size_m() as f32;
    let g = terrain.elevations();
    let (cx, cy) = ((x_m / s).floor(), (z_m / s).floor());
    (cx >= 0.0 && cy >= 0.0 && cx < g.width() as f32 && cy < g.height() as f32)
        .then(|| Cell::new(cx as u32, cy as u32))
}

/// The height of the (exaggerated) ground under (`x_m`, `z_m`), if it is on the terrain.
pub fn ground_y(terrain: &Heightfield, x_m: f32, z_m: f32) -> Option<f32> {
    cell_at(terrain, x_m, z_m).map(|c| terrain.elevation_m(c) as f32 * VERTICAL_EXAGGERATION)
}

/// Width or height of the terrain, whichever is larger, metres.
pub fn extent_m(terrain: &Heightfield) -> f32 {
    let s = terrain.cell_size_m() as f32;
    terrain
        .elevations()
        .width()
        .max(terrain.elevations().height()) as f32
        * s
}

/// The world position of a cell's centre on the (exaggerated) terrain.
pub fn world_from_cell(terrain: &Heightfield, cell: Cell) -> Vec3 {
    let s = terrain.cell_size_m() as f32;
    Vec3::new(
        (cell.x as f32 + 0.5) * s,
        terrain.elevation_m(cell) as f32 * VERTICAL_EXAGGERATION,
        (cell.y as f32 + 0.5) * s,
    )
}

/// The first cell the ray meets on the terrain, marching a third of a cell at a time and
/// refining the crossing by bisection; `None` when it misses the terrain.
pub fn pick_cell(terrain: &Heightfield, origin: Vec3, direction: Vec3) -> Option<Cell> {
    let g = terrain.elevations();
    let s = terrain.cell_size_m() as f32;
    let (w, h) = (g.width(), g.height());
    let ground = |p: Vec3| ground_y(terrain, p.x, p.z);
    let cell_of = |p: Vec3| cell_at(terrain, p.x, p.z);
    // Start where the ray enters the terrain's box in (x, z), or at the origin if inside.
    let (w_m, h_m) = (w as f32 * s, h as f32 * s);
    let mut t_enter = 0.0f32;
    let mut t_exit = f32::INFINITY;
    for (o, d, max) in [(origin.x, direction.x, w_m), (origin.z, direction.z, h_m)] {
        if d.abs() < 1e-9 {
            if o < 0.0 || o > max {
                return None;
            }
        } else {
            let (a, b) = ((0.0 - o) / d, (max - o) / d);
            t_enter = t_enter.max(a.min(b));
            t_exit = t_exit.min(a.max(b));
        }
    }
    if t_enter > t_exit {
        return None;
    }
    let step = s / 3.0;
    let mut t = t_enter;
    let mut previous = t;
    while t <= t_exit {
        let p = origin + direction * t;
        if let Some(z) = ground(p)
            && p.y <= z
        {
            // Bisect between the last point above the ground and this one.
            let (mut lo, mut hi) = (previous, t);
            for _ in 0..20 {
                let mid = (lo + hi) / 2.0;
                let q = origin + direction * mid;
                match ground(q) {
                    Some(z) if q.y <= z => hi = mid,
                    _ => lo = mid,
                }
            }
            return cell_of(origin + direction * hi);
        }
        previous = t;
        t += step;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    #[test]
    fn a_cell_centre_maps_back_to_its_cell() {
        let mut z = Grid::new(8, 6, 0.0f32);
        z[Cell::new(3, 2)] = 100.0;
        let terrain = Heightfield::new(z, 10.0);
        let p = world_from_cell(&terrain, Cell::new(3, 2));
        assert_eq!(
            p,
            Vec3::new(35.0, 150.0, 25.0),
            "x east, y up (×1.5), z south"
        );
        assert_eq!(cell_at(&terrain, p.x, p.z), Some(Cell::new(3, 2)));
        assert_eq!(ground_y(&terrain, p.x, p.z), Some(150.0));
        assert_eq!(cell_at(&terrain, -1.0, 5.0), None);
        assert_eq!(cell_at(&terrain, 80.0, 5.0), None, "past the east edge");
        assert_eq!(extent_m(&terrain), 80.0);
        // Straight down onto the raised cell picks it.
        let above = p + Vec3::Y * 500.0;
        assert_eq!(pick_cell(&terrain, above, -Vec3::Y), Some(Cell::new(3, 2)));
    }
}
