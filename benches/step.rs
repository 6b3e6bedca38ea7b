//! Simulation step benchmark: the default 1024×1024 scene, with smoke emission raised so that at
//! least 50 000 particles are alive, timing whole steps (fire + smoke + blocked mask + walk +
//! re-plan) on one core. `cargo bench --bench step`.

use std::path::Path;
use std::time::Instant;

use emberpath::scenario::{DEFAULT_TOML, Scenario};
use emberpath::sim::World;

fn main() {
    let text = DEFAULT_TOML.replace(
        "particles_per_burning_cell = 0.03",
        "particles_per_burning_cell = 0.4",
    );
    let scenario = Scenario::from_toml(&text, Path::new("default.toml (dense smoke)"))
        .expect("valid scenario");
    let mut world = World::new(scenario).expect("first route");
    let mut times_ms = Vec::new();
    let mut particles = Vec::new();
    while !world.is_finished() && times_ms.len() < 60 {
        let t = Instant::now();
        world.step();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let n = world.smoke().map_or(0, |s| s.particles().len());
        if n >= 50_000 {
            times_ms.push(ms);
            particles.push(n);
        }
    }
    times_ms.sort_by(f64::total_cmp);
    particles.sort_unstable();
    if times_ms.is_empty() {
        println!("the run ended before 50 000 particles were alive");
        return;
    }
    println!(
        "default 1024² scene: {} steps with ≥ 50 000 particles (median {} particles): step median {:.2} ms, max {:.2} ms (target ≤ 10 ms)",
        times_ms.len(),
        particles[particles.len() / 2],
        times_ms[times_ms.len() / 2],
        times_ms[times_ms.len() - 1]
    );
}
