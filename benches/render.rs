//! Frame time of the offscreen renderer (the app's renderer, no window): the default scene with
//! smoke raised until enough particles are alive, then frames drawn from the orbit camera with
//! the clock moving (so the fire flickers) and the wait for the GPU included.
//! `cargo bench --bench render` reports 1280×720 with ≥ 50 000 particles and 1920×1080 with
//! ≥ 200 000 (the real-GPU target: 60 frames per second, 16.7 ms), then the frame time of a
//! robust run on the default scene with and without an ensemble forecast running on another
//! thread at the same time (as the app's worker runs it), side by side.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use emberpath::render::camera::OrbitCamera;
use emberpath::render::offscreen::{COLOR_FORMAT, Gpu, Target, render_frame};
use emberpath::render::{Frame, Layers, Palette, Renderer};
use emberpath::scenario::{DEFAULT_TOML, Scenario};
use emberpath::sim::World;

fn world_with_particles(rate: &str, at_least: usize) -> Option<World> {
    let text = DEFAULT_TOML.replace(
        "particles_per_burning_cell = 0.03",
        &format!("particles_per_burning_cell = {rate}"),
    );
    let scenario = Scenario::from_toml(&text, Path::new("default.toml (dense smoke)")).ok()?;
    let mut world = World::new(scenario).ok()?;
    while !world.is_finished() {
        world.step();
        if world.smoke().map_or(0, |s| s.particles().len()) >= at_least {
            return Some(world);
        }
    }
    None
}

/// Median and max of frame times, ms.
fn median_max(mut times_ms: Vec<f64>) -> (f64, f64) {
    times_ms.sort_by(f64::total_cmp);
    (times_ms[times_ms.len() / 2], times_ms[times_ms.len() - 1])
}

/// Frames of `world` at `size`, ms each, the first two (mesh and texture) left out, and the
/// stride of the terrain mesh they drew.
fn frame_times(
    gpu: &Gpu,
    world: &World,
    size: (u32, u32),
    frames: usize,
) -> Option<(Vec<f64>, u32)> {
    let target = Target::new(&gpu.device, size.0, size.1, COLOR_FORMAT).ok()?;
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let camera = OrbitCamera::overview(&world.scenario().terrain);
    let mut times_ms = Vec::new();
    for i in 0..frames + 2 {
        let frame = Frame {
            world,
            scene_id: 1,
            camera,
            size_px: size,
            palette: Palette::Natural,
            layers: Layers::default(),
            clock_s: i as f32 / 60.0,
            pins: &[],
        };
        let t = Instant::now();
        render_frame(gpu, &mut renderer, &target, &frame).ok()?;
        if i >= 2 {
            times_ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    Some((times_ms, renderer.terrain_stride().unwrap_or(0)))
}

/// The frame time of a robust run with no forecast running, then with forecasts running back to
/// back on another thread, alternately: on a pool of the worker's default size (one thread fewer
/// than the machine has) and on one of every core.
fn while_forecasting(gpu: &Gpu) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for threads in [emberpath::sim::worker::default_threads(), cores] {
        let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
            println!("no thread pool of {threads}");
            return;
        };
        println!("forecasts on {threads} of {cores} threads:");
        while_forecasting_on(gpu, &pool);
    }
}

fn while_forecasting_on(gpu: &Gpu, pool: &rayon::ThreadPool) {
    let Ok(mut scenario) = Scenario::default_scene() else {
        println!("while forecasting: the default scene did not load");
        return;
    };
    scenario.file.planner.kind = emberpath::PlannerKind::Robust;
    let Ok(mut world) = World::new(scenario) else {
        println!("while forecasting: no route");
        return;
    };
    for _ in 0..30 {
        world.step();
    }
    for size in [(640u32, 360u32), (1280, 720)] {
        let mut idle = Vec::new();
        let mut busy = Vec::new();
        let mut forecasts = 0;
        let mut stride = 0;
        for _round in 0..2 {
            let Some((t, s)) = frame_times(gpu, &world, size, 10) else {
                println!("{}×{}: frame failed", size.0, size.1);
                return;
            };
            stride = s;
            idle.extend(t);
            let stop = AtomicBool::new(false);
            let done = AtomicUsize::new(0);
            let t = std::thread::scope(|scope| {
                scope.spawn(|| {
                    while !stop.load(Ordering::Relaxed) {
                        let _ = pool.install(|| world.run_forecast());
                        done.fetch_add(1, Ordering::Relaxed);
                    }
                });
                let t = frame_times(gpu, &world, size, 10);
                stop.store(true, Ordering::Relaxed);
                t
            });
            forecasts += done.load(Ordering::Relaxed);
            busy.extend(t.map(|(t, _)| t).unwrap_or_default());
        }
        let (im, ix) = median_max(idle);
        let (bm, bx) = median_max(busy);
        println!(
            "{}×{} robust run: frame median {im:.1} ms (max {ix:.1}) with no forecast running, {bm:.1} ms (max {bx:.1}) while {forecasts} forecasts of {} members ran beside it (terrain mesh every {stride} cells)",
            size.0,
            size.1,
            world.scenario().file.forecast.members
        );
    }
}

fn main() {
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(e) => {
            println!("skipped: {e}");
            return;
        }
    };
    println!("adapter: {}", gpu.adapter_info);
    if std::env::var_os("EMBERPATH_BENCH_FORECAST_ONLY").is_some() {
        while_forecasting(&gpu);
        return;
    }
    for (size, particles, rate, frames) in [
        ((1280u32, 720u32), 50_000usize, "0.4", 30usize),
        ((1920, 1080), 200_000, "2.0", 15),
    ] {
        let Some(world) = world_with_particles(rate, particles) else {
            println!(
                "{}×{}: the run ended before {particles} particles were alive",
                size.0, size.1
            );
            continue;
        };
        let Ok(target) = Target::new(&gpu.device, size.0, size.1, COLOR_FORMAT) else {
            println!("{}×{}: no target", size.0, size.1);
            continue;
        };
        let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
        let camera = OrbitCamera::overview(&world.scenario().terrain);
        let mut times_ms = Vec::new();
        for i in 0..frames + 2 {
            let frame = Frame {
                world: &world,
                scene_id: 1,
                camera,
                size_px: size,
                palette: Palette::Paper,
                layers: Layers::default(),
                clock_s: i as f32 / 60.0,
                pins: &[],
            };
            let t = Instant::now();
            if let Err(e) = render_frame(&gpu, &mut renderer, &target, &frame) {
                println!("frame failed: {e}");
                return;
            }
            // The first two frames build the mesh and the cell texture.
            if i >= 2 {
                times_ms.push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
        times_ms.sort_by(f64::total_cmp);
        let median = times_ms[times_ms.len() / 2];
        println!(
            "{}×{} with {} smoke particles: frame median {median:.1} ms ({:.1} fps), max {:.1} ms over {} frames (terrain mesh every {} cells)",
            size.0,
            size.1,
            renderer.smoke_count(),
            1e3 / median,
            times_ms[times_ms.len() - 1],
            times_ms.len(),
            renderer.terrain_stride().unwrap_or(0)
        );
    }
    while_forecasting(&gpu);
}
