//! Smoke as Lagrangian particles: emitted from burning cells, carried by the wind plus a random
//! walk (turbulent diffusion), lifted by a simple plume rise, removed after their lifetime, and
//! gathered every step into a concentration grid (particles per cell). Cells at or above a
//! threshold are blocked for the planner; the paper's mode blocks any smoke (threshold 1).
//!
//! Particles leave their cell at random moments within the step, and each travels only for the
//! rest of that step, so a plume is continuous rather than a train of puffs one step apart.

use rand_distr::StandardNormal;

use crate::grid::{BitGrid, Cell, Grid};
use crate::rng::{Rng as _, SimRng, seeded};

/// WUI-NITY's speed factor in smoke: β = −101.57·D³ + 49.43·D² − 9.2755·D + 1, with the
/// optical density D clamped to [0, 0.2] m⁻¹ (WUI-NITY, `RoadSegment`, after Jin's walking
/// speeds in irritant smoke); 1 in clear air, 0.31 at D = 0.2.
pub fn visibility_speed_factor(optical_density_per_m: f64) -> f64 {
    let d = optical_density_per_m.clamp(0.0, 0.2);
    ((-101.57 * d + 49.43) * d - 9.2755) * d + 1.0
}

/// Parameters of the smoke model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmokeParams {
    /// Standard deviation of the random walk, metres per √second.
    pub diffusion_m_per_sqrt_s: f64,
    /// How long a particle lives, seconds.
    pub lifetime_s: f64,
    /// Rise speed of fresh smoke, m/s; it slows as the particle ages.
    pub plume_rise_mps: f64,
    /// Particles per cell at which a cell blocks the planner.
    pub block_threshold: f32,
    /// Upper bound on live particles (oldest are dropped first when it is reached); by
    /// default the budget's ([`crate::limits::Limits::max_particles`]).
    pub max_particles: usize,
}

impl Default for SmokeParams {
    fn default() -> Self {
        Self {
            diffusion_m_per_sqrt_s: 1.5,
            lifetime_s: 600.0,
            plume_rise_mps: 2.0,
            block_threshold: 3.0,
            max_particles: usize::try_from(crate::limits::current().max_particles)
                .unwrap_or(usize::MAX),
        }
    }
}

/// One smoke particle, in metres from the map's top-left corner (x east, y south) and height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub x_m: f32,
    pub y_m: f32,
    pub z_m: f32,
    pub age_s: f32,
}

/// Where smoke comes from in one step: a cell and how many particles it emits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emitter {
    pub cell: Cell,
    pub particles: f64,
}

/// The smoke of a scene.
#[derive(Clone, Debug)]
pub struct Smoke {
    params: SmokeParams,
    cell_size_m: f64,
    particles: Vec<Particle>,
    concentration: Grid<f32>,
    /// Cells whose concentration is non-zero, so the next gather clears only those.
    touched: Vec<usize>,
    blocked: BitGrid,
    rng: SimRng,
}

impl Smoke {
    pub fn new(width: u32, height: u32, cell_size_m: f64, params: SmokeParams, seed: u64) -> Self {
        Self {
            params,
            cell_size_m,
            particles: Vec::new(),
            concentration: Grid::new(width, height, 0.0),
            touched: Vec::new(),
            blocked: BitGrid::new(width, height),
            rng: seeded(seed),
        }
    }

    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// Bytes a copy holds on the heap (a timeline's memory budget).
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.particles.as_slice())
            + self.concentration.heap_bytes()
            + std::mem::size_of_val(self.touched.as_slice())
            + self.blocked.heap_bytes()
    }

    /// Particles per cell after the last step.
    pub fn concentration(&self) -> &Grid<f32> {
        &self.concentration
    }

    pub fn params(&self) -> &SmokeParams {
        &self.params
    }

    /// Emits, moves, ages and gathers the particles over `dt_s` with the wind blowing towards
    /// (`wind_east_mps`, `wind_south_mps`).
    pub fn step(
        &mut self,
        dt_s: f64,
        wind_east_mps: f64,
        wind_south_mps: f64,
        emitters: &[Emitter],
    ) {
        let wind = (wind_east_mps, wind_south_mps);
        let mut particles = std::mem::take(&mut self.particles);
        for p in &mut particles {
            self.carry(p, dt_s, wind);
        }
        let cs = self.cell_size_m;
        for e in emitters {
            // A fractional expectation emits its whole part and the rest by chance.
            let mut n = e.particles.floor() as usize;
            if self.rng.random::<f64>() < e.particles.fract() {
                n += 1;
            }
            // More than the cap from one cell would only push out its own particles.
            let cap = self.params.max_particles;
            for _ in 0..n.min(cap) {
                if particles.len() >= cap.saturating_mul(2).max(1) {
                    // Oldest first: they were pushed first.
                    particles.drain(..particles.len() - cap);
                }
                let jitter_x: f64 = self.rng.random();
                let jitter_y: f64 = self.rng.random();
                let mut p = Particle {
                    x_m: ((f64::from(e.cell.x) + jitter_x) * cs) as f32,
                    y_m: ((f64::from(e.cell.y) + jitter_y) * cs) as f32,
                    z_m: 0.0,
                    age_s: 0.0,
                };
                // Emitted at a random moment of the step: carried for what is left of it.
                let left_s = dt_s * self.rng.random::<f64>();
                self.carry(&mut p, left_s, wind);
                particles.push(p);
            }
        }
        if particles.len() > self.params.max_particles {
            // Oldest first: they were pushed first.
            let excess = particles.len() - self.params.max_particles;
            particles.drain(..excess);
        }
        let lifetime = self.params.lifetime_s as f32;
        let (w, h) = (self.concentration.width(), self.concentration.height());
        let (w_m, h_m) = ((f64::from(w) * cs) as f32, (f64::from(h) * cs) as f32);
        particles.retain(|p| {
            p.age_s < lifetime && p.x_m >= 0.0 && p.y_m >= 0.0 && p.x_m < w_m && p.y_m < h_m
        });
        self.particles = particles;
        self.gather();
    }

    /// Moves a particle for `dt_s`: the wind (east, south), a random walk and buoyant rise.
    fn carry(&mut self, p: &mut Particle, dt_s: f64, (east_mps, south_mps): (f64, f64)) {
        let spread = self.params.diffusion_m_per_sqrt_s * dt_s.sqrt();
        let nx: f64 = self.rng.sample(StandardNormal);
        let ny: f64 = self.rng.sample(StandardNormal);
        p.x_m += (east_mps * dt_s + spread * nx) as f32;
        p.y_m += (south_mps * dt_s + spread * ny) as f32;
        // Buoyant rise that decays with age (e-folding over a minute).
        p.z_m += (self.params.plume_rise_mps * dt_s * (-f64::from(p.age_s) / 60.0).exp()) as f32;
        p.age_s += dt_s as f32;
    }

    fn gather(&mut self) {
        let conc = self.concentration.as_mut_slice();
        for &i in &self.touched {
            conc[i] = 0.0;
        }
        self.touched.clear();
        self.blocked.clear();
        let width = self.concentration.width() as usize;
        let cs = self.cell_size_m as f32;
        let threshold = self.params.block_threshold;
        let conc = self.concentration.as_mut_slice();
        for p in &self.particles {
            let x = (p.x_m / cs) as usize;
            if x >= width {
                continue;
            }
            let Some(c) = conc.get_mut((p.y_m / cs) as usize * width + x) else {
                continue;
            };
            let i = (p.y_m / cs) as usize * width + x;
            if *c == 0.0 {
                self.touched.push(i);
            }
            *c += 1.0;
            if *c >= threshold && *c - 1.0 < threshold {
                self.blocked.set_index(i, true);
            }
        }
    }

    /// Cells whose concentration is at or above the threshold.
    pub fn blocked(&self) -> &BitGrid {
        &self.blocked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_visibility_factor_is_wui_nitys_polynomial() {
        assert_eq!(visibility_speed_factor(0.0), 1.0);
        let d: f64 = 0.1;
        let want = -101.57 * d.powi(3) + 49.43 * d.powi(2) - 9.2755 * d + 1.0;
        assert!((visibility_speed_factor(0.1) - want).abs() < 1e-12);
        assert!((visibility_speed_factor(0.2) - 0.309_48).abs() < 1e-4);
        assert_eq!(
            visibility_speed_factor(5.0),
            visibility_speed_factor(0.2),
            "clamped"
        );
        assert_eq!(visibility_speed_factor(-1.0), 1.0, "clamped");
        // It only slows down, more in denser smoke.
        let mut last = 1.0;
        for k in 1..=20 {
            let f = visibility_speed_factor(f64::from(k) * 0.01);
            assert!(f < last && f > 0.0);
            last = f;
        }
    }

    #[test]
    fn particles_drift_with_the_wind_and_block_above_the_threshold() {
        let params = SmokeParams {
            block_threshold: 5.0,
            ..SmokeParams::default()
        };
        let mut smoke = Smoke::new(200, 100, 1.0, params, 11);
        let source = Emitter {
            cell: Cell::new(20, 50),
            particles: 1000.0,
        };
        smoke.step(1.0, 0.0, 0.0, &[source]);
        assert_eq!(smoke.particles().len(), 1000);
        for _ in 0..30 {
            smoke.step(1.0, 3.0, 0.0, &[]);
        }
        let n = smoke.particles().len() as f64;
        let mean_x: f64 = smoke
            .particles()
            .iter()
            .map(|p| f64::from(p.x_m))
            .sum::<f64>()
            / n;
        // Start ≈ 20.5 m; 31 s of random walk plus 30 s at 3 m/s east.
        assert!((mean_x - (20.5 + 90.0)).abs() < 1.5, "{mean_x}");
        assert!(smoke.particles().iter().all(|p| p.z_m > 0.0));
        let blocked = smoke.blocked();
        assert!(blocked.count_ones() > 0);
        for (i, &c) in smoke.concentration().as_slice().iter().enumerate() {
            assert_eq!(blocked.get_index(i), c >= 5.0);
        }
        let total: f32 = smoke.concentration().as_slice().iter().sum();
        assert_eq!(total as usize, smoke.particles().len());
    }

    #[test]
    fn a_step_emits_along_the_step_not_in_one_puff() {
        let mut smoke = Smoke::new(400, 100, 1.0, SmokeParams::default(), 5);
        let source = Emitter {
            cell: Cell::new(10, 50),
            particles: 2000.0,
        };
        // 30 s at 3 m/s east: a particle that left at the step's start is 90 m downwind.
        smoke.step(30.0, 3.0, 0.0, &[source]);
        let ages: Vec<f32> = smoke.particles().iter().map(|p| p.age_s).collect();
        let (lo, hi) = ages
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &t| (a.min(t), b.max(t)));
        let mean = ages.iter().sum::<f32>() / ages.len() as f32;
        assert!(lo < 1.0 && hi > 29.0, "ages {lo}–{hi} s cover the step");
        assert!(
            (mean - 15.0).abs() < 1.0,
            "mean age {mean} s: uniform over the step"
        );
        // So the plume is a continuous streak from the source to 90 m downwind, not one puff.
        let xs: Vec<f32> = smoke.particles().iter().map(|p| p.x_m).collect();
        let near = xs.iter().filter(|&&x| x < 40.0).count();
        let far = xs.iter().filter(|&&x| x > 70.0).count();
        assert!(
            near > 300 && far > 300,
            "{near} near the source, {far} far downwind"
        );
    }

    #[test]
    fn lifetime_and_seed() {
        let params = SmokeParams {
            lifetime_s: 5.0,
            ..SmokeParams::default()
        };
        let run = |seed| {
            let mut s = Smoke::new(50, 50, 2.0, params, seed);
            s.step(
                1.0,
                0.5,
                0.5,
                &[Emitter {
                    cell: Cell::new(10, 10),
                    particles: 20.5,
                }],
            );
            s
        };
        assert_eq!(run(4).particles(), run(4).particles());
        assert_ne!(run(4).particles(), run(5).particles());
        let mut s = run(4);
        for _ in 0..5 {
            s.step(1.0, 0.0, 0.0, &[]);
        }
        assert!(s.particles().is_empty(), "all older than their lifetime");
    }
}
