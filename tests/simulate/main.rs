//! Scenarios and the simulation: determinism, live re-planning, outcomes and clear errors.

#[path = "../common/mod.rs"]
mod common;
mod outputs;
mod robust;

use std::path::{Path, PathBuf};

use common::{assert_fails_with, emberpath};
use emberpath::scenario::Scenario;
use emberpath::sim::{Outcome, World};

/// Writes scenario `text` as `name` in this test binary's scratch folder, with `DEMO` standing
/// for the demo map in assets/ (scenario paths are relative to the file).
fn scenario_file(name: &str, text: &str) -> PathBuf {
    // A static is never dropped: the next run's sweep removes the folder.
    static DIR: std::sync::OnceLock<common::Scratch> = std::sync::OnceLock::new();
    let dir = DIR.get_or_init(|| common::scratch("sim"));
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_roads.png");
    let path = dir.join(name);
    std::fs::write(&path, text.replace("DEMO", &demo.display().to_string())).expect("write");
    path
}

/// A demo-map scenario with one paper fire source sitting on the ring road's west side.
const DEMO_SCENARIO: &str = r#"
name = "demo"
[map]
kind = "file"
path = "DEMO"
cell_size_m = 5.0
[fire]
model = "paper"
max_turn_deg = 0.0
[[fire.sources]]
x = 17
y = 120
radius_cells = 2
[[weather]]
time_s = 0
wind_speed_mps = 1.0
wind_from_deg = 180.0
[smoke]
enabled = false
[evacuee]
start = [17, 200]
goal = [200, 17]
speed_good_mps = 5.0
speed_bad_mps = 1.0
[run]
seed = 3
step_s = 5.0
duration_s = 2000.0
"#;

#[test]
fn the_route_bends_away_from_the_fire() {
    let path = scenario_file("demo.toml", DEMO_SCENARIO);
    let scenario = Scenario::load(&path).expect("valid scenario");
    let mut world = World::new(scenario).expect("first route");
    let first = world.route().expect("route").clone();
    assert!(
        first.cells.contains(&emberpath::Cell::new(17, 120)),
        "the first route passes the source"
    );
    let mut steps_checked = 0;
    while !world.is_finished() {
        world.step();
        if world.is_finished() {
            break;
        }
        // After every step the route ahead avoids every blocked cell.
        let ahead = world.route_ahead();
        assert!(
            ahead.iter().skip(1).all(|c| !world.blocked().get(*c)),
            "step {}",
            world.steps()
        );
        steps_checked += 1;
    }
    let summary = world.summary();
    assert_eq!(summary.outcome, Outcome::Escaped, "{:?}", world.events());
    assert!(
        summary.replans >= 2,
        "re-planned as the fire closed the ring road"
    );
    assert!(steps_checked > 10);
    assert!(
        summary.route_cost > first.cost,
        "the detour costs more than the first plan"
    );
    assert!(summary.burned_cells > 0);
    assert!(
        world
            .events()
            .iter()
            .any(|e| e.text.contains("route blocked"))
    );
}

#[test]
fn same_seed_same_json_and_the_documented_fields() {
    let a = emberpath(&["simulate", "--json", "--seed", "4"]);
    let b = emberpath(&["simulate", "--json", "--seed", "4"]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout, "same seed, same JSON");
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).expect("JSON");
    for key in [
        "outcome",
        "steps",
        "replans",
        "route_cost",
        "route_length_m",
        "travel_time_s",
        "min_margin_s",
        "burned_cells",
        "smoke_blocked_cells",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert!(["escaped", "trapped", "overtaken"].contains(&v["outcome"].as_str().expect("string")));
    let c = emberpath(&[
        "simulate",
        "--json",
        "--seed",
        "5",
        "--wind-from-deg",
        "90",
        "--wind-speed-mps",
        "3",
    ]);
    assert!(c.status.success());
    assert_ne!(a.stdout, c.stdout, "another wind, another run");
}

#[test]
fn paper_scenarios_report_costs_with_and_without_fire() {
    for n in [2, 3, 4] {
        let file = format!("assets/scenarios/paper_{n}_sources.toml");
        let out = emberpath(&["simulate", "--scenario", &file, "--json"]);
        assert!(
            out.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let without = v["route_cost_without_fire"]
            .as_f64()
            .expect("cost without fire");
        let with = v["route_cost"].as_f64().expect("cost with fire");
        assert!(
            with > without,
            "{file}: the fire forces a costlier way ({with} vs {without})"
        );
    }
}

#[test]
fn rothermel_fire_spreads_on_the_default_terrain() {
    let text =
        emberpath::scenario::DEFAULT_TOML.replace("model = \"paper\"", "model = \"rothermel\"");
    let scenario = Scenario::from_toml(&text, Path::new("rothermel.toml")).expect("valid");
    let mut world = World::new(scenario).expect("route");
    let mut burned_by_step = Vec::new();
    for _ in 0..60 {
        world.step();
        burned_by_step.push(
            world
                .burn_time_s()
                .as_slice()
                .iter()
                .filter(|t| t.is_finite())
                .count(),
        );
    }
    let burned = *burned_by_step.last().expect("steps");
    eprintln!(
        "burned cells after 10, 30, 60 steps: {} {} {}",
        burned_by_step[9], burned_by_step[29], burned
    );
    assert!(
        burned > burned_by_step[9] && burned_by_step[9] > 0,
        "the fire keeps spreading"
    );
    // Fire arrives later farther from the ignitions: times are spread over the run so far.
    let latest = world
        .burn_time_s()
        .as_slice()
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max);
    assert!(latest > 60.0);
}

fn assert_fails(args: &[&str], words: &[&str]) {
    assert_fails_with(&emberpath(args), words);
}

#[test]
fn scenario_errors_name_the_file_line_column_and_field() {
    let unknown = scenario_file(
        "unknown.toml",
        &DEMO_SCENARIO.replace(
            "[smoke]\nenabled = false",
            "[smoke]\nenabled = false\nthickness = 3",
        ),
    );
    assert_fails(
        &["simulate", "--scenario", unknown.to_str().expect("utf8")],
        &["unknown.toml:20:1", "thickness"],
    );
    let not_number = scenario_file(
        "nan.toml",
        &DEMO_SCENARIO.replace("wind_from_deg = 180.0", "wind_from_deg = \"south\""),
    );
    assert_fails(
        &["simulate", "--scenario", not_number.to_str().expect("utf8")],
        &["nan.toml:17:17", "wind_from_deg"],
    );
    let out_of_range = scenario_file(
        "range.toml",
        &DEMO_SCENARIO.replace("wind_from_deg = 180.0", "wind_from_deg = 400.0"),
    );
    assert_fails(
        &[
            "simulate",
            "--scenario",
            out_of_range.to_str().expect("utf8"),
        ],
        &["range.toml:17:17", "weather[0].wind_from_deg", "0–360"],
    );
    let off_road = scenario_file(
        "offroad.toml",
        &DEMO_SCENARIO.replace("start = [17, 200]", "start = [30, 200]"),
    );
    assert_fails(
        &["simulate", "--scenario", off_road.to_str().expect("utf8")],
        &[
            "offroad.toml:21:9",
            "evacuee.start",
            "(30, 200)",
            "nearest road cell",
        ],
    );
    let burning = scenario_file(
        "burning.toml",
        &DEMO_SCENARIO.replace("start = [17, 200]", "start = [17, 121]"),
    );
    assert_fails(
        &["simulate", "--scenario", burning.to_str().expect("utf8")],
        &["burning.toml:21:9", "evacuee.start", "burning"],
    );
    let outside = scenario_file(
        "outside.toml",
        &DEMO_SCENARIO.replace("x = 17\ny = 120", "x = 999\ny = 120"),
    );
    assert_fails(
        &["simulate", "--scenario", outside.to_str().expect("utf8")],
        &["outside.toml:10:1", "fire.sources[0]", "outside"],
    );
    // Fuel models are checked against the 13 and the 40: 99 is neither; SB40's 102 runs.
    let fuel = scenario_file(
        "fuel.toml",
        &DEMO_SCENARIO.replace("[fire]\n", "[fire]\nfuel_model = 99\n"),
    );
    assert_fails(
        &["simulate", "--scenario", fuel.to_str().expect("utf8")],
        &["fuel.toml", "fire.fuel_model", "99", "Scott & Burgan"],
    );
    let gr2 = DEMO_SCENARIO.replace("[fire]\n", "[fire]\nfuel_model = 102\n");
    assert!(
        gr2.contains("fuel_model = 102"),
        "the demo scenario has a [fire] table"
    );
    Scenario::load(&scenario_file("gr2.toml", &gr2)).expect("GR2 is a fuel model");
    // The planner is typed: an unknown one is refused where it is written, with the choices.
    let planner = scenario_file(
        "planner.toml",
        &DEMO_SCENARIO.replace("[run]", "[planner]\nkind = \"fastest\"\n[run]"),
    );
    assert_fails(
        &["simulate", "--scenario", planner.to_str().expect("utf8")],
        &["planner.toml:26:", "fastest", "optimal", "time-aware"],
    );
    assert_fails(
        &["simulate", "--wind-from-deg", "361"],
        &["--wind-from-deg", "0 and 360"],
    );
    assert_fails(
        &["simulate", "--wind-from-deg", "west"],
        &["--wind-from-deg", "west"],
    );
    assert_fails(
        &["simulate", "--scenario", "/nonexistent/x.toml"],
        &["cannot read scenario", "x.toml"],
    );
}

#[test]
fn compare_runs_every_planner() {
    let out = emberpath(&["compare", "--runs", "2", "--json", "--jobs", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let rows = v.as_array().expect("array");
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["planner"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        [
            "optimal",
            "paper",
            "paper-compat",
            "time-aware",
            "robust",
            "clairvoyant"
        ],
        "every planner by default"
    );
    for r in rows {
        let total = r["escaped"].as_u64().expect("n")
            + r["overtaken"].as_u64().expect("n")
            + r["trapped"].as_u64().expect("n");
        assert_eq!(total, 2, "{r}");
        assert_eq!(r["people"], 2, "{r}");
        let (lo, hi) = (
            r["escaped_ci95"][0].as_f64().expect("lo"),
            r["escaped_ci95"][1].as_f64().expect("hi"),
        );
        let share = r["escaped"].as_f64().expect("n") / 2.0;
        assert!(lo <= share && share <= hi, "{r}");
    }
    let text = emberpath(&["compare", "--runs", "1", "--planners", "optimal,time-aware"]);
    let text = String::from_utf8_lossy(&text.stdout).into_owned();
    assert!(
        text.contains("| time-aware |") && !text.contains("| robust |"),
        "{text}"
    );
    let zero = emberpath(&["compare", "--runs", "0"]);
    assert!(!zero.status.success());
}

/// When the evacuee reaches each cell of a route, leaving its first cell at 0 s.
fn arrival_times(
    map: &emberpath::RoadMap,
    cells: &[emberpath::Cell],
    good: f64,
    bad: f64,
) -> Vec<f64> {
    let mut t = 0.0;
    let mut times = vec![0.0];
    for pair in cells.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let diagonal = a.x != b.x && a.y != b.y;
        let len = if diagonal {
            std::f64::consts::SQRT_2
        } else {
            1.0
        } * map.cell_size_m();
        t += len
            / if map.class(b) == emberpath::RoadClass::Good {
                good
            } else {
                bad
            };
        times.push(t);
    }
    times
}

/// The time-aware route passes every cell at least the margin before the predicted fire.
#[test]
fn time_aware_route_keeps_the_margin() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_3_sources.toml");
    let mut scenario = Scenario::load(&path).expect("scenario");
    scenario.file.planner.kind = emberpath::PlannerKind::TimeAware;
    let margin = scenario.file.planner.safety_margin_s;
    let (good, bad) = (
        scenario.file.evacuee.speed_good_mps,
        scenario.file.evacuee.speed_bad_mps,
    );
    let world = World::new(scenario).expect("route");
    let predicted = world.predicted_fire_arrival_s();
    let route = world.route().expect("route");
    assert_eq!(route.planner, emberpath::PlannerKind::TimeAware);
    let map = &world.scenario().map;
    let times = arrival_times(map, &route.cells, good, bad);
    for (b, t) in route.cells.iter().zip(&times).skip(1) {
        assert!(
            t + margin <= predicted[*b] + 1e-6,
            "cell {b} at {t:.0} s, fire predicted at {:.0} s",
            predicted[*b]
        );
    }
    // The plain optimal route ignores the prediction and runs into it.
    let mut plain = Scenario::load(&path).expect("scenario");
    plain.file.planner.kind = emberpath::PlannerKind::Optimal;
    let w2 = World::new(plain).expect("route");
    let plain_route = &w2.route().expect("route").cells;
    let times = arrival_times(map, plain_route, good, bad);
    let violated = plain_route
        .iter()
        .zip(&times)
        .any(|(c, t)| t + margin > predicted[*c]);
    assert!(
        violated,
        "this scenario's fire threatens the plain route, or the test proves nothing"
    );
}
