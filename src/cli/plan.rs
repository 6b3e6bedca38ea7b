//! `emberpath plan`: one route on one map.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use emberpath::plan::{DEFAULT_BAD_ROAD_COST, Endpoint, PlanError, check_endpoint};
use emberpath::roads::mask;
use emberpath::{Cell, CostModel, Planner, PlannerKind, RoadMap};

/// Plan a route from START to GOAL on a road map.
///
/// Planners: `optimal` (default; good road costs 1 a step, bad road --bad-road-cost, diagonals
/// ×√2, no squeezing diagonally between two blocked cells; provably minimum cost), `paper` (the
/// paper's costs 1/1.4 and 100/140, same optimal search) and `paper-compat` (the paper's
/// published code, quirks and all; its route is re-scored with the paper's costs and set beside
/// the optimum over the same moves).
///
/// Example: emberpath plan --map assets/demo_roads.png --cell-size-m 5 --start 20,236 --goal 236,20 --out route.png
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Road map: a colour mask image (green good, white bad, black background) or a Moving AI .map.
    #[arg(long)]
    map: PathBuf,
    /// Start cell as X,Y (X = column, Y = row, from the top left).
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true)]
    start: Cell,
    /// Goal cell as X,Y.
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true)]
    goal: Cell,
    /// Which planner to run.
    #[arg(long, default_value = "optimal", value_parser = ["optimal", "paper", "paper-compat"])]
    planner: String,
    /// Cost of a straight step on bad road for `optimal` (good road costs 1).
    #[arg(long, default_value_t = DEFAULT_BAD_ROAD_COST, value_parser = super::parse_positive, allow_hyphen_values = true)]
    bad_road_cost: f64,
    /// Size of one cell in metres (image masks carry none; default 1 m).
    #[arg(long, value_parser = super::parse_positive, allow_hyphen_values = true)]
    cell_size_m: Option<f64>,
    /// Move a start or goal that is off the road to the nearest road cell.
    #[arg(long)]
    snap: bool,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Draw the route on the map in the paper's colours (route red, start blue, goal yellow) as a PNG.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: PlanArgs) -> anyhow::Result<ExitCode> {
    let kind: PlannerKind = args.planner.parse().map_err(anyhow::Error::msg)?;
    let loaded = RoadMap::load(&args.map)
        .with_context(|| format!("loading the road map {}", args.map.display()))?;
    if loaded.unmatched_pixels > 0 {
        eprintln!(
            "warning: {} pixels of {} match no palette colour (first at {}); they were treated as background",
            loaded.unmatched_pixels,
            args.map.display(),
            loaded
                .first_unmatched
                .map_or_else(String::new, |c| c.to_string()),
        );
    }
    let mut map = loaded.map;
    if let Some(size) = args.cell_size_m {
        map.set_cell_size_m(size);
    }

    let (start, goal) = if args.snap {
        (
            snap(&map, Endpoint::Start, args.start)?,
            snap(&map, Endpoint::Goal, args.goal)?,
        )
    } else {
        (args.start, args.goal)
    };
    let mut planner = Planner::new(kind, args.bad_road_cost)?;
    let route = planner
        .plan(&map, None, start, goal)
        .with_context(|| format!("planning from {start} to {goal} with {kind}"))?;

    // paper-compat is only meaningful beside the optimum of the same moves and costs.
    let reference = if kind == PlannerKind::PaperCompat {
        let mut best = Planner::with_cost_model(
            PlannerKind::Paper,
            CostModel::paper().with_corner_cutting(true),
        )?;
        Some(best.plan(&map, None, start, goal)?)
    } else {
        None
    };

    if let Some(out) = &args.out {
        let image = mask::draw_route(&map, &route.cells, start, goal);
        mask::write_png(&image, out).with_context(|| format!("writing {}", out.display()))?;
    }

    if args.json {
        let mut value = json!({
            "planner": kind.name(),
            "cost": route.cost,
            "length_cells": route.length_cells,
            "length_m": route.length_m,
            "expanded": route.expanded,
            "millis": route.search_ms,
            "cells": route.cells.len(),
            "corner_cuts": route.corner_cuts,
            "start": [start.x, start.y],
            "goal": [goal.x, goal.y],
            "path": route.cells.iter().map(|c| [c.x, c.y]).collect::<Vec<_>>(),
        });
        if let Some(r) = &reference {
            value["optimal_same_moves"] = json!({
                "cost": r.cost,
                "excess_percent": excess_percent(route.cost, r.cost),
            });
        }
        println!("{}", serde_json::to_string(&value)?);
    } else {
        println!("planner      {kind}");
        println!("from         {start} to {goal}");
        println!("cost         {:.3}", route.cost);
        println!(
            "length       {:.2} cells, {:.1} m ({} cells on the path)",
            route.length_cells,
            route.length_m,
            route.cells.len()
        );
        println!(
            "expanded     {} cells in {:.3} ms",
            route.expanded, route.search_ms
        );
        if let Some(r) = &reference {
            println!(
                "optimum      {:.3} with the same moves and the paper's costs: paper-compat is {:.2} % costlier",
                r.cost,
                excess_percent(route.cost, r.cost)
            );
            println!("corner cuts  {}", route.corner_cuts);
        }
        if let Some(out) = &args.out {
            println!("wrote        {}", out.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn excess_percent(cost: f64, optimum: f64) -> f64 {
    if optimum > 0.0 {
        (cost / optimum - 1.0) * 100.0
    } else {
        0.0
    }
}

/// Moves an endpoint that is off the road onto the nearest road cell, saying so on stderr.
fn snap(map: &RoadMap, which: Endpoint, cell: Cell) -> anyhow::Result<Cell> {
    match check_endpoint(map, None, which, cell) {
        Ok(()) => Ok(cell),
        Err(PlanError::OffRoad {
            nearest: Some((near, distance)),
            ..
        }) => {
            eprintln!(
                "{which} {cell} is off the road: snapped to {near}, {distance:.1} cells away"
            );
            Ok(near)
        }
        Err(e) => Err(e.into()),
    }
}
