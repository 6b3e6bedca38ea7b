//! The latest safe departure from every road cell: the latest time one can leave a cell and
//! still reach an exit passing every cell by its deadline (k-PERIL's trigger buffer, for every
//! origin at once).
//!
//! With `L(c)` the latest departure from `c`, `d(c)` its deadline and `τ(c→n)` the time to enter
//! a neighbour `n`: `L(exit) = d(exit)` and `L(c) = min(d(c), max_n L(n) − τ(c→n))`. One reverse
//! search from the exits settles the cells in decreasing `L` (a label never exceeds the one it
//! came from, so a settled label is final, as in Dijkstra).

use std::collections::BinaryHeap;

use super::request::{Endpoint, PlanError, check_endpoint};
use super::time_aware::Speeds;
use crate::grid::{BitGrid, Grid, NEIGHBOURS_8};
use crate::queue::Smallest;
use crate::roads::RoadMap;

/// Per cell, the latest time one can leave it and reach one of `exits` keeping every cell's
/// `deadline(i)` (row-major index; infinity where none); `-∞` where no departure is safe or the
/// cell is not road. Moves and step times are those of the time-aware planner.
pub fn latest_departure_s(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    speeds: Speeds,
    exits: &[crate::grid::Cell],
    deadline: impl Fn(usize) -> f64,
) -> Result<Grid<f64>, PlanError> {
    latest_departure_tree(map, blocked, speeds, exits, deadline).map(|(latest, _)| latest)
}

/// The index in [`NEIGHBOURS_8`] of each move's opposite.
const OPPOSITE: [u8; 8] = [1, 0, 3, 2, 7, 6, 5, 4];

/// No next move: an exit, or a cell from which no departure is safe.
pub const NO_NEXT: u8 = u8::MAX;

/// [`latest_departure_s`] with, per cell, the move that leaves it latest: the index into
/// [`NEIGHBOURS_8`] of the neighbour to go to ([`NO_NEXT`] at an exit or where none is safe).
/// Following the moves from a cell, left at or before its latest departure, reaches an exit
/// keeping every deadline (arriving earlier at a cell never breaks its deadline): the route that
/// keeps the most slack.
pub fn latest_departure_tree(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    speeds: Speeds,
    exits: &[crate::grid::Cell],
    deadline: impl Fn(usize) -> f64,
) -> Result<(Grid<f64>, Vec<u8>), PlanError> {
    for &e in exits {
        check_endpoint(map, blocked, Endpoint::Goal, e)?;
    }
    let grid = map.classes();
    let cs = map.cell_size_m();
    let traversable = |c| map.is_traversable(c, blocked);
    let mut latest = vec![f64::NEG_INFINITY; grid.len()];
    let mut next = vec![NO_NEXT; grid.len()];
    let mut done = vec![false; grid.len()];
    let mut heap = BinaryHeap::new();
    for &e in exits {
        let i = grid.index(e);
        latest[i] = deadline(i);
        // A max-heap on L through the min-heap entry: the key is −L.
        heap.push(Smallest(-latest[i], i as u32));
    }
    while let Some(Smallest(neg, i)) = heap.pop() {
        let i = i as usize;
        if done[i] || -neg < latest[i] {
            continue;
        }
        done[i] = true;
        let n_cell = grid.cell_at(i);
        let here = latest[i];
        if here == f64::NEG_INFINITY {
            continue;
        }
        for (k, step) in NEIGHBOURS_8.into_iter().enumerate() {
            // `c` steps into `n_cell` by the opposite move: the rule for diagonals is symmetric.
            let Some(c) = grid.neighbour(n_cell, step) else {
                continue;
            };
            if !traversable(c) || !crate::grid::diagonal_allowed(n_cell, step, traversable) {
                continue;
            }
            let j = grid.index(c);
            if done[j] {
                continue;
            }
            let tau = step.length_cells() * cs / speeds.on(map.class(n_cell));
            let cand = deadline(j).min(here - tau);
            if cand > latest[j] {
                latest[j] = cand;
                // `c` goes into `n_cell` by the opposite of `step`.
                next[j] = OPPOSITE[k];
                heap.push(Smallest(-cand, j as u32));
            }
        }
    }
    let latest = Grid::from_vec(map.width(), map.height(), latest)
        .unwrap_or_else(|| Grid::new(map.width(), map.height(), f64::NEG_INFINITY));
    Ok((latest, next))
}
