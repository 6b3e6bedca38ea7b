//! `emberpath scen`: every problem of a Moving AI scenario file, checked against its optimum.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use serde_json::json;

use emberpath::roads::movingai;
use emberpath::{CostModel, Planner, PlannerKind, RoadMap};

/// Check the optimal planner on every problem of a Moving AI scenario file.
///
/// Runs every problem of a Moving AI `.scen` file with the optimal planner (unit costs, √2
/// diagonals, no corner cutting) and compare each length with the file's optimum
/// (|ours − theirs| ≤ 1e-4·max(1, theirs)). Exits non-zero on any mismatch.
#[derive(Debug, Args)]
pub struct ScenArgs {
    /// The scenario file (version 1 format).
    scen: PathBuf,
    /// The map; by default the file beside the scenario named by the basename of its map field.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Plan with the plain octile heuristic instead of precomputed landmark bounds.
    #[arg(long)]
    no_landmarks: bool,
}

/// Tolerance of the comparison, relative to max(1, optimum).
const TOLERANCE: f64 = 1e-4;

pub fn run(args: ScenArgs) -> anyhow::Result<ExitCode> {
    let problems = movingai::read_scen(&args.scen)
        .with_context(|| format!("reading the scenario {}", args.scen.display()))?;
    if problems.is_empty() {
        bail!("{} holds no problems", args.scen.display());
    }
    let map_path = match args.map {
        Some(p) => p,
        None => movingai::map_beside(&args.scen, &problems)
            .context("the scenario names no map; pass --map")?,
    };
    let map = movingai::read_map(&map_path).with_context(|| {
        format!(
            "loading the map {} (pass --map to choose another)",
            map_path.display()
        )
    })?;
    check_sizes(&map, &problems, &args.scen)?;

    let mut planner = Planner::with_cost_model(PlannerKind::Optimal, CostModel::unit())?;
    // Many problems on one map: landmark bounds pay for themselves many times over.
    let prepare_ms = if args.no_landmarks {
        0.0
    } else {
        planner.prepare(&map).as_secs_f64() * 1e3
    };
    let mut micros = Vec::with_capacity(problems.len());
    let mut expanded_total = 0usize;
    let mut mismatches = Vec::new();
    for p in &problems {
        match planner.plan(&map, None, p.start, p.goal) {
            Ok(route) => {
                micros.push(route.search_ms * 1e3);
                expanded_total += route.expanded;
                if (route.cost - p.optimal_length).abs() > TOLERANCE * p.optimal_length.max(1.0) {
                    mismatches.push(json!({
                        "line": p.line, "start": [p.start.x, p.start.y], "goal": [p.goal.x, p.goal.y],
                        "expected": p.optimal_length, "got": route.cost,
                    }));
                }
            }
            Err(e) => mismatches.push(json!({
                "line": p.line, "start": [p.start.x, p.start.y], "goal": [p.goal.x, p.goal.y],
                "expected": p.optimal_length, "error": e.to_string(),
            })),
        }
    }
    micros.sort_by(f64::total_cmp);
    let mean = if micros.is_empty() {
        0.0
    } else {
        micros.iter().sum::<f64>() / micros.len() as f64
    };
    let median = micros.get(micros.len() / 2).copied().unwrap_or(0.0);
    let mean_expanded = expanded_total as f64 / problems.len() as f64;

    if args.json {
        println!(
            "{}",
            serde_json::to_string(&json!({
                "scen": args.scen.display().to_string(),
                "map": map_path.display().to_string(),
                "problems": problems.len(),
                "mismatches": mismatches.len(),
                "mean_micros": mean,
                "median_micros": median,
                "mean_expanded": mean_expanded,
                "prepare_millis": prepare_ms,
                "mismatch_details": mismatches,
            }))?
        );
    } else {
        println!(
            "scenario     {} (map {})",
            args.scen.display(),
            map_path.display()
        );
        println!("problems     {}", problems.len());
        println!("mismatches   {}", mismatches.len());
        println!("time         mean {mean:.1} µs, median {median:.1} µs per problem");
        println!("expanded     mean {mean_expanded:.0} cells per problem");
        if !args.no_landmarks {
            println!("landmarks    {prepare_ms:.1} ms to prepare, once for the map");
        }
        for m in mismatches.iter().take(10) {
            eprintln!("mismatch: {m}");
        }
        if mismatches.len() > 10 {
            eprintln!("… and {} more mismatches", mismatches.len() - 10);
        }
    }
    Ok(if mismatches.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn check_sizes(
    map: &RoadMap,
    problems: &[movingai::ScenProblem],
    scen: &std::path::Path,
) -> anyhow::Result<()> {
    if let Some(p) = problems
        .iter()
        .find(|p| p.width != map.width() || p.height != map.height())
    {
        bail!(
            "{}:{}: the problem is for a {}×{} map, but the map is {}×{}",
            scen.display(),
            p.line,
            p.width,
            p.height,
            map.width(),
            map.height()
        );
    }
    Ok(())
}
