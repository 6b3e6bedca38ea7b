//! Simulation step benchmark: the default 1024×1024 scene, with smoke emission raised so that at
//! least 50 000 particles are alive, timing whole steps (fire + smoke + blocked mask + walk +
//! re-plan) on one core; then every shipped scenario in `assets/scenarios/` run to its end, with
//! its median and worst step against the 16.7 ms of a 60 Hz frame (the app steps on a worker
//! thread, so a longer step never holds up a frame, but playing at 60 steps a second needs steps
//! that fit one); then the time slider: each of those runs kept on a timeline
//! ([`emberpath::sim::timeline`]) and every step gone to in a shuffled order, with the
//! timeline's memory. `cargo bench --bench step` (`EMBERPATH_BENCH_TIMELINE_ONLY=1`: that part).

use std::path::Path;
use std::time::Instant;

use emberpath::scenario::{DEFAULT_TOML, Scenario};
use emberpath::sim::World;

fn main() {
    if std::env::var_os("EMBERPATH_BENCH_TIMELINE_ONLY").is_some() {
        shipped_scenarios(true);
        return;
    }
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
    } else {
        println!(
            "default 1024² scene: {} steps with ≥ 50 000 particles (median {} particles): step median {:.2} ms, max {:.2} ms (target ≤ 10 ms)",
            times_ms.len(),
            particles[particles.len() / 2],
            times_ms[times_ms.len() / 2],
            times_ms[times_ms.len() - 1]
        );
    }
    shipped_scenarios(false);
    shipped_scenarios(true);
}

/// Each scenario of `assets/scenarios/` from start to end: the steps the app would take (or,
/// `scrub`, the time slider's seeks over them).
fn shipped_scenarios(scrub: bool) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("assets/scenarios")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for file in files {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let scenario = match Scenario::load(&file) {
            Ok(s) => s,
            // The Andorra scenario needs ../shared/data; say so rather than fail the bench.
            Err(e) => {
                println!("{name}: skipped ({e})");
                continue;
            }
        };
        let (w, h) = (scenario.map.width(), scenario.map.height());
        let mut world = World::new(scenario).expect("first route");
        if scrub {
            scrub_timeline(&name, world);
            continue;
        }
        let mut times_ms = Vec::new();
        while !world.is_finished() {
            let t = Instant::now();
            world.step();
            times_ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times_ms.sort_by(f64::total_cmp);
        let over = times_ms.iter().filter(|&&t| t > 1000.0 / 60.0).count();
        println!(
            "{name} ({w}×{h}): {} steps, step median {:.2} ms, max {:.2} ms, {over} over a 60 Hz frame",
            times_ms.len(),
            times_ms[times_ms.len() / 2],
            times_ms[times_ms.len() - 1],
        );
    }
}

/// The run on a timeline with the app's budget for its size, then every step gone to once, in an order
/// shuffled by a fixed permutation (each seek starts from the state the last one left).
fn scrub_timeline(name: &str, mut world: World) {
    use emberpath::sim::timeline::{Timeline, budget_for};
    let budget = budget_for(&world);
    let mut timeline = Timeline::new(&world, budget);
    let mut peak_bytes = 0;
    while !world.is_finished() {
        world.step();
        timeline.record(&world);
        peak_bytes = peak_bytes.max(timeline.heap_bytes());
    }
    let n = timeline.last_step() + 1;
    // A multiplier coprime with n visits every step once.
    let mut mult = (n * 5 / 8).max(1) | 1;
    while gcd(mult, n) != 1 {
        mult += 2;
    }
    let mut times_ms: Vec<f64> = (0..n)
        .map(|k| {
            let step = (k * mult + 7) % n;
            let t = Instant::now();
            let w = timeline.world_at(step).expect("a keyframe");
            let ms = t.elapsed().as_secs_f64() * 1e3;
            assert_eq!(w.steps(), step.min(timeline.last_step()));
            ms
        })
        .collect();
    times_ms.sort_by(f64::total_cmp);
    println!(
        "{name}: timeline of {n} steps, {} keyframes every {} steps, {:.0} MB (peak {:.0} MB, budget {:.0} MB); going to a step: median {:.1} ms, max {:.1} ms (target ≤ 100 ms median)",
        timeline.keyframes(),
        timeline.every_steps(),
        timeline.heap_bytes() as f64 / 1e6,
        peak_bytes as f64 / 1e6,
        budget as f64 / 1e6,
        times_ms[times_ms.len() / 2],
        times_ms[times_ms.len() - 1],
    );
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}
