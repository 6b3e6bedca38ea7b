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
    /// Write the run as an animation instead of one frame: GIF (`--out run.gif`) or APNG
    /// (`--out run.png`), each frame captioned with its time, wind and outcome.
    #[arg(long)]
    animate: bool,
    /// With --animate: the first step drawn (default 0, or --step).
    #[arg(long, requires = "animate")]
    from_step: Option<u64>,
    /// With --animate: the last step drawn (default: where the run ends).
    #[arg(long, requires = "animate")]
    to_step: Option<u64>,
    /// With --animate: draw every K-th step (the last step is always drawn).
    #[arg(long, requires = "animate", default_value_t = 1)]
    every: u64,
    /// With --animate: frames a second (at most 50).
    #[arg(long, requires = "animate", default_value_t = 10.0, value_parser = super::parse_positive)]
    fps: f64,
    /// Where to write the PNG (or, with --animate, the GIF or APNG).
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
    if args.animate {
        return animate(args);
    }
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
    let mut world = first_world(&args)?;
    while world.steps() < args.step && !world.is_finished() {
        world.step();
    }
    let gpu = Gpu::new()?;
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let frame = frame_of(&args, &world, 0.0);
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

/// The run asked for at step 0, its first route planned.
fn first_world(args: &RenderArgs) -> anyhow::Result<World> {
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
    World::new(scenario).context("planning the first route")
}

/// What the renderer draws of `world` with the command's view, palette and layers.
fn frame_of<'a>(args: &RenderArgs, world: &'a World, clock_s: f32) -> Frame<'a> {
    let terrain = &world.scenario().terrain;
    let camera = match args.view {
        View::Orbit => {
            OrbitCamera::overview_for_aspect(terrain, args.size.0 as f32 / args.size.1 as f32)
        }
        View::Top => OrbitCamera::top_down(terrain),
    };
    Frame {
        world,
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
        clock_s,
        pins: &[],
    }
}

/// The steps an animation draws: `from`, every `every` steps to `to`, and `to` itself.
fn frame_steps(from: u64, to: u64, every: u64) -> Vec<u64> {
    let mut steps: Vec<u64> = (from..=to).step_by(every.max(1) as usize).collect();
    if steps.last() != Some(&to) {
        steps.push(to);
    }
    steps
}

/// `render --animate`: the run from --from-step to --to-step as a GIF or APNG, written under
/// a temporary name and renamed into place once complete.
fn animate(args: RenderArgs) -> anyhow::Result<ExitCode> {
    use emberpath::render::animation::{AnimationFormat, AnimationWriter, MAX_FPS};
    let format = AnimationFormat::from_path(&args.out).ok_or_else(|| {
        anyhow::anyhow!(
            "--out {}: an animation is written as GIF (.gif) or APNG (.png); give one of those",
            args.out.display()
        )
    })?;
    if args.every == 0 {
        bail!("--every 0: give a step interval of at least 1");
    }
    if args.fps > MAX_FPS {
        bail!("--fps {}: at most {MAX_FPS} frames a second", args.fps);
    }
    let mut world = first_world(&args)?;
    // Where the run ends, found before anything is drawn: a range outside it is refused
    // without an output, and the APNG's frame count is known up front.
    let duration_steps =
        (world.scenario().file.run.duration_s / world.scenario().file.run.step_s).ceil() as u64;
    let from = args.from_step.unwrap_or(args.step);
    let mut probe = world.clone();
    let limit = args.to_step.unwrap_or(u64::MAX).max(from);
    while probe.steps() < limit && !probe.is_finished() {
        probe.step();
    }
    let end = probe.steps();
    let why = if probe.is_finished() {
        format!("the run ends at step {end} ({})", probe.outcome().name())
    } else {
        format!("the run lasts {duration_steps} steps")
    };
    if from > end {
        bail!("--from-step {from}: outside the run ({why})");
    }
    let to = match args.to_step {
        Some(to) if to < from => bail!("--to-step {to}: before --from-step {from}"),
        Some(to) if to > end => bail!("--to-step {to}: outside the run ({why})"),
        Some(to) => to,
        None => end,
    };
    drop(probe);
    let steps = frame_steps(from, to, args.every);
    let gpu = Gpu::new()?;
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let mut out = emberpath::io::PendingFile::create(&args.out)
        .with_context(|| format!("--out {}: cannot write there", args.out.display()))?;
    let bar = indicatif::ProgressBar::new(steps.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} frames ({elapsed}, {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message("rendering");
    let timer = Instant::now();
    let look = {
        let f = frame_of(&args, &world, 0.0);
        emberpath::render::animation::Look {
            size_px: f.size_px,
            palette: f.palette,
            layers: f.layers,
            camera: f.camera,
        }
    };
    emberpath::render::animation::write_run(
        &gpu,
        &mut renderer,
        &mut world,
        &steps,
        &look,
        AnimationWriter::new(out.file(), format, args.size, steps.len() as u32, args.fps)?,
        |_| bar.inc(1),
    )?;
    bar.finish_and_clear();
    out.commit()
        .with_context(|| format!("writing {}", args.out.display()))?;
    let secs = timer.elapsed().as_secs_f64();
    println!(
        "animated {} steps {from}–{to} ({} frames, every {}) at {}×{} on {} in {:.1} s ({:.1} frames/s): {}",
        world.scenario().name,
        steps.len(),
        args.every,
        args.size.0,
        args.size.1,
        gpu.adapter_info,
        secs,
        steps.len() as f64 / secs.max(1e-9),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::frame_steps;

    #[test]
    fn frames_cover_the_range_and_end_on_its_last_step() {
        assert_eq!(frame_steps(0, 10, 4), vec![0, 4, 8, 10]);
        assert_eq!(frame_steps(3, 3, 1), vec![3]);
        assert_eq!(frame_steps(0, 8, 4), vec![0, 4, 8]);
    }
}
