//! Frame time of the offscreen renderer (the app's renderer, no window): the default scene with
//! smoke raised until enough particles are alive, then frames drawn from the orbit camera with
//! the clock moving (so the fire flickers) and the wait for the GPU included.
//! `cargo bench --bench render` reports 1280×720 with ≥ 50 000 particles and 1920×1080 with
//! ≥ 200 000 (the real-GPU target: 60 frames per second, 16.7 ms).

use std::path::Path;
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

fn main() {
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(e) => {
            println!("skipped: {e}");
            return;
        }
    };
    println!("adapter: {}", gpu.adapter_info);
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
            "{}×{} with {} smoke particles: frame median {median:.1} ms ({:.1} fps), max {:.1} ms over {} frames",
            size.0,
            size.1,
            renderer.smoke_count(),
            1e3 / median,
            times_ms[times_ms.len() - 1],
            times_ms.len()
        );
    }
}
