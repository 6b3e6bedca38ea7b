//! Planner behaviour: optimality against an independent Dijkstra, path validity, the published
//! algorithm on hand-computed maps, and every Moving AI scenario in ../shared/data.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};

use emberpath::plan::{PlanError, path_length_cells};
use emberpath::roads::{demo, mask, movingai};
use emberpath::{BitGrid, Cell, CostModel, Grid, Planner, PlannerKind, RoadClass, RoadMap};
use proptest::prelude::*;

/// Straightforward Dijkstra over explicit cell coordinates, written apart from the crate's
/// planners: returns the minimum cost from `start` to every cell (infinity where unreachable).
fn dijkstra(map: &RoadMap, blocked: &BitGrid, cost: &CostModel, start: Cell) -> Vec<f64> {
    #[derive(PartialEq)]
    struct Item(f64, u32, u32);
    impl Eq for Item {}
    impl PartialOrd for Item {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Item {
        fn cmp(&self, o: &Self) -> Ordering {
            o.0.total_cmp(&self.0)
        }
    }
    let (w, h) = (map.width() as i64, map.height() as i64);
    let open = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < w
            && y < h
            && map.class(Cell::new(x as u32, y as u32)) != RoadClass::Background
            && !blocked.get(Cell::new(x as u32, y as u32))
    };
    let mut dist = vec![f64::INFINITY; (w * h) as usize];
    let mut heap = BinaryHeap::new();
    dist[(i64::from(start.y) * w + i64::from(start.x)) as usize] = 0.0;
    heap.push(Item(0.0, start.x, start.y));
    while let Some(Item(d, x, y)) = heap.pop() {
        let (x, y) = (i64::from(x), i64::from(y));
        if d > dist[(y * w + x) as usize] {
            continue;
        }
        for dy in -1..=1 {
            for dx in -1..=1 {
                if (dx, dy) == (0, 0) || !open(x + dx, y + dy) {
                    continue;
                }
                let diagonal = dx != 0 && dy != 0;
                if diagonal && !cost.corner_cutting && !(open(x + dx, y) && open(x, y + dy)) {
                    continue;
                }
                let class = map.class(Cell::new((x + dx) as u32, (y + dy) as u32));
                let nd = d + if diagonal {
                    cost.diagonal[class as usize]
                } else {
                    cost.straight[class as usize]
                };
                let i = ((y + dy) * w + x + dx) as usize;
                if nd < dist[i] {
                    dist[i] = nd;
                    heap.push(Item(nd, (x + dx) as u32, (y + dy) as u32));
                }
            }
        }
    }
    dist
}

/// Checks a path step by step: endpoints, adjacency, traversable cells, the corner rule, and
/// that the reported cost adds up.
fn assert_valid_path(
    map: &RoadMap,
    blocked: &BitGrid,
    cost: &CostModel,
    cells: &[Cell],
    start: Cell,
    goal: Cell,
) {
    assert_eq!(cells.first(), Some(&start));
    assert_eq!(cells.last(), Some(&goal));
    let open = |c: Cell| map.is_traversable(c, Some(blocked));
    for c in cells {
        assert!(open(*c), "path crosses untraversable {c}");
    }
    for pair in cells.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        assert!(
            dx <= 1 && dy <= 1 && (dx, dy) != (0, 0),
            "{a} → {b} is not a step"
        );
        if dx == 1 && dy == 1 && !cost.corner_cutting {
            assert!(
                open(Cell::new(b.x, a.y)) && open(Cell::new(a.x, b.y)),
                "{a} → {b} cuts a corner"
            );
        }
    }
}

/// A random small map with a blocked mask.
fn arb_case() -> impl Strategy<Value = (RoadMap, BitGrid, usize, usize)> {
    (2u32..12, 2u32..12).prop_flat_map(|(w, h)| {
        let n = (w * h) as usize;
        (
            proptest::collection::vec(0u8..10, n),
            proptest::collection::vec(0u8..10, n),
            0..n,
            0..n,
        )
            .prop_map(move |(classes, blocks, s, g)| {
                let classes = classes
                    .into_iter()
                    .map(|v| match v {
                        0..=2 => RoadClass::Background,
                        3..=6 => RoadClass::Good,
                        _ => RoadClass::Bad,
                    })
                    .collect();
                let map = RoadMap::new(Grid::from_vec(w, h, classes).expect("sizes"), 1.0);
                let mut blocked = BitGrid::new(w, h);
                for (i, b) in blocks.into_iter().enumerate() {
                    blocked.set(map.classes().cell_at(i), b == 0);
                }
                (map, blocked, s, g)
            })
    })
}

proptest! {
    // About 60 % of random cases put an endpoint off the road and are rejected (≈ 900 rejects
    // for 600 cases, near proptest's default limit of 1024): a larger limit keeps the run from
    // failing on the draw rather than on the planners.
    #![proptest_config(ProptestConfig {
        cases: 600,
        max_global_rejects: 10_000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn optimal_and_paper_equal_dijkstra((map, blocked, s, g) in arb_case(), bad in 1.0f64..200.0) {
        let (start, goal) = (map.classes().cell_at(s), map.classes().cell_at(g));
        prop_assume!(map.is_traversable(start, Some(&blocked)) && map.is_traversable(goal, Some(&blocked)));
        for (kind, cost) in [
            (PlannerKind::Optimal, CostModel::optimal(bad)),
            (PlannerKind::Paper, CostModel::paper()),
        ] {
            let expected = dijkstra(&map, &blocked, &cost, start)[map.classes().index(goal)];
            // Plain octile heuristic, and landmark bounds built without the blocked mask.
            let mut plain = Planner::with_cost_model(kind, cost).expect("valid model");
            let mut prepared = Planner::with_cost_model(kind, cost).expect("valid model");
            prepared.prepare(&map);
            for planner in [&mut plain, &mut prepared] {
            match planner.plan(&map, Some(&blocked), start, goal) {
                Ok(route) => {
                    prop_assert!((route.cost - expected).abs() <= 1e-9 * expected.max(1.0),
                        "{kind}: A* {} vs Dijkstra {expected}", route.cost);
                    assert_valid_path(&map, &blocked, &cost, &route.cells, start, goal);
                    let rescored = cost.path_cost(&map, &route.cells);
                    prop_assert!((rescored - route.cost).abs() <= 1e-9 * rescored.max(1.0));
                    prop_assert!((route.length_cells - path_length_cells(&route.cells)).abs() < 1e-12);
                    prop_assert_eq!(route.corner_cuts, 0);
                }
                Err(PlanError::Unreachable { component_cells }) => {
                    prop_assert!(expected.is_infinite(), "{kind}: unreachable but Dijkstra found {expected}");
                    let reachable = dijkstra(&map, &blocked, &cost, start)
                        .iter()
                        .filter(|d| d.is_finite())
                        .count();
                    prop_assert_eq!(component_cells, reachable);
                }
                Err(e) => prop_assert!(false, "{kind}: unexpected error {e}"),
            }
            }
        }
    }

    #[test]
    fn paper_compat_is_never_cheaper_than_the_optimum((map, blocked, s, g) in arb_case()) {
        let (start, goal) = (map.classes().cell_at(s), map.classes().cell_at(g));
        prop_assume!(map.is_traversable(start, Some(&blocked)) && map.is_traversable(goal, Some(&blocked)));
        // The published code cuts corners, so its optimum allows that too.
        let same_moves = CostModel::paper().with_corner_cutting(true);
        let best = dijkstra(&map, &blocked, &same_moves, start)[map.classes().index(goal)];
        let mut compat = Planner::new(PlannerKind::PaperCompat, 100.0).expect("planner");
        match compat.plan(&map, Some(&blocked), start, goal) {
            Ok(route) => {
                prop_assert!(route.cost >= best - 1e-9 * best.max(1.0), "compat {} < optimum {best}", route.cost);
                assert_valid_path(&map, &blocked, &same_moves, &route.cells, start, goal);
                prop_assert!((same_moves.path_cost(&map, &route.cells) - route.cost).abs() < 1e-9 * best.max(1.0));
            }
            Err(PlanError::Unreachable { .. }) => prop_assert!(best.is_infinite()),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}

fn map_from_rows(rows: &[&str]) -> RoadMap {
    let w = rows[0].len() as u32;
    let classes = rows
        .iter()
        .flat_map(|r| r.chars())
        .map(|c| match c {
            'G' => RoadClass::Good,
            'B' => RoadClass::Bad,
            _ => RoadClass::Background,
        })
        .collect();
    RoadMap::new(
        Grid::from_vec(w, rows.len() as u32, classes).expect("rows agree"),
        1.0,
    )
}

fn cells(v: &[(u32, u32)]) -> Vec<Cell> {
    v.iter().map(|&(x, y)| Cell::new(x, y)).collect()
}

/// Worked by hand (B = white/bad, G = green/good), start (0,0), goal (2,1):
/// ```text
/// B G G
/// B B B
/// ```
/// Start is white: E (1,0) costs +100 (straight from white) → g 100, h(green) 1, f 101. The
/// colour variable now holds 100, so S (0,1) falls through to +1.4: h(white) 280, f 281.4;
/// SE (1,1): +1.4, h 140, f 141.4. Pop (1,0) (g stored 100). Its E (2,0): +1 (green, variable
/// 255) → f 101 + 1.4 = 102.4; S (1,1) +1.4 → f 241.4, not better; SW (0,1) not better;
/// SE (2,1) = goal: +1.4 → g 101.4, h 0, f 101.4. Pop the goal (f 101.4 < 102.4).
/// Path (0,0) (1,0) (2,1): re-scored with the paper's costs 1 (good) + 140 (diagonal into bad)
/// = 141, while the optimum is (0,0) (1,0) (2,0) (2,1) = 1 + 1 + 100 = 102.
#[test]
fn paper_compat_hand_computed_cell_left_cost() {
    let map = map_from_rows(&["BGG", "BBB"]);
    let mut p = Planner::new(PlannerKind::PaperCompat, 100.0).expect("planner");
    let route = p
        .plan(&map, None, Cell::new(0, 0), Cell::new(2, 1))
        .expect("route");
    assert_eq!(route.cells, cells(&[(0, 0), (1, 0), (2, 1)]));
    assert!((route.cost - 141.0).abs() < 1e-9, "{}", route.cost);
    assert_eq!(route.expanded, 3);
    let mut best = Planner::with_cost_model(
        PlannerKind::Paper,
        CostModel::paper().with_corner_cutting(true),
    )
    .expect("planner");
    let optimum = best
        .plan(&map, None, Cell::new(0, 0), Cell::new(2, 1))
        .expect("route");
    assert_eq!(optimum.cells, cells(&[(0, 0), (1, 0), (2, 0), (2, 1)]));
    assert!((optimum.cost - 102.0).abs() < 1e-9);
}

/// Worked by hand, start (0,0), goal (4,1):
/// ```text
/// G B G G G
/// G G B G B
/// ```
/// From the start: E (1,0) white +1 (variable 255 → green rule), h(white) 380; S (0,1) +1.4
/// (variable now 1), f 7.0; SE (1,1) +1.4, h 4.2, f 5.6. Pop (1,1) (g 1): NE (2,0) +1.4 → g 2.4,
/// f 4.8 (the others are not better or costlier). Pop (2,0) (g 2): E (3,0) +1.4 (variable 3)
/// → f 4.4; SE (3,1) +1.4 → f 4.8. Pop (3,0) (g 3): SE (4,1) goal +1.4 → f 4.4, ahead of E (4,0)
/// at 5.4. Pop the goal. Path (0,0) (1,1) (2,0) (3,0) (4,1), five expansions; re-scored:
/// 1.4 + 1.4 + 1 + 140 = 143.8, against the optimum 1.4 + 1.4 + 1.4 + 100 = 104.2 by (3,1).
#[test]
fn paper_compat_hand_computed_zigzag() {
    let map = map_from_rows(&["GBGGG", "GGBGB"]);
    let mut p = Planner::new(PlannerKind::PaperCompat, 100.0).expect("planner");
    let route = p
        .plan(&map, None, Cell::new(0, 0), Cell::new(4, 1))
        .expect("route");
    assert_eq!(
        route.cells,
        cells(&[(0, 0), (1, 1), (2, 0), (3, 0), (4, 1)])
    );
    assert!((route.cost - 143.8).abs() < 1e-9, "{}", route.cost);
    assert_eq!(route.expanded, 5);
    let mut paper = Planner::new(PlannerKind::Paper, 100.0).expect("planner");
    let optimum = paper
        .plan(&map, None, Cell::new(0, 0), Cell::new(4, 1))
        .expect("route");
    assert!((optimum.cost - 104.2).abs() < 1e-9, "{}", optimum.cost);
}

/// The published code takes any diagonal, even between two blocked cells.
#[test]
fn paper_compat_cuts_corners_and_ours_do_not() {
    let map = map_from_rows(&["G.", ".G"]);
    let (s, g) = (Cell::new(0, 0), Cell::new(1, 1));
    let mut compat = Planner::new(PlannerKind::PaperCompat, 100.0).expect("planner");
    let route = compat
        .plan(&map, None, s, g)
        .expect("compat squeezes through");
    assert_eq!(route.corner_cuts, 1);
    let mut optimal = Planner::new(PlannerKind::Optimal, 100.0).expect("planner");
    assert_eq!(
        optimal.plan(&map, None, s, g),
        Err(PlanError::Unreachable { component_cells: 1 })
    );
}

#[test]
fn off_road_endpoints_name_the_nearest_road() {
    let map = map_from_rows(&["....", "..G.", "...."]);
    let mut p = Planner::new(PlannerKind::Optimal, 100.0).expect("planner");
    let err = p
        .plan(&map, None, Cell::new(0, 0), Cell::new(2, 1))
        .expect_err("start is background");
    let text = err.to_string();
    assert!(
        text.contains("start (0, 0)") && text.contains("(2, 1)") && text.contains("2.2 cells"),
        "{text}"
    );
    let err = p
        .plan(&map, None, Cell::new(2, 1), Cell::new(9, 1))
        .expect_err("goal outside");
    assert!(matches!(err, PlanError::OutOfBounds { .. }), "{err}");
}

#[test]
fn buffers_are_reused_across_plans_on_one_map() {
    let map = demo::demo_map();
    let mut p = Planner::new(PlannerKind::Optimal, 100.0).expect("planner");
    let first = p
        .plan(&map, None, demo::DEMO_START, demo::DEMO_GOAL)
        .expect("route");
    // A blocked mask across the first route forces a detour; lifting it restores the route.
    let mut blocked = BitGrid::new(map.width(), map.height());
    let mid = first.cells[first.cells.len() / 2];
    for dy in -6i64..=6 {
        for dx in -6i64..=6 {
            let (x, y) = (i64::from(mid.x) + dx, i64::from(mid.y) + dy);
            if map.classes().contains_xy(x, y) {
                blocked.set(Cell::new(x as u32, y as u32), true);
            }
        }
    }
    let detour = p
        .plan(&map, Some(&blocked), demo::DEMO_START, demo::DEMO_GOAL)
        .expect("detour");
    assert!(detour.cost > first.cost);
    assert!(!detour.cells.contains(&mid));
    let again = p
        .plan(&map, None, demo::DEMO_START, demo::DEMO_GOAL)
        .expect("route");
    assert_eq!(again.cells, first.cells);
}

#[test]
fn demo_asset_is_what_the_generator_draws() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_roads.png");
    let loaded = mask::read_mask(&path, mask::DEFAULT_TOLERANCE).expect("asset loads");
    assert_eq!(loaded.unmatched_pixels, 0);
    let drawn = demo::demo_map();
    assert_eq!(
        loaded.map.classes(),
        drawn.classes(),
        "regenerate with `emberpath demo-map`"
    );
    let (_, good, bad) = drawn.class_counts();
    assert!(good > 0 && bad > 0);
}

#[test]
fn mask_round_trip_keeps_classes() {
    let map = demo::demo_map();
    let dir = std::env::temp_dir().join(format!("emberpath-mask-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("roads.png");
    mask::write_map_png(&map, &path).expect("write");
    let back = RoadMap::load(&path).expect("read back").map;
    assert_eq!(back.classes(), map.classes());
    std::fs::remove_dir_all(&dir).ok();
}

fn data_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/movingai");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
        "{} is missing and EMBERPATH_REQUIRE_DATA=1",
        dir.display()
    );
    println!("skipped: {} not found", dir.display());
    None
}

/// Every scenario file under ../shared/data/movingai passes `emberpath scen`.
#[test]
fn every_movingai_scenario_passes_scen() {
    let Some(dir) = data_dir() else { return };
    let mut files = Vec::new();
    for sub in std::fs::read_dir(&dir).expect("data dir") {
        let sub = sub.expect("entry").path();
        if sub.is_dir() {
            for f in std::fs::read_dir(&sub).expect("sub dir") {
                let f = f.expect("entry").path();
                if f.to_string_lossy().ends_with(".scen") {
                    files.push(f);
                }
            }
        }
    }
    files.sort();
    assert!(
        files.len() >= 13,
        "expected the 13 scenario files, found {}",
        files.len()
    );
    for f in &files {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .arg("scen")
            .arg(f)
            .arg("--json")
            .output()
            .expect("run emberpath");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}: {stdout} {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(&stdout).expect("JSON");
        let problems = movingai::read_scen(f).expect("scen").len();
        assert_eq!(v["problems"], problems);
        assert_eq!(v["mismatches"], 0);
        println!(
            "{}: {problems} problems, median {} µs",
            f.display(),
            v["median_micros"]
        );
    }
}

/// The embedded default scene: deterministic, one connected road network, good roads in the
/// valleys and bad tracks over the slopes, ignitions in fuel.
#[test]
fn default_scene_roads_follow_the_terrain() {
    use emberpath::scenario::generate::{DEFAULT_SIZE, generate};
    let a = generate(DEFAULT_SIZE, 1);
    let b = generate(DEFAULT_SIZE, 1);
    assert_eq!(a.map.classes(), b.map.classes(), "same seed, same scene");
    assert_eq!(a.terrain, b.terrain);
    let (bg, good, bad) = a.map.class_counts();
    let roads = good + bad;
    assert!(good > 0 && bad > 0, "both classes");
    let share = roads as f64 / (bg + roads) as f64;
    assert!((0.005..0.08).contains(&share), "road share {share}");
    assert!(a.map.component_size(a.start, None) as f64 >= 0.95 * roads as f64);
    let mean_over = |class, f: &dyn Fn(Cell) -> f64| {
        let cells: Vec<Cell> = a
            .map
            .classes()
            .iter_cells()
            .filter(|(_, c)| **c == class)
            .map(|(c, _)| c)
            .collect();
        cells.iter().map(|&c| f(c)).sum::<f64>() / cells.len() as f64
    };
    let mean_slope = |class| mean_over(class, &|c| a.terrain.slope_fraction(c));
    let mean_height = |class| mean_over(class, &|c| a.terrain.elevation_m(c));
    assert!(
        mean_slope(RoadClass::Good) < mean_slope(RoadClass::Bad),
        "main roads are flatter than tracks"
    );
    assert!(
        mean_height(RoadClass::Good) < mean_height(RoadClass::Bad),
        "main roads run lower"
    );
    assert!((2..=3).contains(&a.ignitions.len()));
    for c in &a.ignitions {
        assert!(
            a.fuel[*c] != 0 && !a.map.class(*c).is_road(),
            "ignition {c} must be in fuel"
        );
    }
    let mut p = Planner::new(PlannerKind::Optimal, 100.0).expect("planner");
    let route = p
        .plan(&a.map, None, a.start, a.goal)
        .expect("start and goal are connected");
    assert!(
        route.length_m > 5_000.0,
        "the towns are far apart: {} m",
        route.length_m
    );
    assert_ne!(generate(DEFAULT_SIZE, 2).map.classes(), a.map.classes());
}

mod time_aware {
    use super::*;
    use emberpath::plan::time_aware::{Speeds, fastest_safe_route};

    /// Every simple path by depth-first search, with the same moves and timing rules.
    #[allow(clippy::too_many_arguments)]
    fn brute_force(
        map: &RoadMap,
        fire: &Grid<f64>,
        speeds: Speeds,
        margin: f64,
        at: Cell,
        t: f64,
        goal: Cell,
        seen: &mut Vec<Cell>,
        best: &mut f64,
    ) {
        if at == goal {
            *best = best.min(t);
            return;
        }
        let open = |c: Cell| map.is_traversable(c, None);
        for step in emberpath::grid::NEIGHBOURS_8 {
            let Some(next) = map.classes().neighbour(at, step) else {
                continue;
            };
            if !open(next)
                || seen.contains(&next)
                || !emberpath::grid::diagonal_allowed(at, step, open)
            {
                continue;
            }
            let speed = if map.class(next) == RoadClass::Good {
                speeds.good_mps
            } else {
                speeds.bad_mps
            };
            let tn = t + step.length_cells() * map.cell_size_m() / speed;
            if tn + margin > fire[next] {
                continue;
            }
            seen.push(next);
            brute_force(map, fire, speeds, margin, next, tn, goal, seen, best);
            seen.pop();
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn fastest_safe_route_equals_brute_force(
            (w, h) in (2u32..=3, 2u32..=4),
            classes in proptest::collection::vec(0u8..10, 12),
            fire in proptest::collection::vec(0u32..40, 12),
            margin in 0.0f64..5.0,
        ) {
            let n = (w * h) as usize;
            let classes = classes[..n].iter().map(|v| match v { 0..=1 => RoadClass::Background, 2..=6 => RoadClass::Good, _ => RoadClass::Bad }).collect();
            let map = RoadMap::new(Grid::from_vec(w, h, classes).expect("sizes"), 10.0);
            // Fire arrival 0–39 s, or never (≥ 30).
            let fire = Grid::from_vec(w, h, fire[..n].iter().map(|&t| if t >= 30 { f64::INFINITY } else { f64::from(t) }).collect()).expect("sizes");
            let speeds = Speeds { good_mps: 5.0, bad_mps: 2.0 };
            let (start, goal) = (Cell::new(0, 0), Cell::new(w - 1, h - 1));
            prop_assume!(map.is_traversable(start, None) && map.is_traversable(goal, None) && margin <= fire[start]);
            let mut best = f64::INFINITY;
            brute_force(&map, &fire, speeds, margin, start, 0.0, goal, &mut vec![start], &mut best);
            match fastest_safe_route(&map, None, &fire, speeds, margin, start, 0.0, goal) {
                Ok(route) => {
                    prop_assert!((route.travel_time_s() - best).abs() < 1e-9, "{} vs brute force {best}", route.travel_time_s());
                    for (c, t) in route.cells.iter().zip(&route.times_s) {
                        prop_assert!(t + margin <= fire[*c] + 1e-9, "cell {c} at {t} s, fire at {}", fire[*c]);
                    }
                    prop_assert!(route.min_margin_s >= margin - 1e-9);
                }
                Err(_) => prop_assert!(best.is_infinite(), "brute force found {best}"),
            }
        }
    }
}
