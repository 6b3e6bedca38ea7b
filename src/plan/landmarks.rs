//! Landmark lower bounds (ALT: A*, landmarks, triangle inequality) for repeated plans on one map.
//!
//! For a few landmark cells L the exact costs d(L, v) and d(v, L) to and from every road cell are
//! computed once. By the triangle inequality, for any cell v and goal t,
//! d(v, t) ≥ d(L, t) − d(L, v) and d(v, t) ≥ d(v, L) − d(t, L); the largest of these and the
//! octile bound is an admissible, consistent heuristic that is far tighter than the octile
//! distance in mazes and around obstacles. Blocking cells (fire, smoke) only removes moves, which
//! can only raise true costs, so the bounds stay valid under any blocked mask: they are computed
//! once per map and cost model and reused by every re-plan.

use super::cost::CostModel;
use crate::queue::RadixHeap;
use crate::roads::{RoadGraph, RoadMap};

/// Number of landmarks. Each costs two full Dijkstra passes to build and 16 bytes a road cell.
pub const LANDMARKS: usize = 4;

/// Exact costs to and from each landmark, interleaved per road cell so one heuristic evaluation
/// reads one cache line: `[d(L0,v), …, d(L3,v), d(v,L0), …, d(v,L3)]`.
#[derive(Debug, Clone)]
pub struct Landmarks {
    pub(crate) map_id: u64,
    pub(crate) cost: CostModel,
    pub(crate) table: Vec<[f64; 2 * LANDMARKS]>,
    /// The landmark nodes, for reports.
    pub nodes: Vec<u32>,
}

impl Landmarks {
    /// Chooses landmarks far apart ("farthest first") and computes their cost tables.
    pub fn build(map: &RoadMap, cost: &CostModel) -> Self {
        let graph = map.graph();
        let n = graph.len();
        let mut table = vec![[f64::INFINITY; 2 * LANDMARKS]; n];
        let mut nodes = Vec::new();
        let mut dist = Vec::new();
        let mut heap = RadixHeap::default();
        // Distance of each cell to the nearest chosen landmark, for the farthest-first choice.
        let mut nearest = vec![f64::INFINITY; n];
        let mut next = 0u32;
        for l in 0..LANDMARKS.min(n) {
            dijkstra(graph, cost, next, false, &mut dist, &mut heap);
            if l == 0 {
                // The first pass only finds a far corner of the start's component.
                next = farthest(&dist).unwrap_or(0);
                dijkstra(graph, cost, next, false, &mut dist, &mut heap);
            }
            nodes.push(next);
            for (row, &d) in table.iter_mut().zip(&dist) {
                row[l] = d;
            }
            for (m, &d) in nearest.iter_mut().zip(&dist) {
                *m = m.min(d);
            }
            dijkstra(graph, cost, next, true, &mut dist, &mut heap);
            for (row, &d) in table.iter_mut().zip(&dist) {
                row[LANDMARKS + l] = d;
            }
            next = farthest(&nearest).unwrap_or(0);
        }
        Self {
            map_id: map.id(),
            cost: *cost,
            table,
            nodes,
        }
    }

    /// Whether these tables were built for this map and cost model.
    pub fn fits(&self, map: &RoadMap, cost: &CostModel) -> bool {
        self.map_id == map.id() && self.cost == *cost
    }

    /// The landmark part of the heuristic from cell `v` to a goal whose row is `goal`.
    #[inline]
    pub(crate) fn bound(row: &[f64; 2 * LANDMARKS], goal: &[f64; 2 * LANDMARKS]) -> f64 {
        let mut h = 0.0f64;
        for l in 0..LANDMARKS {
            // f64::max ignores NaN (∞ − ∞: neither cell reaches the landmark), so such terms drop.
            h = h.max(goal[l] - row[l]);
            h = h.max(row[LANDMARKS + l] - goal[LANDMARKS + l]);
        }
        h
    }
}

/// The finite entry of largest value.
fn farthest(dist: &[f64]) -> Option<u32> {
    dist.iter()
        .enumerate()
        .filter(|(_, d)| d.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i as u32)
}

/// Exact costs from `source` to every road cell (`reverse`: from every road cell to `source`),
/// with no cell blocked.
fn dijkstra(
    graph: &RoadGraph,
    cost: &CostModel,
    source: u32,
    reverse: bool,
    dist: &mut Vec<f64>,
    heap: &mut RadixHeap,
) {
    let info = graph.nodes();
    dist.clear();
    dist.resize(info.len(), f64::INFINITY);
    heap.clear();
    if info.is_empty() {
        return;
    }
    dist[source as usize] = 0.0;
    heap.push(0.0, source);
    while let Some((d, u)) = heap.pop() {
        let u_i = u as usize;
        if d > dist[u_i] {
            continue;
        }
        let here = info[u_i];
        let around = here.neighbours(u);
        let mut moves = u32::from(if cost.corner_cutting {
            here.moves_cutting
        } else {
            here.moves
        });
        while moves != 0 {
            let k = moves.trailing_zeros() as usize;
            moves &= moves - 1;
            let v = around[k] as usize;
            // Forward: entering v. Reverse: the move v → u enters u. Moves are symmetric.
            let class = if reverse {
                here.class as usize
            } else {
                here.neighbour_class(k)
            };
            let step = if k >= 4 {
                cost.diagonal[class]
            } else {
                cost.straight[class]
            };
            let nd = d + step;
            if nd < dist[v] {
                dist[v] = nd;
                heap.push(nd, v as u32);
            }
        }
    }
}
