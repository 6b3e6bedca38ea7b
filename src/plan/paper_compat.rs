//! `paper-compat`: the A* of the paper's published code (`find.py` in
//! Cuki-Chang/UAV-Path-Planning-based-on-Road-Extraction), reproduced quirks and all, so its
//! routes can be set beside the optimum on the same map. What it does, step by step:
//!
//! - Traversable: green (good) or white (bad) cells that are not blocked. **No corner-cutting
//!   check**: any traversable diagonal is taken.
//! - Per cell it stores f, g, h truncated toward zero (an int64 array in the original) and the
//!   parent; closed cells are never reopened.
//! - The open list keeps insertion order; the pick is the first entry of smallest f, replaced on
//!   equal f by one whose stored (truncated) h is smaller. The goal is tested when popped.
//! - Neighbours in the order W, E, S (+y), N, then (−1,+1), (−1,−1), (+1,+1), (+1,−1); the first
//!   four are "straight".
//! - The step cost comes from the class of the cell being **left**: white → +100 / +140,
//!   green → +1 / +1.4, added to the stored (truncated) g of the current cell (0 at the start).
//! - The colour test reuses the variable `g`: the current cell's green channel is overwritten by
//!   the first accepted neighbour's new g, and later neighbours of the same cell are tested with
//!   that number. With the canonical palette (green channel 255 on both road colours): on a white
//!   cell every later neighbour costs +1.4 unless the new g is ≥ 250; on a green cell later
//!   straight steps cost +1 only while the new g is > 220, else +1.4.
//! - Heuristic, by the class of the **neighbour**: `min(dx,dy)·d1 + |dx−dy|·d2` with
//!   (d1, d2) = (100, 140) on white and (1, 1.4) on green (inadmissible).
//! - A neighbour already open is updated only when its new f is smaller than its open f; its
//!   place in the open list is kept.

use super::request::Found;
use crate::grid::{BitGrid, Cell, NEIGHBOURS_8};
use crate::roads::{RoadClass, RoadMap};

#[derive(Clone, Copy, Debug, Default)]
struct Node {
    /// Stored g and h, truncated toward zero as the int64 array does; −1 until set.
    g: i64,
    h: i64,
    parent: u32,
    closed: bool,
    open: bool,
    stamp: u32,
}

/// Reusable buffers of the published algorithm.
#[derive(Debug, Default)]
pub struct PaperCompat {
    nodes: Vec<Node>,
    generation: u32,
    /// (f as the original keeps it: untruncated, cell index), in insertion order.
    open: Vec<(f64, u32)>,
}

/// The colour channels the original reads, for the canonical palette.
fn rgb(class: RoadClass) -> (f64, f64, f64) {
    match class {
        RoadClass::Good => (0.0, 255.0, 0.0),
        RoadClass::Bad => (255.0, 255.0, 255.0),
        RoadClass::Background => (0.0, 0.0, 0.0),
    }
}

fn heuristic(class: RoadClass, x: u32, y: u32, goal: Cell) -> f64 {
    let dx = f64::from(x.abs_diff(goal.x));
    let dy = f64::from(y.abs_diff(goal.y));
    let (d1, d2) = if class == RoadClass::Bad {
        (100.0, 140.0)
    } else {
        (1.0, 1.4)
    };
    dx.min(dy) * d1 + (dx - dy).abs() * d2
}

impl PaperCompat {
    fn begin(&mut self, cells: usize) {
        if self.nodes.len() != cells {
            self.nodes = vec![Node::default(); cells];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.nodes.iter_mut().for_each(|n| n.stamp = 0);
            self.generation = 1;
        }
        self.open.clear();
    }

    /// The node of a cell, reset lazily on first touch in this generation.
    fn node(&mut self, i: usize) -> &mut Node {
        let generation = self.generation;
        let n = &mut self.nodes[i];
        if n.stamp != generation {
            *n = Node {
                g: -1,
                h: -1,
                parent: u32::MAX,
                closed: false,
                open: false,
                stamp: generation,
            };
        }
        n
    }

    pub(crate) fn search(
        &mut self,
        map: &RoadMap,
        blocked: Option<&BitGrid>,
        start: Cell,
        goal: Cell,
    ) -> Option<Found> {
        let grid = map.classes();
        let w = map.width() as usize;
        self.begin(grid.len());
        let start_i = grid.index(start);
        let goal_i = grid.index(goal);
        self.node(start_i).open = true;
        self.open.push((0.0, start_i as u32));

        let mut expanded = 0;
        while !self.open.is_empty() {
            // The first entry of smallest f; on equal f, one with a smaller stored h.
            let mut pick = 0;
            for k in 1..self.open.len() {
                let (f, i) = self.open[k];
                let (pf, pi) = self.open[pick];
                if f < pf || (f == pf && self.node(i as usize).h < self.node(pi as usize).h) {
                    pick = k;
                }
            }
            let (_, current) = self.open.remove(pick);
            let ci = current as usize;
            {
                let n = self.node(ci);
                n.open = false;
                n.closed = true;
            }
            expanded += 1;
            if ci == goal_i {
                return Some(Found {
                    cells: self.trace(goal_i, start_i, w),
                    cost: 0.0, // re-scored by the caller with the paper's costs
                    expanded,
                });
            }
            let cell = grid.cell_at(ci);
            let (r, mut g_var, b) = rgb(grid[cell]);
            let is_white = |g_var: f64| r >= 250.0 && g_var >= 250.0 && b >= 250.0;
            let is_green = |g_var: f64| r < 10.0 && g_var > 220.0 && b < 10.0;
            let g_current = if ci == start_i {
                0.0
            } else {
                self.node(ci).g as f64
            };
            for (direction, step) in NEIGHBOURS_8.into_iter().enumerate() {
                let Some(next) = grid.neighbour(cell, step) else {
                    continue;
                };
                let ni = grid.index(next);
                if !map.is_traversable(next, blocked) || self.node(ni).closed {
                    continue;
                }
                let straight = direction <= 3;
                let step_cost = if straight && is_white(g_var) {
                    100.0
                } else if !straight && is_white(g_var) {
                    140.0
                } else if straight && is_green(g_var) {
                    1.0
                } else {
                    1.4
                };
                let g_new = g_current + step_cost;
                g_var = g_new; // the original overwrites its colour channel variable here
                let h = heuristic(grid[next], next.x, next.y, goal);
                let f = g_new + h;
                let node = self.node(ni);
                let position = if node.open {
                    self.open.iter().position(|&(_, i)| i as usize == ni)
                } else {
                    None
                };
                if let Some(k) = position
                    && f >= self.open[k].0
                {
                    continue;
                }
                let node = self.node(ni);
                node.g = g_new as i64; // truncation toward zero, as the int64 store does
                node.h = h as i64;
                node.parent = current;
                match position {
                    Some(k) => self.open[k].0 = f,
                    None => {
                        node.open = true;
                        self.open.push((f, ni as u32));
                    }
                }
            }
        }
        None
    }

    fn trace(&self, goal_i: usize, start_i: usize, w: usize) -> Vec<Cell> {
        let mut cells = vec![];
        let mut i = goal_i;
        loop {
            cells.push(Cell::new((i % w) as u32, (i / w) as u32));
            if i == start_i {
                break;
            }
            // Parents are closed before their children, so this chain ends at the start.
            i = self.nodes[i].parent as usize;
        }
        cells.reverse();
        cells
    }
}
