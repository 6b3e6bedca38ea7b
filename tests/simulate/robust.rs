//! Deciding under uncertainty: the robust planner, P(safe), route risk, the departure map and
//! layer, several exits, the clairvoyant bound, compare and its shards, groups of evacuees.

use super::*;

/// The demo map with fire crossing it and smoke, small enough to run many times: the scene the
/// robust and clairvoyant checks use.
pub(crate) const CROSSING: &str = r#"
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

pub(crate) fn crossing(planner: emberpath::PlannerKind, seed: u64) -> Scenario {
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
    use emberpath::grid::NEIGHBOURS_8;
    use emberpath::plan::departure::{NO_NEXT, latest_departure_s, latest_departure_tree};
    use emberpath::plan::time_aware::{Speeds, fastest_route_where, travel_time_along};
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
    let (tree_latest, next) =
        latest_departure_tree(map, None, speeds, &exits, deadline).expect("exits on road");
    assert!(tree_latest == latest);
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
            // The tree's moves, left at the latest time, reach an exit keeping every deadline.
            let (mut at, mut t) = (cell, l - 1e-6);
            let mut steps = 0;
            while !exits.contains(&at) {
                let k = next[map.classes().index(at)];
                assert_ne!(k, NO_NEXT, "{cell}: the tree stops at {at}");
                let s = NEIGHBOURS_8[usize::from(k)];
                let to = Cell::new((at.x as i32 + s.dx) as u32, (at.y as i32 + s.dy) as u32);
                t += travel_time_along(map, &[at, to], speeds);
                assert!(
                    t <= deadline(map.classes().index(to)) + 1e-9,
                    "{cell}: late at {to}"
                );
                at = to;
                steps += 1;
                assert!(steps < 100_000);
            }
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
