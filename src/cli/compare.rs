//! `emberpath compare`: which planner gets people out, over many varied runs of a scenario.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;

use emberpath::PlannerKind;
use emberpath::scenario::Scenario;
use emberpath::sim::compare::compare;

/// Compare the planners over many varied runs of a scenario.
///
/// Run a scenario many times, varying the ignitions (up to 5 % of the map) and the wind (±30°,
/// ×0.7–1.3) by seed, with each planner: paper-compat, paper, optimal (re-planning) and
/// time-aware. Prints per planner the escape rate, mean route cost and travel time of the
/// escaped runs, and the smallest safety margin seen.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scenario file (TOML); default: the embedded default scene.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Runs per planner.
    #[arg(long, default_value_t = 50)]
    runs: u32,
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    if args.runs == 0 {
        bail!("--runs 0: at least one run is needed");
    }
    let base = match &args.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::default_scene().context("building the embedded default scene")?,
    };
    let planners = [
        PlannerKind::PaperCompat,
        PlannerKind::Paper,
        PlannerKind::Optimal,
        PlannerKind::TimeAware,
    ];
    let bar = indicatif::ProgressBar::new(u64::from(args.runs) * planners.len() as u64);
    let table =
        compare(&base, args.runs, &planners, || bar.inc(1)).context("running the comparison")?;
    bar.finish_and_clear();
    if args.json {
        println!("{}", serde_json::to_string(&table)?);
        return Ok(ExitCode::SUCCESS);
    }
    let opt = |v: Option<f64>, digits: usize| {
        v.map_or_else(|| "–".to_string(), |x| format!("{x:.digits$}"))
    };
    println!("{} ({} runs per planner)", base.name, args.runs);
    println!(
        "| planner | escaped | overtaken | trapped | mean route cost | mean travel time (s) | smallest margin (s) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for s in &table {
        println!(
            "| {} | {:.0} % | {} | {} | {} | {} | {} |",
            s.planner,
            s.escape_rate() * 100.0,
            s.overtaken,
            s.trapped,
            opt(s.mean_route_cost, 1),
            opt(s.mean_travel_time_s, 0),
            opt(s.min_margin_s, 0),
        );
    }
    Ok(ExitCode::SUCCESS)
}
