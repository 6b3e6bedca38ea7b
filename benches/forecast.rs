//! Forecast benchmark: ensembles of fire and smoke on the default 1024² scene, and the robust
//! re-plan (its searches and exact P(safe)) on them. `cargo bench --bench forecast`.
//!
//! Targets: 32 members over 3600 s in ≤ 1.0 s wall on 2 cores; the robust re-plan ≤ 20 ms at 32
//! members. Prints the scaling with members and threads, each figure the median of a few runs.

use std::time::Instant;

use emberpath::scenario::{ForecastParams, Scenario};
use emberpath::sim::World;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut scenario = Scenario::default_scene().expect("the default scene");
    scenario.file.planner.kind = emberpath::PlannerKind::Robust;
    let base = World::new(scenario.clone()).expect("first route");
    let repeats = 3;
    for at_s in [0.0, 600.0] {
        let mut world = base.environment_at(at_s);
        world.refresh_forecast();
        let particles = world.smoke().map_or(0, |s| s.particles().len());
        println!(
            "default 1024² scene at {at_s:.0} s ({} burned cells so far, {particles} smoke particles):",
            world
                .burn_time_s()
                .as_slice()
                .iter()
                .filter(|t| t.is_finite())
                .count()
        );
        // Where the time goes: the same members without smoke.
        {
            let mut no_smoke = world.clone();
            no_smoke.drop_smoke_for_bench();
            let params = ForecastParams::default();
            let times: Vec<f64> = (0..repeats)
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(no_smoke.run_forecast_with(&params).expect("a forecast"));
                    t.elapsed().as_secs_f64()
                })
                .collect();
            println!(
                "  32 members, fire only (no smoke), all threads: {:.3} s",
                median(times)
            );
        }
        let quick = std::env::var_os("EMBERPATH_BENCH_QUICK").is_some();
        for threads in [1usize, 2] {
            if quick && threads == 1 {
                continue;
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            for members in [8u32, 16, 32, 64] {
                if quick && members != 32 {
                    continue;
                }
                let params = ForecastParams {
                    members,
                    ..ForecastParams::default()
                };
                let times: Vec<f64> = (0..repeats)
                    .map(|_| {
                        let t = Instant::now();
                        let o = pool
                            .install(|| world.run_forecast_with(&params))
                            .expect("a forecast");
                        std::hint::black_box(&o);
                        t.elapsed().as_secs_f64()
                    })
                    .collect();
                let target = if members == 32 && threads == 2 {
                    " (target ≤ 1.0 s)"
                } else {
                    ""
                };
                println!(
                    "  {members:>2} members over 3600 s, {threads} thread(s): {:.3} s{target}",
                    median(times)
                );
            }
        }
        // The robust re-plan at 32 members: every level's search and the exact P(safe).
        let times: Vec<f64> = (0..20)
            .map(|_| {
                let t = Instant::now();
                let c = world.robust_candidate();
                std::hint::black_box(&c);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let found = world.robust_candidate().map(|(r, p)| (r.cells.len(), p));
        // Where the re-plan's time goes: the deterministic prediction, each level's search
        // alone on one thread, and P(safe) of a route.
        let o = world.outlook().expect("a forecast");
        let e = &o.ensemble;
        let margin = world.scenario().file.planner.safety_margin_s;
        let time_ms = |f: &mut dyn FnMut()| {
            let v: Vec<f64> = (0..7)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            median(v)
        };
        let predict = time_ms(&mut || {
            std::hint::black_box(world.predicted_fire_arrival_s());
        });
        let mut parts = format!("prediction {predict:.1} ms");
        for (q, level) in o.quantiles.iter().zip(&o.levels) {
            let mut found = false;
            let ms = time_ms(&mut || {
                let r = emberpath::plan::time_aware::fastest_route_where(
                    &world.scenario().map,
                    Some(world.blocked()),
                    world.scenario().file.evacuee.speeds(),
                    world.time_landmarks(),
                    world.evacuee(),
                    world.time_s(),
                    world.exits(),
                    |i, t| t + margin <= e.tick_time_s(level[i]),
                );
                found = r.is_ok();
                if let Ok(r) = r {
                    std::hint::black_box(e.p_safe(&r.cells, &r.times_s, margin));
                }
            });
            parts += &format!(
                ", level {q}: {ms:.1} ms ({})",
                if found { "route" } else { "none" }
            );
        }
        println!("  one thread each: {parts}");
        println!(
            "  robust re-plan (4 levels + P(safe), 32 members): median {:.2} ms, max {:.2} ms (target ≤ 20 ms); route {:?}",
            median(times.clone()),
            times.iter().cloned().fold(0.0, f64::max),
            found
        );
    }
}
