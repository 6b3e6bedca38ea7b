//! The orbit camera (no GPU here): where it looks from, its matrices, rays through pixels.
//!
//! World axes ([`super::world_space`]): x east, y up, z south, in metres.

use glam::{Mat4, Vec3, Vec4};

use super::world_space::{VERTICAL_EXAGGERATION, world_from_cell};
use crate::grid::Cell;
use crate::terrain::Heightfield;

/// An orbit camera: it looks at `target` from `distance_m` away, `yaw_rad` round the vertical
/// (0 = from the south) and `pitch_rad` above the horizon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw_rad: f32,
    pub pitch_rad: f32,
    pub distance_m: f32,
    pub fov_y_rad: f32,
}

/// Near-vertical, so that a top-down view keeps north up.
const TOP_PITCH_RAD: f32 = 1.5697;

impl OrbitCamera {
    /// The whole terrain in view, from the south-south-west and above.
    pub fn overview(terrain: &Heightfield) -> Self {
        let (w_m, h_m) = extents_m(terrain);
        let mid = terrain_mid_m(terrain);
        Self {
            target: Vec3::new(w_m / 2.0, mid, h_m / 2.0),
            yaw_rad: -0.35,
            pitch_rad: 0.75,
            distance_m: w_m.max(h_m) * 0.95,
            fov_y_rad: 45f32.to_radians(),
        }
    }

    /// The overview, moved back until the terrain's four corners lie inside a view of this
    /// width/height, with a small margin.
    pub fn overview_for_aspect(terrain: &Heightfield, aspect: f32) -> Self {
        let mut camera = Self::overview(terrain);
        let g = terrain.elevations();
        let (w, h) = (g.width().saturating_sub(1), g.height().saturating_sub(1));
        let corners = [
            Cell::new(0, 0),
            Cell::new(w, 0),
            Cell::new(0, h),
            Cell::new(w, h),
        ]
        .map(|c| world_from_cell(terrain, c));
        let size = (1000.0 * aspect.max(0.1), 1000.0);
        let fits = |camera: &Self| {
            corners.iter().all(|&p| {
                camera.project(p, size).is_some_and(|(x, y)| {
                    x > 0.03 * size.0 && y > 0.03 * size.1 && x < 0.97 * size.0 && y < 0.97 * size.1
                })
            })
        };
        for _ in 0..40 {
            if fits(&camera) {
                break;
            }
            camera.distance_m *= 1.06;
        }
        camera
    }

    /// Straight down, north up, the whole terrain in view.
    pub fn top_down(terrain: &Heightfield) -> Self {
        let mut camera = Self::overview(terrain);
        camera.yaw_rad = 0.0;
        camera.pitch_rad = TOP_PITCH_RAD;
        let (w_m, h_m) = extents_m(terrain);
        camera.distance_m = w_m.max(h_m) * 1.25;
        camera
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        self.target + self.distance_m * Vec3::new(cp * sy, sp, cp * cy)
    }

    pub fn view_from_world(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Y)
    }

    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let near = (self.distance_m * 0.01).max(1.0);
        let far = self.distance_m * 10.0 + 50_000.0;
        Mat4::perspective_rh(self.fov_y_rad, aspect.max(1e-3), near, far)
    }

    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Turns the camera by a drag of (dx, dy) pixels.
    pub fn orbit(&mut self, dx_px: f32, dy_px: f32) {
        self.yaw_rad -= dx_px * 0.008;
        self.pitch_rad = (self.pitch_rad + dy_px * 0.008).clamp(0.08, TOP_PITCH_RAD);
    }

    /// Moves the target across the ground by a drag of (dx, dy) pixels in a view `height_px` tall.
    pub fn pan(&mut self, dx_px: f32, dy_px: f32, height_px: f32) {
        let metres_per_px =
            2.0 * self.distance_m * (self.fov_y_rad / 2.0).tan() / height_px.max(1.0);
        let (sy, cy) = self.yaw_rad.sin_cos();
        let right = Vec3::new(cy, 0.0, -sy);
        let forward = Vec3::new(-sy, 0.0, -cy);
        self.target += (-dx_px * right + dy_px * forward) * metres_per_px;
    }

    /// Zooms by wheel `steps` (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance_m = (self.distance_m * (-steps * 0.1).exp()).clamp(50.0, 200_000.0);
    }

    /// The ray through a pixel of a `size_px` view: origin and unit direction.
    pub fn ray(&self, pixel: (f32, f32), size_px: (f32, f32)) -> (Vec3, Vec3) {
        let ndc_x = 2.0 * pixel.0 / size_px.0.max(1.0) - 1.0;
        let ndc_y = 1.0 - 2.0 * pixel.1 / size_px.1.max(1.0);
        let world_from_clip = self
            .clip_from_world(size_px.0 / size_px.1.max(1.0))
            .inverse();
        let unproject = |z: f32| {
            let p = world_from_clip * Vec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        let (near, far) = (unproject(0.0), unproject(1.0));
        (near, (far - near).normalize_or_zero())
    }

    /// Where a point of the world lands in a `size_px` view, in pixels from the top left;
    /// `None` behind the camera.
    pub fn project(&self, world: Vec3, size_px: (f32, f32)) -> Option<(f32, f32)> {
        let clip = self.clip_from_world(size_px.0 / size_px.1.max(1.0)) * world.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((
            (ndc.x + 1.0) / 2.0 * size_px.0,
            (1.0 - ndc.y) / 2.0 * size_px.1,
        ))
    }
}

fn extents_m(terrain: &Heightfield) -> (f32, f32) {
    let g = terrain.elevations();
    let s = terrain.cell_size_m() as f32;
    (g.width() as f32 * s, g.height() as f32 * s)
}

fn terrain_mid_m(terrain: &Heightfield) -> f32 {
    let g = terrain.elevations();
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for (_, &z) in g.iter_cells() {
        lo = lo.min(z);
        hi = hi.max(z);
    }
    if lo.is_finite() {
        (lo + hi) / 2.0 * VERTICAL_EXAGGERATION
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::render::world_space::pick_cell;

    #[test]
    fn a_ray_through_a_projected_cell_picks_that_cell() {
        // A slope rising to the east with a bump: picking must hit the surface, not the box.
        let mut z = Grid::new(64, 48, 0.0f32);
        for y in 0..48 {
            for x in 0..64 {
                let bump = 30.0
                    * (-(((x as f32 - 40.0).powi(2) + (y as f32 - 20.0).powi(2)) / 50.0)).exp();
                z[Cell::new(x, y)] = x as f32 * 2.0 + bump;
            }
        }
        let terrain = Heightfield::new(z, 10.0);
        for camera in [
            OrbitCamera::overview(&terrain),
            OrbitCamera::top_down(&terrain),
        ] {
            let size = (800.0, 600.0);
            for cell in [
                Cell::new(5, 5),
                Cell::new(40, 20),
                Cell::new(60, 40),
                Cell::new(32, 24),
            ] {
                let p = world_from_cell(&terrain, cell);
                let px = camera.project(p, size).expect("in front");
                let (o, d) = camera.ray(px, size);
                let got = pick_cell(&terrain, o, d).expect("hits the terrain");
                assert!(
                    got.x.abs_diff(cell.x) <= 1 && got.y.abs_diff(cell.y) <= 1,
                    "{camera:?}: {cell} picked as {got}"
                );
            }
        }
    }

    #[test]
    fn the_top_view_keeps_north_up_and_east_right() {
        let terrain = Heightfield::flat(100, 100, 10.0);
        let camera = OrbitCamera::top_down(&terrain);
        let size = (500.0, 500.0);
        let north = camera
            .project(Vec3::new(500.0, 0.0, 100.0), size)
            .expect("north");
        let south = camera
            .project(Vec3::new(500.0, 0.0, 900.0), size)
            .expect("south");
        let east = camera
            .project(Vec3::new(900.0, 0.0, 500.0), size)
            .expect("east");
        let west = camera
            .project(Vec3::new(100.0, 0.0, 500.0), size)
            .expect("west");
        assert!(
            north.1 < south.1,
            "north {north:?} not above south {south:?}"
        );
        assert!(east.0 > west.0, "east {east:?} not right of west {west:?}");
    }
}
