//! [`Planner`] runs one of the planners ([`PlannerKind`]) with its search buffers.

use std::sync::Arc;
use std::time::Instant;

use super::astar::AStar;
use super::cost::CostModel;
use super::kind::PlannerKind;
use super::landmarks::Landmarks;
use super::paper_compat::PaperCompat;
use super::request::{PlanError, Route, check_request, count_corner_cuts, path_length_cells};
use crate::grid::{BitGrid, Cell};
use crate::roads::RoadMap;

/// A planner with its search buffers, which are reused from one plan to the next.
#[derive(Debug)]
pub struct Planner {
    kind: PlannerKind,
    cost: CostModel,
    astar: AStar,
    compat: PaperCompat,
    /// Shared: built once per map, read by every copy of the planner.
    landmarks: Option<Arc<Landmarks>>,
}

impl Clone for Planner {
    /// The same planner with empty search buffers: they are scratch, and grow on the copy's
    /// first plan (a snapshot of a World need not carry them).
    fn clone(&self) -> Self {
        Self {
            kind: self.kind,
            cost: self.cost,
            astar: AStar::default(),
            compat: PaperCompat::default(),
            landmarks: self.landmarks.clone(),
        }
    }
}

impl Planner {
    /// A planner of `kind`; `bad_road_cost` only affects `optimal`.
    pub fn new(kind: PlannerKind, bad_road_cost: f64) -> Result<Self, PlanError> {
        let cost = match kind {
            PlannerKind::Optimal
            | PlannerKind::TimeAware
            | PlannerKind::Robust
            | PlannerKind::Clairvoyant => CostModel::optimal(bad_road_cost),
            PlannerKind::Paper | PlannerKind::PaperCompat => CostModel::paper(),
        };
        Self::with_cost_model(kind, cost)
    }

    /// A planner with an explicit cost model (for `optimal` and `paper` the search uses it;
    /// for `paper-compat` it is only used to re-score the route).
    pub fn with_cost_model(kind: PlannerKind, cost: CostModel) -> Result<Self, PlanError> {
        cost.validate()?;
        Ok(Self {
            kind,
            cost,
            astar: AStar::default(),
            compat: PaperCompat::default(),
            landmarks: None,
        })
    }

    pub fn kind(&self) -> PlannerKind {
        self.kind
    }

    pub fn cost_model(&self) -> &CostModel {
        &self.cost
    }

    /// Precomputes landmark bounds for many plans on `map` (about two Dijkstra passes over the
    /// map per landmark); later plans on that map, under any blocked mask, use them to expand
    /// far fewer cells. Plans on other maps ignore them. `paper-compat` never uses them.
    pub fn prepare(&mut self, map: &RoadMap) -> std::time::Duration {
        let timer = Instant::now();
        if self.kind != PlannerKind::PaperCompat
            && !self
                .landmarks
                .as_ref()
                .is_some_and(|l| l.fits(map, &self.cost))
        {
            self.landmarks = Some(Arc::new(Landmarks::build(map, &self.cost)));
        }
        timer.elapsed()
    }

    /// Plans from `start` to `goal` on the road cells of `map` that `blocked` leaves open.
    pub fn plan(
        &mut self,
        map: &RoadMap,
        blocked: Option<&BitGrid>,
        start: Cell,
        goal: Cell,
    ) -> Result<Route, PlanError> {
        self.plan_to_any(map, blocked, start, &[goal])
    }

    /// Plans from `start` to whichever of `goals` is cheapest to reach: one search towards all
    /// of them (`paper-compat`, a reproduction of a one-goal program, searches each in turn).
    pub fn plan_to_any(
        &mut self,
        map: &RoadMap,
        blocked: Option<&BitGrid>,
        start: Cell,
        goals: &[Cell],
    ) -> Result<Route, PlanError> {
        if goals.is_empty() {
            return Err(PlanError::Unreachable {
                component_cells: map.component_size(start, blocked),
            });
        }
        for &goal in goals {
            check_request(map, blocked, start, goal)?;
        }
        let timer = Instant::now();
        let found = match self.kind {
            PlannerKind::Optimal
            | PlannerKind::Paper
            | PlannerKind::TimeAware
            | PlannerKind::Robust
            | PlannerKind::Clairvoyant => {
                let landmarks = self
                    .landmarks
                    .as_deref()
                    .filter(|l| l.fits(map, &self.cost));
                self.astar
                    .search(map, blocked, &self.cost, landmarks, start, goals)
            }
            PlannerKind::PaperCompat => {
                let mut best: Option<super::request::Found> = None;
                for &goal in goals {
                    if let Some(f) = self.compat.search(map, blocked, start, goal) {
                        let cost = self.cost.path_cost(map, &f.cells);
                        if best
                            .as_ref()
                            .is_none_or(|b| cost < self.cost.path_cost(map, &b.cells))
                        {
                            best = Some(f);
                        }
                    }
                }
                best
            }
        };
        let search_ms = timer.elapsed().as_secs_f64() * 1e3;
        let Some(found) = found else {
            return Err(PlanError::Unreachable {
                component_cells: map.component_size(start, blocked),
            });
        };
        let cost = match self.kind {
            PlannerKind::PaperCompat => self.cost.path_cost(map, &found.cells),
            _ => found.cost,
        };
        let length_cells = path_length_cells(&found.cells);
        Ok(Route {
            planner: self.kind,
            corner_cuts: count_corner_cuts(map, blocked, &found.cells),
            cost,
            length_cells,
            length_m: length_cells * map.cell_size_m(),
            expanded: found.expanded,
            search_ms,
            cells: found.cells,
        })
    }
}
