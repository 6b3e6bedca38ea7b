//! Planner benchmark: our A* beside the `pathfinding` crate's `astar`, side by side in one run,
//! on the same grids and the same cost model, with the costs checked equal on every problem.
//! Ours is timed with its landmark bounds (built once per map, time reported apart) and with the
//! plain octile heuristic the peer uses.
//!
//! `cargo bench --bench planner` runs it all; `cargo bench --bench planner -- quick` runs every
//! 10th scenario problem. Maps come from `../shared/data/movingai`; when that folder is absent the
//! scenario part prints a skip line (and fails with `EMBERPATH_REQUIRE_DATA=1`).

use std::path::Path;
use std::time::Instant;

use emberpath::grid::{NEIGHBOURS_8, diagonal_allowed};
use emberpath::plan::AStar;
use emberpath::roads::demo::draw_line_4;
use emberpath::roads::movingai;
use emberpath::{Cell, CostModel, Grid, Planner, PlannerKind, RoadClass, RoadMap};
use pathfinding::num_traits::Zero;

/// A total order on non-negative costs, as `pathfinding` needs `Ord + Zero`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
struct Cost(f64);
impl Eq for Cost {}
impl PartialOrd for Cost {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cost {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}
impl std::ops::Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost(self.0 + o.0)
    }
}
impl Zero for Cost {
    fn zero() -> Self {
        Cost(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

/// The peer: `pathfinding::directed::astar::astar` with our move rules and costs.
fn peer_cost(map: &RoadMap, cost: &CostModel, start: Cell, goal: Cell) -> Option<f64> {
    let hs = cost.straight[1].min(cost.straight[2]);
    let hd = cost.diagonal[1].min(cost.diagonal[2]);
    let passable = |c: Cell| map.is_traversable(c, None);
    let (path_cost, _) = pathfinding::directed::astar::astar(
        &start,
        |&c: &Cell| {
            NEIGHBOURS_8.into_iter().filter_map(move |step| {
                let n = map.classes().neighbour(c, step)?;
                (passable(n) && diagonal_allowed(c, step, passable))
                    .then(|| (n, Cost(cost.step_cost(map.class(n), step.is_diagonal()))))
            })
        },
        |c: &Cell| {
            let dx = f64::from(c.x.abs_diff(goal.x));
            let dy = f64::from(c.y.abs_diff(goal.y));
            Cost(hs * dx.max(dy) + (hd - hs) * dx.min(dy))
        },
        |c: &Cell| *c == goal,
    )
    .map(|(path, c)| (c, path))?;
    Some(path_cost.0)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

struct Row {
    prepare_ms: f64,
    /// Our planner without landmark bounds (the plain octile heuristic).
    octile_ms: f64,
    name: String,
    problems: usize,
    ours_ms: f64,
    peer_ms: f64,
    ours_median_us: f64,
    peer_median_us: f64,
}

fn run_pairs(name: &str, map: &RoadMap, cost: CostModel, pairs: &[(Cell, Cell)]) -> Row {
    let mut planner =
        Planner::with_cost_model(PlannerKind::Optimal, cost).expect("valid cost model");
    // Once per map, outside the per-problem timings; reported in its own column.
    let prepare_ms = planner.prepare(map).as_secs_f64() * 1e3;
    let mut ours = Vec::with_capacity(pairs.len());
    let mut peer = Vec::with_capacity(pairs.len());
    for (k, &(s, g)) in pairs.iter().enumerate() {
        let t = Instant::now();
        let route = planner.plan(map, None, s, g);
        ours.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let theirs = peer_cost(map, &cost, s, g);
        peer.push(t.elapsed().as_secs_f64());
        match (route, theirs) {
            (Ok(r), Some(p)) => assert!(
                (r.cost - p).abs() <= 1e-9 * p.max(1.0),
                "{name} problem {k}: ours {} vs peer {p}",
                r.cost
            ),
            (Err(_), None) => {}
            (r, p) => panic!("{name} problem {k}: ours {r:?} vs peer {p:?}"),
        }
    }
    // The same problems with the plain octile heuristic, for comparison.
    let mut plain = Planner::with_cost_model(PlannerKind::Optimal, cost).expect("valid cost model");
    let mut octile_s = 0.0;
    for (k, &(s, g)) in pairs.iter().enumerate() {
        let t = Instant::now();
        let route = plain.plan(map, None, s, g);
        octile_s += t.elapsed().as_secs_f64();
        if let (Ok(a), Ok(b)) = (&route, planner.plan(map, None, s, g)) {
            assert!(
                (a.cost - b.cost).abs() <= 1e-9 * b.cost.max(1.0),
                "{name} problem {k}"
            );
        }
    }
    Row {
        octile_ms: octile_s * 1e3,
        prepare_ms,
        name: name.to_string(),
        problems: pairs.len(),
        ours_ms: ours.iter().sum::<f64>() * 1e3,
        peer_ms: peer.iter().sum::<f64>() * 1e3,
        ours_median_us: median(&mut ours) * 1e6,
        peer_median_us: median(&mut peer) * 1e6,
    }
}

/// A deterministic 1024×1024 road network with about 5 % road cells: a coarse grid of good
/// roads, bad tracks between them, and gaps so routes must detour.
fn synthetic_1024() -> RoadMap {
    let size = 1024u32;
    let mut grid = Grid::new(size, size, RoadClass::Background);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for k in 0..12u32 {
        let p = 40 + k * 84;
        draw_line_4(
            &mut grid,
            Cell::new(0, p),
            Cell::new(size - 1, p),
            RoadClass::Good,
            2,
        );
        draw_line_4(
            &mut grid,
            Cell::new(p, 0),
            Cell::new(p, size - 1),
            RoadClass::Good,
            2,
        );
    }
    for _ in 0..220 {
        let a = Cell::new((next() % 1024) as u32, (next() % 1024) as u32);
        let b = Cell::new(
            (a.x as i64 + (next() % 240) as i64 - 120).clamp(0, 1023) as u32,
            (a.y as i64 + (next() % 240) as i64 - 120).clamp(0, 1023) as u32,
        );
        draw_line_4(&mut grid, a, b, RoadClass::Bad, 1);
    }
    // Gaps in the good grid: short stretches of background.
    for _ in 0..120 {
        let c = Cell::new((next() % 1020) as u32, (next() % 1020) as u32);
        for dy in 0..4 {
            for dx in 0..4 {
                grid[Cell::new(c.x + dx, c.y + dy)] = RoadClass::Background;
            }
        }
    }
    RoadMap::new(grid, 1.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "quick");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/movingai");
    let mut rows = Vec::new();

    if data.is_dir() {
        for rel in ["street/Boston_0_512.map.scen", "maze/maze512-32-9.map.scen"] {
            let scen = data.join(rel);
            let problems = movingai::read_scen(&scen).expect("readable scenario");
            let map_path = movingai::map_beside(&scen, &problems).expect("map field");
            let map = movingai::read_map(&map_path).expect("readable map");
            let pairs: Vec<(Cell, Cell)> = problems
                .iter()
                .enumerate()
                .filter(|(k, _)| !quick || k % 10 == 0)
                .map(|(_, p)| (p.start, p.goal))
                .collect();
            let name = rel
                .rsplit('/')
                .next()
                .unwrap_or(rel)
                .trim_end_matches(".map.scen");
            eprintln!("running {name}: {} problems…", pairs.len());
            rows.push(run_pairs(name, &map, CostModel::unit(), &pairs));
        }
    } else if std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() == Ok("1") {
        panic!("{} is missing and EMBERPATH_REQUIRE_DATA=1", data.display());
    } else {
        println!(
            "skipped: {} not found, no Moving AI comparison",
            data.display()
        );
    }

    let map = synthetic_1024();
    let (_, good, bad) = map.class_counts();
    let road_share = (good + bad) as f64 / (map.width() * map.height()) as f64;
    let roads: Vec<Cell> = map
        .classes()
        .iter_cells()
        .filter(|(_, c)| c.is_road())
        .map(|(c, _)| c)
        .collect();
    let mut seed = 7u64;
    let mut pick = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        roads[(seed >> 33) as usize % roads.len()]
    };
    let mut planner = Planner::new(PlannerKind::Optimal, 100.0).expect("valid planner");
    let pairs: Vec<(Cell, Cell)> = (0..if quick { 50 } else { 300 })
        .map(|_| (pick(), pick()))
        .filter(|&(s, g)| map.component_size(s, None) > 0 && planner.plan(&map, None, s, g).is_ok())
        .collect();
    let row = run_pairs(
        "synthetic 1024² (5 % road, bad ×100)",
        &map,
        CostModel::optimal(100.0),
        &pairs,
    );
    let replan_median_ms = row.ours_median_us / 1e3;
    rows.push(row);

    println!();
    println!(
        "| map | problems | landmarks, once per map (ms) | ours (ms) | ours, octile only (ms) | peer (ms) | ours median (µs) | peer median (µs) | speed-up | speed-up, octile only |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1}× | {:.1}× |",
            r.name,
            r.problems,
            r.prepare_ms,
            r.ours_ms,
            r.octile_ms,
            r.peer_ms,
            r.ours_median_us,
            r.peer_median_us,
            r.peer_ms / r.ours_ms,
            r.peer_ms / r.octile_ms,
        );
    }
    println!();
    println!(
        "synthetic map: {:.1} % road cells; full re-plan median {replan_median_ms:.3} ms (target ≤ 2 ms)",
        road_share * 100.0
    );
    println!(
        "search state: {} bytes per cell (target ≤ 16)",
        AStar::BYTES_PER_CELL
    );
}
