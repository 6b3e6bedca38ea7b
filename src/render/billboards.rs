//! Camera-facing quads: smoke particles (soft puffs, fainter where the smoke is thin and as it
//! ages) and markers (start, goal, the evacuee, pins).

use glam::Vec3;

use super::gpu_data::{Billboard, BillboardStyle};
use super::world_space::{VERTICAL_EXAGGERATION, cell_at, world_from_cell};
use crate::grid::Cell;
use crate::smoke::Smoke;
use crate::style::{SMOKE_RGB, rgba};
use crate::terrain::Heightfield;

/// One billboard per smoke particle over the terrain, into `out`; `base_half_m` is the half
/// size of a fresh puff (it grows to 2.5× with age).
pub fn push_smoke(
    out: &mut Vec<Billboard>,
    terrain: &Heightfield,
    smoke: &Smoke,
    base_half_m: f32,
) {
    let conc = smoke.concentration();
    let threshold = smoke.params().block_threshold.max(1e-3);
    let lifetime = smoke.params().lifetime_s.max(1.0) as f32;
    let [r, g, b, _] = rgba(SMOKE_RGB, 0.0);
    out.reserve(smoke.particles().len());
    for p in smoke.particles() {
        let Some(cell) = cell_at(terrain, p.x_m, p.y_m) else {
            continue;
        };
        let ground = terrain.elevation_m(cell) as f32 * VERTICAL_EXAGGERATION;
        let density = conc.get(cell).copied().unwrap_or(0.0) / threshold;
        let age = (p.age_s / lifetime).clamp(0.0, 1.0);
        let alpha = (0.06 + 0.3 * density.min(1.0)) * (1.0 - age).sqrt();
        let half = base_half_m * (1.0 + 1.5 * age);
        let centre = Vec3::new(
            p.x_m,
            ground + p.z_m * VERTICAL_EXAGGERATION + half * 0.5,
            p.y_m,
        );
        out.push(Billboard::new(
            centre,
            half,
            [r, g, b, alpha],
            BillboardStyle::Smoke,
        ));
    }
}

/// A marker disc standing on `cell`, `half_m` in half size.
pub fn marker(terrain: &Heightfield, cell: Cell, rgb: [u8; 3], half_m: f32) -> Billboard {
    let p = world_from_cell(terrain, cell);
    Billboard::new(
        p + Vec3::Y * half_m,
        half_m,
        rgba(rgb, 1.0),
        BillboardStyle::Marker,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smoke::{Emitter, SmokeParams};

    #[test]
    fn smoke_puffs_sit_over_their_particles_and_fade_with_age() {
        let terrain = Heightfield::flat(40, 40, 10.0);
        let mut smoke = Smoke::new(40, 40, 10.0, SmokeParams::default(), 3);
        let source = Emitter {
            cell: Cell::new(20, 20),
            particles: 50.0,
        };
        smoke.step(10.0, 0.0, 0.0, &[source]);
        let mut out = Vec::new();
        push_smoke(&mut out, &terrain, &smoke, 5.0);
        assert_eq!(out.len(), smoke.particles().len());
        for (b, p) in out.iter().zip(smoke.particles()) {
            assert_eq!((b.centre_size[0], b.centre_size[2]), (p.x_m, p.y_m));
            assert!(b.centre_size[3] >= 5.0 && b.style == 0.0);
            assert!(b.colour[3] > 0.0 && b.colour[3] <= 0.36);
        }
        for _ in 0..30 {
            smoke.step(10.0, 0.0, 0.0, &[]);
        }
        let mut old = Vec::new();
        push_smoke(&mut old, &terrain, &smoke, 5.0);
        let mean_alpha =
            |v: &[Billboard]| v.iter().map(|b| b.colour[3]).sum::<f32>() / v.len() as f32;
        assert!(
            mean_alpha(&old) < mean_alpha(&out),
            "older smoke is fainter"
        );
        let m = marker(&terrain, Cell::new(2, 3), [255, 0, 0], 4.0);
        assert_eq!(m.centre_size, [25.0, 4.0, 35.0, 4.0]);
        assert_eq!(m.style, 1.0);
    }
}
