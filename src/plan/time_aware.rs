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
    let grid = map.classes();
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
    let traversable = |c: Cell| map.is_traversable(c, blocked);
    let mut time = vec![f64::INFINITY; grid.len()];
    let mut parent = vec![u32::MAX; grid.len()];
    let mut heap = BinaryHeap::new();
    time[grid.index(start)] = t0_s;
    heap.push(Smallest(t0_s, grid.index(start) as u32));
    let mut expanded = 0;
    let goal_i = grid.index(goal);
    while let Some(Smallest(t, i)) = heap.pop() {
        let i = i as usize;
        if t > time[i] {
            continue;
        }
        expanded += 1;
        if i == goal_i {
            break;
        }
        let cell = grid.cell_at(i);
        for step in NEIGHBOURS_8 {
            let Some(next) = grid.neighbour(cell, step) else {
                continue;
            };
            if !traversable(next) || !crate::grid::diagonal_allowed(cell, step, traversable) {
                continue;
            }
            let t_next = t + step.length_cells() * map.cell_size_m() / speeds.on(map.class(next));
            let n = grid.index(next);
            if t_next <= deadline(next) && t_next < time[n] {
                time[n] = t_next;
                parent[n] = i as u32;
                heap.push(Smallest(t_next, n as u32));
            }
        }
    }
    if !time[goal_i].is_finite() {
        return Err(PlanError::Unreachable {
            component_cells: map.component_size(start, blocked),
        });
    }
    let mut cells = vec![goal];
    let mut i = goal_i;
    while parent[i] != u32::MAX {
        i = parent[i] as usize;
        cells.push(grid.cell_at(i));
    }
    cells.reverse();
    let times_s: Vec<f64> = cells.iter().map(|c| time[grid.index(*c)]).collect();
    let min_margin_s = cells
        .iter()
        .zip(&times_s)
        .map(|(c, t)| fire_arrival_s[*c] - t)
        .fold(f64::INFINITY, f64::min);
    Ok(TimedRoute {
        length_m: path_length_cells(&cells) * map.cell_size_m(),
        cells,
        times_s,
        min_margin_s,
        expanded,
    })
}
