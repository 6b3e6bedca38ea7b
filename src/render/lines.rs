//! Flat coloured geometry on or over the ground: segments, the route ribbon, the paper model's
//! fire circles and the wind arrow, as triangle lists of [`FlatVertex`].

use glam::Vec3;

use super::gpu_data::FlatVertex;
use super::surface::Surface;
use super::world_space::VERTICAL_EXAGGERATION;
use crate::grid::Cell;
use crate::terrain::Heightfield;
use crate::weather::Wind;

fn vertex(p: Vec3, colour: [f32; 4]) -> FlatVertex {
    FlatVertex {
        position: p.to_array(),
        colour,
    }
}

/// A flat quad from `a` to `b`, `half_width` to each side in the ground plane.
pub fn push_segment(
    out: &mut Vec<FlatVertex>,
    a: Vec3,
    b: Vec3,
    half_width: f32,
    colour: [f32; 4],
) {
    let along = Vec3::new(b.x - a.x, 0.0, b.z - a.z).normalize_or_zero();
    if along == Vec3::ZERO {
        return;
    }
    let side = Vec3::new(-along.z, 0.0, along.x) * half_width;
    // Extend each end by the half width so joints between segments close.
    let (a, b) = (a - along * half_width, b + along * half_width);
    for p in [a - side, a + side, b + side, a - side, b + side, b - side] {
        out.push(vertex(p, colour));
    }
}

/// A path of cells as a ribbon `lift_m` above the drawn ground.
pub fn push_ribbon(
    out: &mut Vec<FlatVertex>,
    ground: &Surface<'_>,
    cells: &[Cell],
    width_m: f32,
    lift_m: f32,
    colour: [f32; 4],
) {
    push_ribbon_by(out, ground, cells, width_m, lift_m, |_| colour);
}

/// A path of cells as a ribbon whose segment from `cells[k]` to `cells[k + 1]` takes
/// `colour_of(k)`.
pub fn push_ribbon_by(
    out: &mut Vec<FlatVertex>,
    ground: &Surface<'_>,
    cells: &[Cell],
    width_m: f32,
    lift_m: f32,
    colour_of: impl Fn(usize) -> [f32; 4],
) {
    let lifted = |c: Cell| ground.at_cell(c) + Vec3::Y * lift_m;
    for (k, pair) in cells.windows(2).enumerate() {
        let (a, b) = (lifted(pair[0]), lifted(pair[1]));
        push_segment(out, a, b, width_m / 2.0, colour_of(k));
    }
}

/// A ring on the ground (the paper's fire sources).
pub struct Ring {
    pub centre_x_m: f32,
    pub centre_z_m: f32,
    pub radius_m: f32,
    pub width_m: f32,
    pub lift_m: f32,
}

/// Segments of the ring that lie on the terrain, on its drawn surface.
pub fn push_ring(out: &mut Vec<FlatVertex>, ground: &Surface<'_>, ring: &Ring, colour: [f32; 4]) {
    const SEGMENTS: i32 = 72;
    let point = |i: i32| {
        let a = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
        let (x, z) = (
            ring.centre_x_m + ring.radius_m * a.cos(),
            ring.centre_z_m + ring.radius_m * a.sin(),
        );
        ground.y_at(x, z).map(|y| Vec3::new(x, y + ring.lift_m, z))
    };
    for i in 0..SEGMENTS {
        if let (Some(a), Some(b)) = (point(i), point(i + 1)) {
            push_segment(out, a, b, ring.width_m / 2.0, colour);
        }
    }
}

/// An arrow in the sky over the north-west of the map, pointing where the wind blows to, longer
/// for a stronger wind.
pub fn push_wind_arrow(
    out: &mut Vec<FlatVertex>,
    terrain: &Heightfield,
    wind: Wind,
    extent_m: f32,
    colour: [f32; 4],
) {
    let top = terrain
        .elevations()
        .as_slice()
        .iter()
        .fold(0.0f32, |m, &z| m.max(z))
        * VERTICAL_EXAGGERATION;
    let heading = wind.heading_rad() as f32;
    // East is +x, south is +z.
    let dir = Vec3::new(heading.sin(), 0.0, -heading.cos());
    let side = Vec3::new(-dir.z, 0.0, dir.x);
    let length = extent_m * (0.06 + 0.012 * wind.speed_mps.min(10.0) as f32);
    let centre = Vec3::new(extent_m * 0.1, top + extent_m * 0.04, extent_m * 0.1);
    let tail = centre - dir * length / 2.0;
    let neck = centre + dir * length * 0.15;
    let tip = centre + dir * length / 2.0;
    push_segment(out, tail, neck, length * 0.06, colour);
    for p in [
        neck - side * length * 0.18,
        tip,
        neck + side * length * 0.18,
    ] {
        out.push(vertex(p, colour));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];

    #[test]
    fn a_ribbon_is_two_triangles_a_step_centred_on_its_cells() {
        let terrain = Heightfield::flat(10, 10, 10.0);
        let mut out = Vec::new();
        let cells = [Cell::new(1, 1), Cell::new(2, 1), Cell::new(3, 2)];
        push_ribbon(&mut out, &Surface::new(&terrain, 1), &cells, 4.0, 1.0, RED);
        assert_eq!(out.len(), 12);
        // The first quad runs east along row 1 (z = 15 m), 2 m to each side, 1 m up.
        let zs: Vec<f32> = out[..6].iter().map(|v| v.position[2]).collect();
        assert!(
            zs.iter()
                .all(|z| (*z - 13.0).abs() < 1e-4 || (*z - 17.0).abs() < 1e-4)
        );
        assert!(out.iter().all(|v| v.position[1] == 1.0 && v.colour == RED));
        // A repeated cell adds nothing.
        let mut none = Vec::new();
        push_ribbon(
            &mut none,
            &Surface::new(&terrain, 1),
            &[cells[0], cells[0]],
            4.0,
            1.0,
            RED,
        );
        assert!(none.is_empty());
    }

    #[test]
    fn rings_are_clipped_to_the_terrain_and_the_arrow_points_downwind() {
        let terrain = Heightfield::flat(20, 20, 10.0);
        let mut inside = Vec::new();
        let ring = |x: f32| Ring {
            centre_x_m: x,
            centre_z_m: 100.0,
            radius_m: 30.0,
            width_m: 2.0,
            lift_m: 0.5,
        };
        push_ring(&mut inside, &Surface::new(&terrain, 1), &ring(100.0), RED);
        assert_eq!(inside.len(), 72 * 6);
        let mut half = Vec::new();
        push_ring(&mut half, &Surface::new(&terrain, 1), &ring(0.0), RED);
        assert!(!half.is_empty() && half.len() < inside.len() * 2 / 3);

        let mut arrow = Vec::new();
        let west_wind = Wind {
            speed_mps: 5.0,
            from_deg: 270.0,
        };
        push_wind_arrow(&mut arrow, &terrain, west_wind, 200.0, RED);
        assert_eq!(arrow.len(), 9, "a shaft and a head");
        let tip = arrow[7].position;
        let tail_x = arrow[..6]
            .iter()
            .map(|v| v.position[0])
            .fold(f32::MAX, f32::min);
        assert!(tip[0] > tail_x + 10.0, "blows east: {tip:?}");
    }
}
