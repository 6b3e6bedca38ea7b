//! Simulation step benchmark: the default 1024×1024 scene, with smoke emission raised so that at
//! least 50 000 particles are alive, timing whole steps (fire + smoke + blocked mask + walk +
//! re-plan) on one core; then every shipped scenario in `assets/scenarios/` run to its end, with
//! its median and worst step against the 16.7 ms of a 60 Hz frame (the app steps on a worker
//! thread, so a longer step never holds up a frame, but playing at 60 steps a second needs steps
//! that fit one); then the time slider: each of those runs kept on a timeline
//! ([`emberpath::sim::timeline`]) and every step gone to in a shuffled order, with the
//! timeline's memory; and a `robust` run of the default scene gone back in the same way, with
//! its budget (room for its forecasts) and with the keyframes' alone, where the same seeks are
//! also replayed making their forecasts again, as before the timeline held them.
//! `cargo bench --bench step` (`EMBERPATH_BENCH_TIMELINE_ONLY=1`: that part).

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
            let budget = emberpath::sim::timeline::budget_for(&world);
            scrub_timeline(&name, world, budget, false);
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
    if scrub {
        scrub_robust();
    }
}

/// The default scene under the `robust` planner on a timeline, gone back in (every step once):
/// with its budget, then with the keyframes' alone beside the replays making their forecasts
/// again.
fn scrub_robust() {
    use emberpath::sim::timeline::{DEFAULT_BUDGET_BYTES, budget_for};
    let mut s = Scenario::default_scene().expect("default scene");
    s.file.planner.kind = emberpath::plan::PlannerKind::Robust;
    let world = World::new(s).expect("first route");
    let budget = budget_for(&world);
    scrub_timeline("default.toml, robust", world.clone(), budget, false);
    let name = "default.toml, robust, the keyframes' budget";
    scrub_timeline(name, world, DEFAULT_BUDGET_BYTES, true);
}

/// The run on a timeline with the app's budget for its size, then every step gone to once, in an order
/// shuffled by a fixed permutation (each seek starts from the state the last one left), within
/// `budget` bytes. `remake`:
/// also each step replayed from its keyframe without the forecasts the timeline holds.
fn scrub_timeline(name: &str, mut world: World, budget: usize, remake: bool) {
    use emberpath::sim::timeline::Timeline;
    let mut timeline = Timeline::new(&world, budget);
    let mut peak_bytes = 0;
    while !world.is_finished() {
        timeline.step_on(&mut world);
        timeline.record(&world);
        peak_bytes = peak_bytes.max(timeline.heap_bytes());
    }
    let n = timeline.last_step() + 1;
    // A multiplier coprime with n visits every step once.
    let mut mult = (n * 5 / 8).max(1) | 1;
    while gcd(mult, n) != 1 {
        mult += 2;
    }
    let mut remade_ms = Vec::new();
    let mut times_ms: Vec<f64> = (0..n)
        .map(|k| {
            let step = (k * mult + 7) % n;
            let t = Instant::now();
            let w = timeline.world_at(step).expect("a keyframe");
            let ms = t.elapsed().as_secs_f64() * 1e3;
            assert_eq!(w.steps(), step.min(timeline.last_step()));
            if remake {
                // From the keyframe at or before the step (keyframes lie on multiples of the
                // interval), each step as a World steps on its own.
                let every = timeline.every_steps();
                let mut plain = timeline.world_at(step / every * every).expect("a keyframe");
                let t = Instant::now();
                while plain.steps() < w.steps() && !plain.is_finished() {
                    plain.step();
                }
                remade_ms.push(t.elapsed().as_secs_f64() * 1e3);
                assert_eq!(plain.summary(), w.summary(), "step {step}: the same state");
            }
            ms
        })
        .collect();
    times_ms.sort_by(f64::total_cmp);
    remade_ms.sort_by(f64::total_cmp);
    if let (Some(median), Some(max)) = (remade_ms.get(remade_ms.len() / 2), remade_ms.last()) {
        println!(
            "{name}: the same seeks making their forecasts again: median {median:.1} ms, max {max:.1} ms"
        );
    }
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
