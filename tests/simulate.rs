//! Scenarios and the simulation: determinism, live re-planning, outcomes and clear errors.

mod common;

use std::path::{Path, PathBuf};

use common::{assert_fails_with, emberpath};
use emberpath::scenario::Scenario;
use emberpath::sim::{Outcome, World};

/// Writes scenario `text` as `name` in this test binary's scratch folder, with `DEMO` standing
/// for the demo map in assets/ (scenario paths are relative to the file).
fn scenario_file(name: &str, text: &str) -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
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
        &["unknown.toml", "line 20", "column 1", "thickness"],
    );
    let not_number = scenario_file(
        "nan.toml",
        &DEMO_SCENARIO.replace("wind_from_deg = 180.0", "wind_from_deg = \"south\""),
    );
    assert_fails(
        &["simulate", "--scenario", not_number.to_str().expect("utf8")],
        &["nan.toml", "line 17", "wind_from_deg"],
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
        &[
            "planner.toml",
            "line 26",
            "fastest",
            "optimal",
            "time-aware",
        ],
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

/// The demo map with fire crossing it and smoke, small enough to run many times: the scene the
/// robust and clairvoyant checks use.
const CROSSING: &str = r#"
name = "crossing"
[map]
kind = "file"
path = "DEMO"
cell_size_m = 5.0
[fire]
model = "paper"
max_turn_deg = 20.0
[[fire.sources]]
x = 60
y = 150
radius_cells = 3
[[fire.sources]]
x = 140
y = 200
radius_cells = 2
start_s = 60
[[weather]]
time_s = 0
wind_speed_mps = 0.6
wind_from_deg = 250.0
[[weather]]
time_s = 300
wind_speed_mps = 0.8
wind_from_deg = 290.0
[smoke]
enabled = true
threshold = 2.0
lifetime_s = 120.0
particles_per_burning_cell = 0.05
[evacuee]
start = [17, 200]
goal = [200, 17]
speed_good_mps = 3.0
speed_bad_mps = 1.0
[forecast]
members = 8
horizon_s = 900
every_s = 200
[run]
seed = 3
step_s = 10.0
duration_s = 1500.0
"#;

fn crossing(planner: emberpath::PlannerKind, seed: u64) -> Scenario {
    // Written once: tests run in parallel and must not read a half-written file.
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    let path = PATH.get_or_init(|| scenario_file("crossing.toml", CROSSING));
    let mut s = Scenario::load(path).expect("valid scenario");
    s.file.planner.kind = planner;
    s.file.run.seed = seed;
    s
}

/// One member with no perturbation (no wind error, no random turns or holes, no smoke) is the
/// fire the time-aware planner predicts, so the robust planner takes exactly its route.
#[test]
fn one_unperturbed_member_gives_the_time_aware_route() {
    use emberpath::PlannerKind;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_3_sources.toml");
    let mut base = Scenario::load(&path).expect("scenario");
    base.file.smoke.enabled = false;
    base.file.forecast = emberpath::scenario::ForecastParams {
        members: 1,
        horizon_s: f64::from(emberpath::sim::PREDICTION_STEPS) * base.file.run.step_s,
        wind_dir_sigma_deg: 0.0,
        wind_speed_sigma: 0.0,
        shift_time_sigma_s: 0.0,
        ros_sigma: 0.0,
        random_fire: false,
        ..Default::default()
    };
    let mut robust = base.clone();
    robust.file.planner.kind = PlannerKind::Robust;
    let mut aware = base;
    aware.file.planner.kind = PlannerKind::TimeAware;
    let r = World::new(robust).expect("robust route");
    let a = World::new(aware).expect("time-aware route");
    assert_eq!(r.route().expect("route").planner, PlannerKind::Robust);
    assert_eq!(
        r.route().expect("route").cells,
        a.route().expect("route").cells,
        "{:?}",
        r.events()
    );
    // The single member is the prediction itself, cell for cell.
    let member = r.outlook().expect("a forecast").ensemble.quantile_s(0.0);
    let predicted = a.predicted_fire_arrival_s();
    assert_eq!(member.as_slice(), predicted.as_slice());
    // And it is sure of itself: the route keeps the margin in its one member.
    assert_eq!(r.p_safe(), Some(1.0));
}

/// The robust planner's P(safe) is what replaying its route, cell by cell at the evacuee's own
/// times, against every member gives.
#[test]
fn robust_p_safe_is_a_replay_of_the_route_against_every_member() {
    let world = World::new(crossing(emberpath::PlannerKind::Robust, 3)).expect("route");
    let outlook = world.outlook().expect("a forecast");
    let route = world.route().expect("route");
    let map = &world.scenario().map;
    let (good, bad) = (3.0, 1.0);
    let times = arrival_times(map, &route.cells, good, bad);
    let margin = world.scenario().file.planner.safety_margin_s;
    let e = &outlook.ensemble;
    let mut safe = 0;
    for k in 0..e.members() {
        let ok = route.cells.iter().zip(&times).skip(1).all(|(c, t)| {
            let u = e.unusable_s(k, (c.y * map.width() + c.x) as usize);
            t + margin <= u
        });
        safe += usize::from(ok);
    }
    let p = world.p_safe().expect("robust runs report P(safe)");
    assert_eq!(p, safe as f64 / e.members() as f64);
    assert_eq!(world.summary().p_safe_at_departure, Some(p));
}

/// The route's risk, cell by cell, is what replaying it against every member gives, and the
/// route's P(safe) is at most one minus its riskiest cell.
#[test]
fn route_risk_per_cell_is_a_replay_against_every_member() {
    let world = World::new(crossing(emberpath::PlannerKind::Robust, 5)).expect("route");
    let e = &world.outlook().expect("a forecast").ensemble;
    let ahead = world.route_ahead();
    let risk = world
        .route_ahead_risk()
        .expect("robust runs rate the route");
    assert_eq!(risk.len(), ahead.len());
    let map = &world.scenario().map;
    let times = arrival_times(map, ahead, 3.0, 1.0);
    let margin = world.scenario().file.planner.safety_margin_s;
    for (k, (c, t)) in ahead.iter().zip(&times).enumerate().skip(1) {
        let i = (c.y * map.width() + c.x) as usize;
        let caught = (0..e.members())
            .filter(|&m| t + margin > e.unusable_s(m, i))
            .count();
        assert_eq!(risk[k], caught as f32 / e.members() as f32, "cell {k} {c}");
    }
    assert_eq!(risk[0], 0.0, "where the evacuee stands");
    let worst = risk.iter().fold(0.0f32, |a, &b| a.max(b));
    let p = world.p_safe().expect("P(safe)");
    assert!(
        p <= 1.0 - f64::from(worst) + 1e-9,
        "P(safe) {p}, riskiest cell {worst}"
    );
}

/// The departure layer made with each forecast agrees with a forward search: from the start,
/// a route keeping the margin under the layer's quantile exists from now exactly when the
/// layer says there is time left to leave; and from a cell it gives a later departure, none
/// leaving a minute after it.
#[test]
fn the_departure_layer_agrees_with_forward_searches() {
    use emberpath::plan::time_aware::{Speeds, fastest_route_where};
    let mut checked = 0;
    for seed in [1u64, 2, 3] {
        let world = World::new(crossing(emberpath::PlannerKind::Robust, seed)).expect("route");
        let latest = world
            .latest_departure()
            .expect("robust runs map departures");
        let e = &world.outlook().expect("forecast").ensemble;
        let map = &world.scenario().map;
        let classes = map.classes().as_slice();
        let level = e
            .quantile_ticks(&[emberpath::sim::robust::DEPARTURE_QUANTILE], |i| {
                classes[i].is_road()
            })
            .remove(0);
        let margin = world.scenario().file.planner.safety_margin_s;
        let speeds = Speeds {
            good_mps: 3.0,
            bad_mps: 1.0,
        };
        let reaches = |from: emberpath::Cell, t0: f64| {
            fastest_route_where(map, None, speeds, None, from, t0, world.exits(), |i, t| {
                t + margin <= e.tick_time_s(level[i])
            })
            .is_ok()
        };
        let roads: Vec<emberpath::Cell> = map
            .classes()
            .iter_cells()
            .filter(|(_, c)| c.is_road())
            .map(|(c, _)| c)
            .collect();
        for j in 0..40usize {
            let cell = roads[(j * 7919 + seed as usize * 31) % roads.len()];
            let l = f64::from(*latest.get(cell).expect("cell"));
            if !l.is_finite() {
                // −∞: no departure, even now, keeps the margin.
                if l < 0.0 {
                    assert!(
                        !reaches(cell, world.time_s()),
                        "{cell}: the layer says none"
                    );
                }
                continue;
            }
            // A forward search does not check the cell it leaves from, so where the cell's own
            // deadline set the time, a later start may still get through.
            let own = e.tick_time_s(level[map.classes().index(cell)]) - margin;
            let now = world.time_s();
            if l < now {
                // The time to leave has passed.
                if l < own {
                    assert!(
                        !reaches(cell, now),
                        "{cell}: the layer says {l} s, before now"
                    );
                }
                continue;
            }
            // The f32 layer rounds to well under a second at these times.
            assert!(
                reaches(cell, (l - 0.5).max(now)),
                "{cell}: leaving at {l} s"
            );
            if l + 60.0 < own {
                assert!(
                    !reaches(cell, l + 60.0),
                    "{cell}: leaving a minute after {l} s"
                );
            }
            checked += 1;
        }
    }
    assert!(
        checked >= 20,
        "only {checked} cells with a finite departure"
    );
}

/// Routing to the best of several exits in one search gives the best of one search per exit:
/// the same cost for `optimal`, the same travel time for the time-dependent search.
#[test]
fn several_exits_in_one_search_equal_the_best_single_exit() {
    use emberpath::plan::time_aware::{Speeds, fastest_route_where};
    use emberpath::{Cell, Planner, PlannerKind};
    let scenario = Scenario::load(&scenario_file("exits.toml", DEMO_SCENARIO)).expect("scenario");
    let map = &scenario.map;
    let roads: Vec<Cell> = map
        .classes()
        .iter_cells()
        .filter(|(_, c)| c.is_road())
        .map(|(c, _)| c)
        .collect();
    let speeds = Speeds {
        good_mps: 5.0,
        bad_mps: 1.0,
    };
    // A deadline field: cells near the middle close early.
    let deadline = |i: usize| {
        let (x, y) = (
            (i as u32 % map.width()) as f64,
            (i as u32 / map.width()) as f64,
        );
        200.0 + 4.0 * ((x - 128.0).powi(2) + (y - 128.0).powi(2)).sqrt()
    };
    let mut planner = Planner::new(PlannerKind::Optimal, 100.0).expect("planner");
    let mut checked = 0;
    for k in 0..12usize {
        let pick = |j: usize| roads[(k * 7919 + j * 104_729) % roads.len()];
        let start = pick(0);
        let exits: Vec<Cell> = (1..=3).map(pick).collect();
        let best_single = exits
            .iter()
            .filter_map(|&e| planner.plan(map, None, start, e).ok())
            .map(|r| r.cost)
            .fold(f64::INFINITY, f64::min);
        match planner.plan_to_any(map, None, start, &exits) {
            Ok(r) => {
                assert!(
                    (r.cost - best_single).abs() < 1e-9,
                    "{} vs {best_single}",
                    r.cost
                );
                assert!(exits.contains(r.cells.last().expect("a cell")));
                checked += 1;
            }
            Err(_) => assert!(best_single.is_infinite()),
        }
        let usable = |i: usize, t: f64| t <= deadline(i);
        let single = exits
            .iter()
            .filter_map(|&e| {
                fastest_route_where(map, None, speeds, None, start, 0.0, &[e], usable).ok()
            })
            .map(|r| r.travel_time_s())
            .fold(f64::INFINITY, f64::min);
        match fastest_route_where(map, None, speeds, None, start, 0.0, &exits, usable) {
            Ok(r) => assert!((r.travel_time_s() - single).abs() < 1e-9),
            Err(_) => assert!(single.is_infinite()),
        }
    }
    assert!(checked >= 6, "only {checked} reachable cases");
}

/// The latest safe departure map from one reverse search equals forward searches from sampled
/// cells: leaving at the latest time works, a second later does not.
#[test]
fn the_departure_map_equals_forward_searches() {
    use emberpath::Cell;
    use emberpath::plan::departure::latest_departure_s;
    use emberpath::plan::time_aware::{Speeds, fastest_route_where};
    let scenario = Scenario::load(&scenario_file("dep.toml", DEMO_SCENARIO)).expect("scenario");
    let map = &scenario.map;
    let speeds = Speeds {
        good_mps: 5.0,
        bad_mps: 1.0,
    };
    let w = map.width();
    // A front sweeping from the west: closes column x at 3·x s, and the top-right exit late.
    let deadline = |i: usize| 60.0 + 3.0 * f64::from(i as u32 % w);
    let exits = [Cell::new(200, 17), scenario.start];
    let latest = latest_departure_s(map, None, speeds, &exits, deadline).expect("exits on road");
    let mut finite = 0;
    let mut none = 0;
    for (k, (cell, class)) in map.classes().iter_cells().enumerate() {
        if !class.is_road() || k % 37 != 0 {
            continue;
        }
        let l = latest[cell];
        let usable = |i: usize, t: f64| t <= deadline(i);
        let ok_at = |t: f64| {
            t <= deadline(map.classes().index(cell))
                && fastest_route_where(map, None, speeds, None, cell, t, &exits, usable).is_ok()
        };
        if l == f64::NEG_INFINITY {
            assert!(!ok_at(0.0), "{cell}: no departure, yet one at 0 s works");
            none += 1;
        } else {
            assert!(l.is_finite());
            assert!(ok_at(l - 1e-6), "{cell}: leaving at {l} should work");
            assert!(!ok_at(l + 1.0), "{cell}: leaving at {l} + 1 s should not");
            finite += 1;
        }
    }
    assert!(
        finite > 50 && none > 5,
        "{finite} finite, {none} without a departure"
    );
}

/// The clairvoyant bound knows the run's future: with no margin it gets out on every seed on
/// which any other planner got out.
#[test]
fn clairvoyant_escapes_wherever_another_planner_did() {
    use emberpath::PlannerKind;
    let mut others_out = 0;
    for seed in 0..20 {
        let run = |p| {
            let mut s = crossing(p, seed);
            s.file.planner.safety_margin_s = if p == PlannerKind::Clairvoyant {
                0.0
            } else {
                120.0
            };
            let mut w = World::new(s).expect("first route");
            w.run(|_| {});
            w.outcome()
        };
        let others = [
            PlannerKind::Optimal,
            PlannerKind::TimeAware,
            PlannerKind::Robust,
        ];
        if others.iter().any(|&p| run(p) == Outcome::Escaped) {
            others_out += 1;
            assert_eq!(
                run(PlannerKind::Clairvoyant),
                Outcome::Escaped,
                "seed {seed}"
            );
        }
    }
    assert!(
        others_out >= 5,
        "only {others_out} seeds where anyone got out"
    );
}

#[test]
fn compare_is_the_same_for_any_thread_count_and_merges_from_shards() {
    let dir = common::scratch("shards");
    let scen = scenario_file("cmp.toml", CROSSING);
    let scen = scen.to_str().expect("utf8");
    let planners = "optimal,time-aware,clairvoyant";
    let one = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "4",
        "--planners",
        planners,
        "--json",
        "--jobs",
        "1",
    ]);
    let two = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "4",
        "--planners",
        planners,
        "--json",
        "--jobs",
        "2",
    ]);
    assert!(one.status.success(), "{}", common::stderr(&one));
    assert_eq!(one.stdout, two.stdout, "the same table for 1 and 2 threads");
    let mut parts = Vec::new();
    for i in 0..3 {
        let part = dir.join(format!("part{i}.json"));
        let shard = format!("{i}/3");
        let o = emberpath(&[
            "compare",
            "--scenario",
            scen,
            "--runs",
            "4",
            "--planners",
            planners,
            "--shard",
            &shard,
            "--out",
            part.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        parts.push(part.to_str().expect("utf8").to_string());
    }
    let mut args = vec!["compare-merge", "--json"];
    args.extend(parts.iter().map(String::as_str));
    let merged = emberpath(&args);
    assert!(merged.status.success(), "{}", common::stderr(&merged));
    assert_eq!(
        merged.stdout, one.stdout,
        "merged shards give the whole table"
    );
    // A missing shard is an error that names it.
    let o = emberpath(&["compare-merge", &parts[0], &parts[2]]);
    assert_fails_with(&o, &["1/3", "missing"]);
    // A shard out of range, and --shard without --out.
    let bad = dir.join("bad.json");
    let o = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "2",
        "--shard",
        "3/2",
        "--out",
        bad.to_str().expect("utf8"),
    ]);
    assert_fails_with(&o, &["3/2"]);
    assert!(!bad.exists(), "no output file for a refused shard");
}

#[test]
fn departure_writes_a_picture_and_a_geotiff() {
    let dir = common::scratch("departure");
    let scen = scenario_file("dep-cli.toml", CROSSING);
    let png = dir.join("dep.png");
    let tif = dir.join("dep.tif");
    let o = emberpath(&[
        "departure",
        "--scenario",
        scen.to_str().expect("utf8"),
        "--at-s",
        "100",
        "--quantile",
        "0.25",
        "--out",
        png.to_str().expect("utf8"),
        "--geotiff",
        tif.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(
        img.width(),
        256,
        "the map's width (the legend fits under it)"
    );
    assert!(img.height() > 256, "the legend below the map");
    // The exit is marked: white at the goal.
    assert_eq!(img.get_pixel(200, 17).0, [255, 255, 255]);
    let mut dec =
        tiff::decoder::Decoder::new(std::fs::File::open(&tif).expect("tif")).expect("TIFF");
    assert_eq!(dec.dimensions().expect("size"), (256, 256));
    let tiff::decoder::DecodingResult::F32(v) = dec.read_image().expect("pixels") else {
        panic!("32-bit floats expected");
    };
    let road = v.iter().filter(|&&m| m != -9999.0).count();
    assert!(road > 1000, "{road} road cells");
    // Minutes left shrink towards the fire: some cells have little time, the goal's is largest.
    assert!(v.iter().any(|&m| m != -9999.0 && m < 5.0));
    // Bad input: a quantile outside (0, 1), and no file is left behind.
    let none = dir.join("none.png");
    let o = emberpath(&[
        "departure",
        "--scenario",
        scen.to_str().expect("utf8"),
        "--quantile",
        "1.5",
        "--out",
        none.to_str().expect("utf8"),
    ]);
    assert_fails_with(&o, &["--quantile", "between 0 and 1"]);
    assert!(!none.exists());
}

#[test]
fn bad_forecast_and_exit_settings_name_their_field() {
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "members0.toml",
            "[forecast]\nmembers = 0",
            &["members0.toml", "forecast.members", "1–1024"],
        ),
        (
            "horizon.toml",
            "[forecast]\nhorizon_s = 0",
            &["horizon.toml", "forecast.horizon_s"],
        ),
        (
            "sigma.toml",
            "[forecast]\nros_sigma = -0.5",
            &["sigma.toml", "forecast.ros_sigma", "0 or more"],
        ),
        (
            "exit_off.toml",
            "[[evacuee.exits]]\ncell = [999, 3]",
            &["exit_off.toml", "evacuee.exits[0]", "outside the map"],
        ),
        (
            "exit_bg.toml",
            "[[evacuee.exits]]\ncell = [0, 0]",
            &["exit_bg.toml", "evacuee.exits[0]", "background"],
        ),
        (
            "exit_both.toml",
            "[[evacuee.exits]]\n",
            &["exit_both.toml", "evacuee.exits[0]", "exactly one"],
        ),
    ];
    for (name, extra, words) in cases {
        let text = format!("{DEMO_SCENARIO}\n{extra}\n");
        let path = scenario_file(name, &text);
        assert_fails(
            &["simulate", "--scenario", path.to_str().expect("utf8")],
            words,
        );
    }
    // The field's line and column are named for a value written in the file.
    let path = scenario_file(
        "members_line.toml",
        &format!("{DEMO_SCENARIO}\n[forecast]\nmembers = 0\n"),
    );
    let o = emberpath(&["simulate", "--scenario", path.to_str().expect("utf8")]);
    assert!(
        common::stderr(&o).contains("members_line.toml:"),
        "{}",
        common::stderr(&o)
    );
}

#[test]
fn several_exits_from_a_scenario_and_the_cheapest_is_taken() {
    let text = DEMO_SCENARIO.replace("[run]", "[[evacuee.exits]]\ncell = [81, 200]\n[run]");
    let s = Scenario::load(&scenario_file("exits2.toml", &text)).expect("valid exits");
    let near = emberpath::Cell::new(81, 200);
    assert_eq!(s.exits, vec![emberpath::Cell::new(200, 17), near]);
    // The cheaper exit by the planner's own costs, one search each.
    let mut planner = emberpath::Planner::new(emberpath::PlannerKind::Optimal, 100.0).expect("p");
    let cheapest = *s
        .exits
        .iter()
        .min_by(|a, b| {
            let mut cost =
                |e: &emberpath::Cell| planner.plan(&s.map, None, s.start, *e).expect("r").cost;
            cost(a).total_cmp(&cost(b))
        })
        .expect("exits");
    let mut w = World::new(s).expect("route");
    assert_eq!(w.route().expect("route").cells.last(), Some(&cheapest));
    w.run(|_| {});
    assert_eq!(w.outcome(), Outcome::Escaped, "{:?}", w.events());
    assert!(w.exits().contains(&w.evacuee()));
}

/// `smoke.effect = "slow"`: smoke closes no cell but slows the evacuee where it lies, by
/// WUI-NITY's factor at the cell's optical density.
#[test]
fn slow_smoke_slows_instead_of_blocking() {
    let mut s = crossing(emberpath::PlannerKind::Optimal, 3);
    s.file.smoke.effect = emberpath::scenario::SmokeEffect::Slow;
    let mut w = World::new(s).expect("route");
    let mut slowed = 0;
    while !w.is_finished() && w.steps() < 60 {
        w.step();
        let conc = w.smoke().expect("smoke").concentration();
        for (c, &p) in conc.iter_cells() {
            if p >= 2.0 {
                // Over the blocking threshold, and yet open unless fire closed it.
                assert_eq!(w.blocked().get(c), w.burn_time_s()[c].is_finite(), "{c}");
                let f = w.smoke_speed_factor(c);
                let want = emberpath::smoke::visibility_speed_factor(f64::from(p) * 0.1);
                assert!((f - want).abs() < 1e-12 && f < 1.0);
                slowed += 1;
            }
        }
    }
    assert!(slowed > 0, "no dense smoke in 60 steps");
    let text = CROSSING.replace("[smoke]\n", "[smoke]\neffect = \"fog\"\n");
    let path = scenario_file("fog.toml", &text);
    assert_fails(
        &["simulate", "--scenario", path.to_str().expect("utf8")],
        &["fog.toml", "effect", "block", "slow"],
    );
}

/// `[[evacuees]]`: each group gets its own route and outcome, and the summaries and `compare`
/// count people.
#[test]
fn groups_of_evacuees_are_counted_as_people() {
    let text = DEMO_SCENARIO.replace(
        "[run]",
        "[[evacuees]]\nstart = [81, 200]\npeople = 3\n[run]",
    );
    let path = scenario_file("groups.toml", &text);
    let s = Scenario::load(&path).expect("valid groups");
    assert_eq!(
        s.people,
        vec![
            (emberpath::Cell::new(17, 200), 1),
            (emberpath::Cell::new(81, 200), 3)
        ]
    );
    let p = path.to_str().expect("utf8");
    let o = emberpath(&["simulate", "--scenario", p, "--json"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["people"], 4, "{v}");
    assert_eq!(v["groups"].as_array().expect("groups").len(), 2);
    let counted = v["escaped"].as_u64().expect("n")
        + v["overtaken"].as_u64().expect("n")
        + v["trapped"].as_u64().expect("n");
    assert_eq!(counted, 4);
    let o = emberpath(&[
        "compare",
        "--scenario",
        p,
        "--runs",
        "2",
        "--planners",
        "optimal",
        "--json",
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v[0]["people"], 8, "{v}");
    // Bad groups name their field.
    for (name, group, words) in [
        (
            "g_none.toml",
            "[[evacuees]]\npeople = 2\n",
            &["g_none.toml", "evacuees[0]", "exactly one"][..],
        ),
        (
            "g_zero.toml",
            "[[evacuees]]\nstart = [81, 200]\npeople = 0\n",
            &["evacuees[0].people", "outside"][..],
        ),
        (
            "g_bg.toml",
            "[[evacuees]]\nstart = [0, 0]\n",
            &["evacuees[0].start", "background"][..],
        ),
    ] {
        let path = scenario_file(
            name,
            &DEMO_SCENARIO.replace("[run]", &format!("{group}[run]")),
        );
        assert_fails(
            &["simulate", "--scenario", path.to_str().expect("utf8")],
            words,
        );
    }
}
