//! The optimal A* over dense arrays.
//!
//! The search runs over the map's road graph (road cells only, see [`RoadGraph`]), with about 9
//! bytes of search state a road cell (exact g as f64, the parent step, a closed bit) in buffers
//! reused from plan to plan.
//!
//! The open list is a radix heap with lazy deletion (an entry for a closed cell is skipped),
//! plus a stack of cells at the current minimum f that skip the heap: no per-node allocation
//! and no hashing. With a consistent heuristic a closed cell's g is final. Among equal f the
//! stack is LIFO, so the deepest cell goes first, which expands fewer cells on open road. Offers
//! that merely tie a cell's g are dropped: on grids many paths tie, and each would cost an entry.

use super::cost::CostModel;
use super::landmarks::Landmarks;
use super::request::Found;
use crate::grid::{BitGrid, Cell, NEIGHBOURS_8};
use crate::queue::RadixHeap;
use crate::roads::{RoadGraph, RoadMap};

/// Reusable A* buffers. Per road cell: g (8 bytes), the direction of the parent step (1 byte)
/// and a closed bit, 9⅛ bytes in all, so a 512×512 map's state stays in a core's L2 cache.
#[derive(Debug, Default)]
pub struct AStar {
    /// Best g offered so far; infinity for cells not reached in this plan.
    g: Vec<f64>,
    /// Index into `NEIGHBOURS_8` of the step from the parent (valid where g is finite).
    parent_dir: Vec<u8>,
    closed: Vec<u64>,
    heap: RadixHeap,
    /// Offers whose f equals the smallest f on the open list: they are expanded next without a
    /// trip through the heap (on open road f stays constant along the best direction).
    ready: Vec<u32>,
}

impl AStar {
    /// Bytes of per-cell search state (g and parent direction; the closed bit adds ⅛).
    pub const BYTES_PER_CELL: usize = size_of::<f64>() + size_of::<u8>();

    /// Prepares the buffers for `nodes` road cells. Clearing g costs 8 bytes a road cell, far
    /// less than a search over them; the other buffers keep their capacity.
    fn begin(&mut self, nodes: usize) {
        self.g.clear();
        self.g.resize(nodes, f64::INFINITY);
        self.parent_dir.resize(nodes, 0);
        self.closed.clear();
        self.closed.resize(nodes.div_ceil(64), 0);
        self.heap.clear();
        self.ready.clear();
    }

    /// Minimum-cost path under `cost`, or `None` when the goal cannot be reached. The endpoints
    /// must already be checked as traversable cells of the map.
    pub(crate) fn search(
        &mut self,
        map: &RoadMap,
        blocked: Option<&BitGrid>,
        cost: &CostModel,
        landmarks: Option<&Landmarks>,
        start: Cell,
        goals: &[Cell],
    ) -> Option<Found> {
        let graph = map.graph();
        let info = graph.nodes();
        let start_n = graph.node_of_cell(map.classes().index(start) as u32)? as usize;
        // Several goals: one search towards the nearest, its heuristic the smallest of the
        // goals' (still consistent), done at the first goal closed.
        let goal_ns: Vec<usize> = goals
            .iter()
            .filter_map(|g| graph.node_of_cell(map.classes().index(*g) as u32))
            .map(|n| n as usize)
            .collect();
        if goal_ns.is_empty() {
            return None;
        }
        self.begin(graph.len());
        let cut = cost.corner_cutting;
        let w = map.width() as isize;
        // Row-major index offsets of the eight moves, for the blocked mask.
        let offsets: [isize; 8] = NEIGHBOURS_8.map(|s| s.dy as isize * w + s.dx as isize);

        // Heuristic weights: the cheapest straight and diagonal steps of any road class.
        let hs = cost.straight[1].min(cost.straight[2]);
        let hd = cost.diagonal[1].min(cost.diagonal[2]);
        let targets: Vec<(Cell, Option<&[f64; 2 * super::landmarks::LANDMARKS]>)> = goals
            .iter()
            .zip(&goal_ns)
            .map(|(g, &n)| (*g, landmarks.map(|l| &l.table[n])))
            .collect();
        let heuristic = |v: usize, x: u32, y: u32| -> f64 {
            let mut best = f64::INFINITY;
            for (goal, goal_row) in &targets {
                let dx = f64::from(x.abs_diff(goal.x));
                let dy = f64::from(y.abs_diff(goal.y));
                let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
                let octile = hs * hi + (hd - hs) * lo;
                let h = match (landmarks, goal_row) {
                    (Some(l), Some(row)) => octile.max(Landmarks::bound(&l.table[v], row)),
                    _ => octile,
                };
                best = best.min(h);
            }
            best
        };

        self.g[start_n] = 0.0;
        self.ready.push(start_n as u32);
        let mut f_min = heuristic(start_n, start.x, start.y);

        let mut expanded = 0usize;
        loop {
            let node = match self.ready.pop() {
                Some(node) => node,
                None => match self.heap.pop() {
                    Some((f, node)) => {
                        f_min = f;
                        node
                    }
                    None => break,
                },
            };
            let u = node as usize;
            let (word, bit) = (u >> 6, 1u64 << (u & 63));
            if self.closed[word] & bit != 0 {
                continue; // stale: this cell was closed by a cheaper entry already
            }
            self.closed[word] |= bit;
            let g = self.g[u];
            expanded += 1;
            if goal_ns.contains(&u) {
                return Some(Found {
                    cells: self.trace(graph, start_n, u),
                    cost: g,
                    expanded,
                });
            }
            let here = info[u];
            let around = here.neighbours(node);
            let mut moves = u32::from(if cut { here.moves_cutting } else { here.moves });
            if let Some(b) = blocked {
                let cell = here.cell as usize;
                moves = drop_blocked(moves, cut, |k| {
                    b.get_index(cell.wrapping_add_signed(offsets[k]))
                });
            }
            while moves != 0 {
                let k = moves.trailing_zeros() as usize;
                moves &= moves - 1;
                let v = around[k] as usize;
                if self.closed[v >> 6] & (1 << (v & 63)) != 0 {
                    continue;
                }
                let class = here.neighbour_class(k);
                let g_new = g + if k >= 4 {
                    cost.diagonal[class]
                } else {
                    cost.straight[class]
                };
                if g_new >= self.g[v] {
                    continue;
                }
                self.g[v] = g_new;
                self.parent_dir[v] = k as u8;
                let step = NEIGHBOURS_8[k];
                let f = g_new
                    + heuristic(
                        v,
                        here.x.wrapping_add_signed(step.dx),
                        here.y.wrapping_add_signed(step.dy),
                    );
                if f == f64::INFINITY {
                    continue; // a landmark proves the goal out of reach from v
                }
                // A consistent heuristic never lowers f below the current minimum, so an offer
                // at that minimum can be expanded next, bypassing the heap.
                if f <= f_min {
                    self.ready.push(v as u32);
                } else {
                    self.heap.push(f, v as u32);
                }
            }
        }
        None
    }

    /// Follows the parent directions from the goal back to the start.
    fn trace(&self, graph: &RoadGraph, start_n: usize, goal_n: usize) -> Vec<Cell> {
        // The move that undoes each of NEIGHBOURS_8 (W↔E, S↔N, and the diagonals pairwise).
        const OPPOSITE: [usize; 8] = [1, 0, 3, 2, 7, 6, 5, 4];
        let mut cells = Vec::new();
        let mut n = goal_n;
        loop {
            let node = graph.nodes()[n];
            cells.push(Cell::new(node.x, node.y));
            if n == start_n {
                break;
            }
            let dir = usize::from(self.parent_dir[n]);
            n = graph.nodes()[n].neighbour(n as u32, OPPOSITE[dir]) as usize;
        }
        cells.reverse();
        cells
    }
}

/// Removes from a move mask the moves into blocked cells and, without corner cutting, the
/// diagonals that pass a blocked straight neighbour. `is_blocked(k)` tests the target of move k
/// and is only asked about moves the mask holds (their cells exist).
#[inline]
pub(crate) fn drop_blocked(
    moves: u32,
    corner_cutting: bool,
    mut is_blocked: impl FnMut(usize) -> bool,
) -> u32 {
    let mut blocked_bits = 0u32;
    let mut m = moves;
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        if is_blocked(k) {
            blocked_bits |= 1 << k;
        }
    }
    if !corner_cutting {
        // A diagonal that exists without corner cutting has both sides on road, so the sides'
        // bits are in `moves` and were tested above. Sides of each diagonal (W=0, E=1, S=2, N=3):
        // 4 = W+S, 5 = W+N, 6 = E+S, 7 = E+N.
        const SIDES: [(u32, u32); 4] = [(0, 2), (0, 3), (1, 2), (1, 3)];
        for (d, (a, b)) in SIDES.into_iter().enumerate() {
            if blocked_bits & (1 << a | 1 << b) != 0 {
                blocked_bits |= 1 << (d + 4);
            }
        }
    }
    moves & !blocked_bits
}
