//! The time-aware planner: the fastest route that keeps a safety margin from the fire.
//!
//! **Objective.** Among the routes from the start (left at `t0_s`) to the goal over traversable
//! road cells (8 neighbours, no corner cutting), with the time to enter a cell =
//! step length / speed on that cell's road class, find one of least travel time such that the
//! evacuee is in every cell of it (the start included) at least `safety_margin_s` before the
//! fire is predicted there: `t(c) + safety_margin_s ≤ fire_arrival_s(c)`.
//!
//! Step times are fixed and the constraints are deadlines, so arriving earlier at a cell never
//! hurts what can follow: Dijkstra on travel time that drops every cell reached past its
//! deadline finds exactly that optimum (checked against brute force over all simple paths).

use std::collections::BinaryHeap;

use super::request::{Endpoint, PlanError, check_request, path_length_cells};
use crate::grid::{BitGrid, Cell, Grid, NEIGHBOURS_8};
use crate::queue::Smallest;
use crate::roads::{RoadClass, RoadMap};

/// Travel speeds on each road class, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speeds {
    pub good_mps: f64,
    pub bad_mps: f64,
}

impl Speeds {
    /// The speed on a cell of `class`, m/s.
    pub fn on(&self, class: RoadClass) -> f64 {
        match class {
            RoadClass::Good => self.good_mps,
            _ => self.bad_mps,
        }
    }
}

/// Time to travel `cells` in order at `speeds` (entering a cell at its class's speed), seconds.
pub fn travel_time_along(map: &RoadMap, cells: &[Cell], speeds: Speeds) -> f64 {
    cells
        .windows(2)
        .map(|w| {
            let diagonal = w[0].x != w[1].x && w[0].y != w[1].y;
            let step_m = if diagonal {
                std::f64::consts::SQRT_2
            } else {
                1.0
            } * map.cell_size_m();
            step_m / speeds.on(map.class(w[1]))
        })
        .sum()
}

/// A route with the time the evacuee reaches each cell.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedRoute {
    pub cells: Vec<Cell>,
    /// Time at each cell, seconds (the first is `t0_s`).
    pub times_s: Vec<f64>,
    pub length_m: f64,
    /// Smallest `fire_arrival − time` along the route (infinity when no fire is predicted).
    pub min_margin_s: f64,
    pub expanded: usize,
}

impl TimedRoute {
    pub fn travel_time_s(&self) -> f64 {
        self.times_s.last().copied().unwrap_or(0.0) - self.times_s.first().copied().unwrap_or(0.0)
    }
}

/// The fastest safe route (see the module docs). `fire_arrival_s` holds the predicted fire
/// arrival per cell (infinity where none is predicted).
#[allow(clippy::too_many_arguments)]
pub fn fastest_safe_route(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    fire_arrival_s: &Grid<f64>,
    speeds: Speeds,
    safety_margin_s: f64,
    start: Cell,
    t0_s: f64,
    goal: Cell,
) -> Result<TimedRoute, PlanError> {
    check_request(map, blocked, start, goal)?;
    let deadline =
        |c: Cell| fire_arrival_s.get(c).copied().unwrap_or(f64::INFINITY) - safety_margin_s;
    if t0_s > deadline(start) {
        return Err(PlanError::OffRoad {
            which: Endpoint::Start,
            cell: start,
            reason: "the fire is predicted there within the safety margin",
            nearest: None,
        });
    }
    let arrival = fire_arrival_s.as_slice();
    let mut route =
        fastest_route_where(map, blocked, speeds, None, start, t0_s, &[goal], |i, t| {
            t <= arrival[i] - safety_margin_s
        })?;
    route.min_margin_s = route
        .cells
        .iter()
        .zip(&route.times_s)
        .map(|(c, t)| fire_arrival_s[*c] - t)
        .fold(f64::INFINITY, f64::min);
    Ok(route)
}

/// The cost model whose costs are travel times at `speeds` on `map` (seconds per step): its
/// landmark tables ([`Landmarks::build`]) bound the travel time between any two cells from
/// below, under any closure or deadline, which makes a much tighter heuristic than the straight
/// line at the fastest speed.
pub fn travel_time_costs(map: &RoadMap, speeds: Speeds) -> crate::plan::CostModel {
    let cs = map.cell_size_m();
    let s2 = std::f64::consts::SQRT_2;
    let (g, b) = (cs / speeds.good_mps, cs / speeds.bad_mps);
    crate::plan::CostModel {
        straight: [f64::INFINITY, g, b],
        diagonal: [f64::INFINITY, g * s2, b * s2],
        corner_cutting: false,
    }
}

/// Lower bounds on travel time for [`fastest_route_where`]: landmark tables on
/// [`travel_time_costs`] and a dense cell → road-node index to read them by cell.
#[derive(Debug, Clone)]
pub struct TimeBounds {
    landmarks: crate::plan::landmarks::Landmarks,
    speeds: Speeds,
    /// Road-graph node of each cell (`u32::MAX` off road).
    node_of_cell: Vec<u32>,
}

impl TimeBounds {
    /// Builds the bounds for `map` at `speeds` (a few full passes over the road cells).
    pub fn build(map: &RoadMap, speeds: Speeds) -> Self {
        let landmarks =
            crate::plan::landmarks::Landmarks::build(map, &travel_time_costs(map, speeds));
        let mut node_of_cell = vec![u32::MAX; map.classes().len()];
        for (n, node) in map.graph().nodes().iter().enumerate() {
            node_of_cell[node.cell as usize] = n as u32;
        }
        Self {
            landmarks,
            speeds,
            node_of_cell,
        }
    }

    /// Whether these bounds were built for `map` at `speeds`.
    pub fn fits(&self, map: &RoadMap, speeds: Speeds) -> bool {
        self.speeds == speeds
            && self.node_of_cell.len() == map.classes().len()
            && self.landmarks.fits(map, &travel_time_costs(map, speeds))
    }

    #[inline]
    fn row(&self, i: usize) -> Option<&[f64; 2 * crate::plan::landmarks::LANDMARKS]> {
        let n = *self.node_of_cell.get(i)?;
        self.landmarks.table.get(n as usize)
    }
}

/// Search state per road node, reused from one search to the next on a thread (a search would
/// otherwise allocate and clear it each time): an entry is valid only where its stamp is the
/// search's.
#[derive(Default)]
struct Scratch {
    time: Vec<f64>,
    /// The heuristic of a cell reached in this search (it depends on the cell alone).
    h: Vec<f64>,
    parent: Vec<u32>,
    stamp: Vec<u32>,
    search: u32,
}

impl Scratch {
    fn begin(&mut self, n: usize) {
        if self.stamp.len() != n || self.search == u32::MAX {
            self.time = vec![f64::INFINITY; n];
            self.h = vec![f64::INFINITY; n];
            self.parent = vec![u32::MAX; n];
            self.stamp = vec![0; n];
            self.search = 0;
        }
        self.search += 1;
    }
    #[inline]
    fn time(&self, i: usize) -> f64 {
        if self.stamp[i] == self.search {
            self.time[i]
        } else {
            f64::INFINITY
        }
    }
    #[inline]
    fn set(&mut self, i: usize, t: f64, parent: u32) {
        self.stamp[i] = self.search;
        self.time[i] = t;
        self.parent[i] = parent;
    }
    /// The heuristic stored with a cell reached in this search.
    #[inline]
    fn h(&self, i: usize) -> Option<f64> {
        (self.stamp[i] == self.search).then(|| self.h[i])
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The fastest route from `start` (left at `t0_s`) to whichever of `goals` it reaches first,
/// entering a cell (row-major index `i`) at time `t` only where `usable(i, t)`; the start is
/// where the evacuee already stands and is not asked. One search for all goals: Dijkstra on
/// travel time, goal-directed by a lower bound on the time to the nearest goal (the straight
/// line at the fastest speed, and with [`TimeBounds`] their landmarks' triangle bounds; consistent either way, so the first goal taken off the queue is reached
/// soonest). With deadlines (`usable` true up to a time per cell) this is exact: arriving
/// earlier never hurts. `min_margin_s` of the result is left at infinity for the caller.
#[allow(clippy::too_many_arguments)]
pub fn fastest_route_where(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    speeds: Speeds,
    bounds: Option<&TimeBounds>,
    start: Cell,
    t0_s: f64,
    goals: &[Cell],
    usable: impl Fn(usize, f64) -> bool,
) -> Result<TimedRoute, PlanError> {
    if goals.is_empty() {
        return Err(PlanError::Unreachable {
            component_cells: map.component_size(start, blocked),
        });
    }
    for &goal in goals {
        check_request(map, blocked, start, goal)?;
    }
    let grid = map.classes();
    let cs = map.cell_size_m();
    let bounds = bounds.filter(|b| b.fits(map, speeds));
    let fastest = speeds.good_mps.max(speeds.bad_mps);
    // Seconds per cell of straight and diagonal steps at the fastest speed.
    let (hs, hd) = (cs / fastest, std::f64::consts::SQRT_2 * cs / fastest);
    let targets: Vec<(Cell, Option<&[f64; 2 * crate::plan::landmarks::LANDMARKS]>)> = goals
        .iter()
        .map(|g| (*g, bounds.and_then(|b| b.row(grid.index(*g)))))
        .collect();
    let heuristic = |c: Cell, i: usize| {
        let row = bounds.and_then(|b| b.row(i));
        let mut best = f64::INFINITY;
        for (g, goal_row) in &targets {
            let dx = f64::from(c.x.abs_diff(g.x));
            let dy = f64::from(c.y.abs_diff(g.y));
            let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
            let mut h = hs * hi + (hd - hs) * lo;
            if let (Some(r), Some(gr)) = (row, goal_row) {
                h = h.max(crate::plan::landmarks::Landmarks::bound(r, gr));
            }
            best = best.min(h);
        }
        best
    };
    // The search runs over the road graph (road cells only): its state stays in cache.
    let graph = map.graph();
    let info = graph.nodes();
    let node_of = |c: Cell| graph.node_of_cell(grid.index(c) as u32);
    let (Some(start_n), goal_ns) = (
        node_of(start),
        goals
            .iter()
            .filter_map(|&g| node_of(g))
            .collect::<Vec<u32>>(),
    ) else {
        return Err(PlanError::Unreachable { component_cells: 0 });
    };
    let w = map.width() as isize;
    // Row-major offsets of the eight moves (for the blocked mask) and each move's time on each
    // class (`RoadClass as usize`), computed as the re-timing below computes them.
    let offsets: [isize; 8] = NEIGHBOURS_8.map(|s| s.dy as isize * w + s.dx as isize);
    let class_speed = [speeds.bad_mps, speeds.good_mps, speeds.bad_mps];
    let step_s: [[f64; 3]; 8] =
        NEIGHBOURS_8.map(|s| class_speed.map(|v| s.length_cells() * cs / v));
    SCRATCH.with_borrow_mut(|scratch| {
        scratch.begin(graph.len());
        let mut heap = BinaryHeap::new();
        let start_u = start_n as usize;
        scratch.set(start_u, t0_s, u32::MAX);
        scratch.h[start_u] = heuristic(start, grid.index(start));
        heap.push(Smallest(t0_s + scratch.h[start_u], start_n));
        let mut expanded = 0;
        let mut reached = None;
        while let Some(Smallest(f, u)) = heap.pop() {
            let ui = u as usize;
            let t = scratch.time(ui);
            // Every queued node was reached, so its heuristic is stored.
            if f > t + scratch.h[ui] {
                continue; // stale entry
            }
            expanded += 1;
            if goal_ns.contains(&u) {
                reached = Some(ui);
                break;
            }
            let here = info[ui];
            let around = here.neighbours(u);
            let mut moves = u32::from(here.moves);
            if let Some(b) = blocked {
                let cell = here.cell as usize;
                moves = crate::plan::astar::drop_blocked(moves, false, |k| {
                    b.get_index(cell.wrapping_add_signed(offsets[k]))
                });
            }
            while moves != 0 {
                let k = moves.trailing_zeros() as usize;
                moves &= moves - 1;
                let v = around[k] as usize;
                let t_next = t + step_s[k][here.neighbour_class(k)];
                if t_next >= scratch.time(v) {
                    continue;
                }
                let n = info[v].cell as usize;
                if usable(n, t_next) {
                    let h = scratch
                        .h(v)
                        .unwrap_or_else(|| heuristic(Cell::new(info[v].x, info[v].y), n));
                    if h.is_finite() {
                        scratch.set(v, t_next, u);
                        scratch.h[v] = h;
                        heap.push(Smallest(t_next + h, v as u32));
                    }
                }
            }
        }
        let Some(goal_u) = reached else {
            // What the search could reach in time (a component count would cost another pass).
            return Err(PlanError::Unreachable {
                component_cells: expanded,
            });
        };
        let cell_of = |u: usize| Cell::new(info[u].x, info[u].y);
        let mut cells = vec![cell_of(goal_u)];
        let mut u = goal_u;
        while scratch.parent[u] != u32::MAX {
            u = scratch.parent[u] as usize;
            cells.push(cell_of(u));
        }
        cells.reverse();
        // The times along the path as the walk makes them. A parent can only have improved
        // after its child was reached through it, so with deadlines these are never later than
        // the times checked; a rule that is not a deadline (smoke that comes and goes) could
        // fail at an earlier time, and such a path is refused rather than returned.
        let mut times_s = Vec::with_capacity(cells.len());
        let mut t = t0_s;
        times_s.push(t);
        for pair in cells.windows(2) {
            let diagonal = pair[0].x != pair[1].x && pair[0].y != pair[1].y;
            let length = if diagonal {
                std::f64::consts::SQRT_2
            } else {
                1.0
            };
            t += length * cs / speeds.on(map.class(pair[1]));
            if !usable(grid.index(pair[1]), t) {
                return Err(PlanError::Unreachable {
                    component_cells: expanded,
                });
            }
            times_s.push(t);
        }
        Ok(TimedRoute {
            length_m: path_length_cells(&cells) * cs,
            cells,
            times_s,
            min_margin_s: f64::INFINITY,
            expanded,
        })
    })
}

/// The earliest time the evacuee, leaving `start` at `t0_s`, can reach every road cell at
/// `speeds` over the cells `blocked` leaves open (infinity where it cannot): plain Dijkstra.
pub fn arrival_times(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    speeds: Speeds,
    start: Cell,
    t0_s: f64,
) -> Grid<f64> {
    let grid = map.classes();
    let mut time = vec![f64::INFINITY; grid.len()];
    if !map.contains(start) {
        return Grid::new(map.width(), map.height(), f64::INFINITY);
    }
    let traversable = |c: Cell| map.is_traversable(c, blocked);
    let cs = map.cell_size_m();
    let mut heap = BinaryHeap::new();
    time[grid.index(start)] = t0_s;
    heap.push(Smallest(t0_s, grid.index(start) as u32));
    while let Some(Smallest(t, i)) = heap.pop() {
        let i = i as usize;
        if t > time[i] {
            continue;
        }
        let cell = grid.cell_at(i);
        for step in NEIGHBOURS_8 {
            let Some(next) = grid.neighbour(cell, step) else {
                continue;
            };
            if !traversable(next) || !crate::grid::diagonal_allowed(cell, step, traversable) {
                continue;
            }
            let t_next = t + step.length_cells() * cs / speeds.on(map.class(next));
            let n = grid.index(next);
            if t_next < time[n] {
                time[n] = t_next;
                heap.push(Smallest(t_next, n as u32));
            }
        }
    }
    Grid::from_vec(map.width(), map.height(), time)
        .unwrap_or_else(|| Grid::new(map.width(), map.height(), f64::INFINITY))
}
