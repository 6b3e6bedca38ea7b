//! `emberpath plan`: one route on one map.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use emberpath::geo::{Georef, geojson};
use emberpath::io::write_atomically;
use emberpath::plan::time_aware::{Speeds, travel_time_along};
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
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true, required_unless_present = "start_lonlat")]
    start: Option<Cell>,
    /// Goal cell as X,Y.
    #[arg(long, value_parser = super::parse_cell, allow_hyphen_values = true, required_unless_present = "goal_lonlat")]
    goal: Option<Cell>,
    /// Start as LON,LAT (degrees) on a georeferenced map (NAME.geo.json beside it, as
    /// `import-osm` writes); snapped to the nearest road cell.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "start")]
    start_lonlat: Option<String>,
    /// Goal as LON,LAT (degrees), snapped to the nearest road cell.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "goal")]
    goal_lonlat: Option<String>,
    /// Write the route as a GeoJSON LineString (WGS84) with its cost, length and planner;
    /// needs a georeferenced map.
    #[arg(long)]
    geojson: Option<PathBuf>,
    /// Which planner to run.
    #[arg(long, default_value = "optimal", value_parser = ["optimal", "paper", "paper-compat"])]
    planner: String,
    /// Cost of a straight step on bad road for `optimal` (good road costs 1).
    #[arg(long, default_value_t = DEFAULT_BAD_ROAD_COST, value_parser = super::parse_cost, allow_hyphen_values = true)]
    bad_road_cost: f64,
    /// Size of one cell in metres (image masks carry none; default 1 m).
    #[arg(long, value_parser = super::parse_cell_size, allow_hyphen_values = true)]
    cell_size_m: Option<f64>,
    /// Move a start or goal that is off the road to the nearest road cell.
    #[arg(long)]
    snap: bool,
    /// Travel speed on good road, m/s (for the travel time).
    #[arg(long, default_value_t = 8.0, value_parser = super::parse_speed)]
    speed_good_mps: f64,
    /// Travel speed on bad road, m/s.
    #[arg(long, default_value_t = 2.0, value_parser = super::parse_speed)]
    speed_bad_mps: f64,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Draw the route on the map in the paper's colours (route red, start blue, goal yellow) as a PNG.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: PlanArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([
        ("--out", args.out.as_deref()),
        ("--geojson", args.geojson.as_deref()),
    ])?;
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
    let georef = Georef::read_sidecar(&args.map, map.width(), map.height())?;
    if let Some(size) = args.cell_size_m.or(georef.as_ref().map(|g| g.cell_size_m)) {
        map.set_cell_size_m(size);
    }
    let needs_georef = || {
        georef.as_ref().with_context(|| {
            format!(
                "{} has no georeference ({} is missing): longitude/latitude and GeoJSON need one",
                args.map.display(),
                Georef::sidecar_path(&args.map).display()
            )
        })
    };
    let lonlat_cell = |text: &str, which: Endpoint| -> anyhow::Result<Cell> {
        let g = needs_georef()?;
        let parts: Vec<f64> = text
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow::anyhow!("{which}: expected LON,LAT in degrees, got {text:?}"))?;
        let [lon, lat] = parts[..] else {
            anyhow::bail!("{which}: expected LON,LAT in degrees, got {text:?}");
        };
        let cell = g
            .cell_at_lonlat(lon, lat)
            .with_context(|| format!("{which} ({lon}, {lat}) is outside the map"))?;
        snap(&map, which, cell)
    };
    let pick = |cell: Option<Cell>, lonlat: &Option<String>, which| -> anyhow::Result<Cell> {
        match (cell, lonlat) {
            (_, Some(text)) => lonlat_cell(text, which),
            (Some(c), None) if args.snap => snap(&map, which, c),
            (Some(c), None) => Ok(c),
            (None, None) => anyhow::bail!("{which} is needed"),
        }
    };
    let start = pick(args.start, &args.start_lonlat, Endpoint::Start)?;
    let goal = pick(args.goal, &args.goal_lonlat, Endpoint::Goal)?;
    if args.geojson.is_some() {
        needs_georef()?;
    }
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

    let travel_time_s = travel_time_along(
        &map,
        &route.cells,
        Speeds {
            good_mps: args.speed_good_mps,
            bad_mps: args.speed_bad_mps,
        },
    );
    if let Some(out) = &args.out {
        let image = mask::draw_route(&map, &route.cells, start, goal);
        mask::write_png(&image, out).with_context(|| format!("writing {}", out.display()))?;
    }
    if let (Some(path), Some(g)) = (&args.geojson, &georef) {
        let feature = geojson::route_feature(
            g,
            &route.cells,
            json!({
                "planner": kind.name(),
                "cost": route.cost,
                "length_m": route.length_m,
                "travel_time_s": travel_time_s,
            }),
        );
        let text = serde_json::to_string(&geojson::feature_collection(vec![feature]))?;
        write_atomically(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }

    if args.json {
        let mut value = json!({
            "planner": kind.name(),
            "cost": route.cost,
            "length_cells": route.length_cells,
            "length_m": route.length_m,
            "travel_time_s": travel_time_s,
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
            "travel time  {:.0} s at {} m/s on good road, {} m/s on bad",
            travel_time_s, args.speed_good_mps, args.speed_bad_mps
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
        if let Some(path) = &args.geojson {
            println!("wrote        {}", path.display());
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
