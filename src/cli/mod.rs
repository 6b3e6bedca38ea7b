//! One file per command; each turns arguments into calls on the library and prints results.

mod compare;
mod demo_map;
mod departure;
mod detect_fire;
mod fire_behavior;
mod import_osm;
mod plan;
#[cfg(feature = "app")]
mod render;
mod scen;
pub mod signals;
mod simulate;
mod spot_distance;
#[cfg(not(feature = "app"))]
mod without_app;
#[cfg(not(feature = "app"))]
use without_app as render;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use emberpath::Cell;

/// Wildfire escape routes on road-condition maps.
///
/// Maps are rasters of good road, bad road and background: the paper's colour masks (green =
/// good, white = bad, black = background; any common image format) or Moving AI `.map` grids
/// (`.` `G` `S` passable). Coordinates are `X,Y` with X the column and Y the row, (0,0) top left.
#[derive(Debug, Parser)]
///
/// With no command it opens the interactive 3D app on the embedded default scene (or
/// --scenario); without a display or GPU use `emberpath simulate` or `emberpath render`.
#[command(
    name = "emberpath",
    version,
    propagate_version = true,
    args_conflicts_with_subcommands = true
)]
#[cfg_attr(
    not(feature = "app"),
    command(
        after_help = "This build has no app feature (--no-default-features): the app (no command), `render` and Rerun recordings are not in it."
    )
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    app: AppArgs,
    /// The largest grid any input may make, in cells (default 100 000 000, or
    /// EMBERPATH_MAX_CELLS); the other limits are set by EMBERPATH_MAX_* variables.
    #[arg(long, global = true, value_name = "CELLS", value_parser = emberpath::limits::parse_limit)]
    pub max_cells: Option<u64>,
}

/// Options of the app (no command).
#[derive(Debug, clap::Args)]
struct AppArgs {
    /// Scenario file (TOML) to open; default: the embedded default scene.
    #[arg(long)]
    scenario: Option<std::path::PathBuf>,
    /// Close the window after this many frames (smoke tests, screenshots).
    #[arg(long)]
    frames: Option<u64>,
    /// With --frames: save the window's content to this PNG before closing.
    #[arg(long, requires = "frames")]
    screenshot: Option<std::path::PathBuf>,
    /// Start the simulation playing.
    #[arg(long)]
    play: bool,
    /// Folder the panel's "Record .rrd", "Export route" and "Save view" write into.
    #[arg(long, value_name = "DIR")]
    out_dir: Option<std::path::PathBuf>,
    /// The Rerun viewer "Spawn Rerun" starts (default: `rerun` on the PATH).
    #[arg(long, value_name = "EXE")]
    rerun_viewer: Option<std::path::PathBuf>,
}

#[derive(Debug, Subcommand)]
enum Command {
    Plan(plan::PlanArgs),
    Scen(scen::ScenArgs),
    DemoMap(demo_map::DemoMapArgs),
    FireBehavior(fire_behavior::FireBehaviorArgs),
    SpotDistance(spot_distance::SpotDistanceArgs),
    Simulate(simulate::SimulateArgs),
    Compare(compare::CompareArgs),
    CompareMerge(compare::MergeArgs),
    Departure(departure::DepartureArgs),
    ImportOsm(import_osm::ImportOsmArgs),
    DetectFire(detect_fire::DetectFireArgs),
    Render(render::RenderArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let Some(command) = cli.command else {
        #[cfg(not(feature = "app"))]
        return Err(without_app::missing(
            "the interactive app (emberpath with no command)",
        ));
        #[cfg(feature = "app")]
        return run_app(cli.app);
    };
    match command {
        Command::Plan(args) => plan::run(args),
        Command::Scen(args) => scen::run(args),
        Command::DemoMap(args) => demo_map::run(args),
        Command::FireBehavior(args) => fire_behavior::run(args),
        Command::SpotDistance(args) => spot_distance::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Compare(args) => compare::run(args),
        Command::CompareMerge(args) => compare::run_merge(args),
        Command::Departure(args) => departure::run(args),
        Command::ImportOsm(args) => import_osm::run(args),
        Command::DetectFire(args) => detect_fire::run(args),
        Command::Render(args) => render::run(args),
    }
}

/// The interactive app (no command).
#[cfg(feature = "app")]
fn run_app(a: AppArgs) -> anyhow::Result<ExitCode> {
    emberpath::app::run(emberpath::app::AppOptions {
        scenario: a.scenario,
        frames: a.frames,
        screenshot: a.screenshot.clone(),
        play: a.play,
        out_dir: a.out_dir,
        rerun_viewer: a.rerun_viewer,
        ..Default::default()
    })?;
    if let Some(path) = a.screenshot
        && !path.exists()
    {
        anyhow::bail!(
            "the window closed before its screenshot {} was saved",
            path.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Refuses, before any work, outputs that could not be written: each `(flag, path)` named.
pub fn check_outputs<'a>(
    outputs: impl IntoIterator<Item = (&'a str, Option<&'a std::path::Path>)>,
) -> anyhow::Result<()> {
    for (flag, path) in outputs {
        if let Some(path) = path {
            emberpath::io::check_output(path).map_err(|e| {
                anyhow::anyhow!("{flag} {}: cannot write there: {e}", path.display())
            })?;
        }
    }
    Ok(())
}

/// Parses `X,Y` into a cell, for clap.
pub fn parse_cell(text: &str) -> Result<Cell, String> {
    let bad = || format!("expected X,Y (two non-negative integers, column then row), got {text:?}");
    let (x, y) = text.split_once(',').ok_or_else(bad)?;
    let x: u32 = x.trim().parse().map_err(|_| bad())?;
    let y: u32 = y.trim().parse().map_err(|_| bad())?;
    Ok(Cell::new(x, y))
}

/// Parses a strictly positive, finite number, for clap.
pub fn parse_positive(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && *v > 0.0)
        .ok_or_else(|| format!("expected a positive number, got {text:?}"))
}

/// Parses a number in `lo..=hi` (above `lo` when `lo` is 0), for clap; `what` names it.
fn parse_bounded(text: &str, lo: f64, hi: f64, what: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && (*v > lo || (lo > 0.0 && *v == lo)) && *v <= hi)
        .ok_or_else(|| format!("expected {what}, got {text:?}"))
}

/// A cell size in metres: above 0, at most 100 km.
pub fn parse_cell_size(text: &str) -> Result<f64, String> {
    parse_bounded(
        text,
        0.0,
        100_000.0,
        "a cell size above 0 and at most 100000 m",
    )
}

/// A travel speed in m/s: above 0, at most 100.
pub fn parse_speed(text: &str) -> Result<f64, String> {
    parse_bounded(text, 0.0, 100.0, "a speed above 0 and at most 100 m/s")
}

/// The cost of a straight step on bad road: above 0, at most a million.
pub fn parse_cost(text: &str) -> Result<f64, String> {
    parse_bounded(text, 0.0, 1.0e6, "a cost above 0 and at most 1000000")
}
