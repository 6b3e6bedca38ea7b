//! `emberpath render`: one frame of a scenario with the app's renderer, no window.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};

use emberpath::render::camera::OrbitCamera;
use emberpath::render::offscreen::{Gpu, render_image};
use emberpath::render::{Frame, Layers, Palette, Renderer, offscreen::COLOR_FORMAT};
use emberpath::scenario::Scenario;
use emberpath::sim::World;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum View {
    /// From the south-south-west and above, the whole map in view.
    Orbit,
    /// Straight down, north up.
    Top,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PaletteArg {
    /// Good road green, bad road white, the rest near-black (the paper's colours).
    Paper,
    /// Vegetation and rock by elevation, asphalt and dirt roads.
    Natural,
}

/// Render a scenario at a step to a PNG with the app's renderer, without a window: terrain
/// coloured by road class, burned and burning ground, smoke, the route (red) and the start
/// (blue), goal (yellow) and evacuee (white).
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scenario file (TOML); default: the embedded default scene.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Simulate this many steps first (stops early if the run ends).
    #[arg(long, default_value_t = 0)]
    step: u64,
    /// Camera.
    #[arg(long, value_enum, default_value = "orbit")]
    view: View,
    /// Ground colours (the app opens in the natural palette too).
    #[arg(long, value_enum, default_value = "natural")]
    palette: PaletteArg,
    /// Image size, WIDTHxHEIGHT pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// Plan with this planner instead of the scenario's (optimal, paper, paper-compat,
    /// time-aware, robust, clairvoyant).
    #[arg(long)]
    planner: Option<String>,
    /// Colour road cells by the minutes left to leave them safely (the robust planner's
    /// forecast: with --planner robust or a robust scenario), as the app's departure layer.
    #[arg(long)]
    departure: bool,
    /// Where to write the PNG.
    #[arg(long)]
    out: PathBuf,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("expected WIDTHxHEIGHT, e.g. 1280x720 (each 1–8192), got {text:?}");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([("--out", Some(args.out.as_path()))])?;
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_lowercase);
    if ext.as_deref() != Some("png") {
        bail!(
            "--out {}: the image is written as PNG; give a .png path",
            args.out.display()
        );
    }
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => Scenario::default_scene().context("building the embedded default scene")?,
    };
    if let Some(name) = &args.planner {
        scenario.file.planner.kind = name
            .parse()
            .map_err(|e| anyhow::anyhow!("--planner {name}: {e}"))?;
    }
    if args.departure && scenario.file.planner.kind != emberpath::PlannerKind::Robust {
        bail!(
            "--departure: the departure layer comes with the robust planner's forecast, and this run plans with {}; add --planner robust",
            scenario.file.planner.kind
        );
    }
    let mut world = World::new(scenario).context("planning the first route")?;
    while world.steps() < args.step && !world.is_finished() {
        world.step();
    }
    let gpu = Gpu::new()?;
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let terrain = &world.scenario().terrain;
    let camera = match args.view {
        View::Orbit => {
            OrbitCamera::overview_for_aspect(terrain, args.size.0 as f32 / args.size.1 as f32)
        }
        View::Top => OrbitCamera::top_down(terrain),
    };
    let frame = Frame {
        world: &world,
        scene_id: 1,
        camera,
        size_px: args.size,
        palette: match args.palette {
            PaletteArg::Paper => Palette::Paper,
            PaletteArg::Natural => Palette::Natural,
        },
        layers: Layers {
            departure: args.departure,
            ..Layers::default()
        },
        clock_s: 0.0,
        pins: &[],
    };
    let timer = Instant::now();
    let image = render_image(&gpu, &mut renderer, &frame)?;
    let render_ms = timer.elapsed().as_secs_f64() * 1e3;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("encoding the PNG")?;
    emberpath::io::write_atomically(&args.out, &png)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "rendered {} at step {} ({:?}) on {} in {:.0} ms: {} ({}×{}, {} smoke particles)",
        world.scenario().name,
        world.steps(),
        world.outcome(),
        gpu.adapter_info,
        render_ms,
        args.out.display(),
        args.size.0,
        args.size.1,
        renderer.smoke_count()
    );
    Ok(ExitCode::SUCCESS)
}
