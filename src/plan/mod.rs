//! Route planning on a road map with an optional blocked mask (fire and smoke).
//!
//! Three planners share one request and one result type:
//! - `optimal`: entering a cell costs `base(class) × (1 straight | √2 diagonal)` with
//!   base(good) = 1 and base(bad) = `bad_road_cost`; no corner cutting; an A* whose octile
//!   heuristic is scaled by the cheapest base cost, so it is admissible and consistent and the
//!   cost it returns is the minimum (Dijkstra's).
//! - `paper`: the costs the paper prints (1 / 1.4 on good road, 100 / 140 on bad, the cost of the
//!   cell entered), the same optimal search.
//! - `paper-compat`: the authors' published A* (`find.py`), quirks and all; see
//!   [`paper_compat`]. Its route is re-scored with the paper's costs, so it can be set beside
//!   the optimum of the same moves.

mod astar;
pub mod landmarks;
pub mod paper_compat;
pub mod time_aware;

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use serde::Serialize;

use crate::grid::{BitGrid, Cell, Step};
use crate::roads::{RoadClass, RoadMap};

pub use astar::AStar;

/// Which planner to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    #[default]
    Optimal,
    Paper,
    PaperCompat,
    /// The fastest route that keeps a safety margin from the predicted fire
    /// ([`time_aware`]); it needs a fire prediction, which the simulation supplies. Through
    /// [`Planner::plan`], which has none, it plans as `optimal`.
    TimeAware,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Optimal,
        PlannerKind::Paper,
        PlannerKind::PaperCompat,
        PlannerKind::TimeAware,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Optimal => "optimal",
            PlannerKind::Paper => "paper",
            PlannerKind::PaperCompat => "paper-compat",
            PlannerKind::TimeAware => "time-aware",
        }
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlannerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown planner {s:?}; choose optimal, paper, paper-compat or time-aware")
            })
    }
}

/// The paper's ratio of bad-road to good-road cost.
pub const DEFAULT_BAD_ROAD_COST: f64 = 100.0;

/// What a step costs: the cost of entering a cell, by its class and by whether the step is
/// straight or diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostModel {
    /// Straight step into a cell, indexed by `RoadClass as usize`.
    pub straight: [f64; 3],
    /// Diagonal step into a cell, indexed by `RoadClass as usize`.
    pub diagonal: [f64; 3],
    /// Whether a diagonal may pass between two untraversable cells. Our planners forbid it;
    /// the published code allows it, and the optimum it is compared with must allow it too.
    pub corner_cutting: bool,
}

impl CostModel {
    /// `optimal`: base(good) = 1, base(bad) = `bad_road_cost`, × 1 or √2.
    pub fn optimal(bad_road_cost: f64) -> Self {
        let s2 = std::f64::consts::SQRT_2;
        Self {
            straight: [f64::INFINITY, 1.0, bad_road_cost],
            diagonal: [f64::INFINITY, s2, bad_road_cost * s2],
            corner_cutting: false,
        }
    }

    /// `paper`: 1 / 1.4 on good road, 100 / 140 on bad, as the paper prints them.
    pub fn paper() -> Self {
        Self {
            straight: [f64::INFINITY, 1.0, 100.0],
            diagonal: [f64::INFINITY, 1.4, 140.0],
            corner_cutting: false,
        }
    }

    /// Every road cell costs 1 straight and √2 diagonal: the Moving AI benchmarks' model.
    pub fn unit() -> Self {
        Self::optimal(1.0)
    }

    pub fn with_corner_cutting(mut self, allowed: bool) -> Self {
        self.corner_cutting = allowed;
        self
    }

    /// Cost of a step into a cell of `class`.
    #[inline]
    pub fn step_cost(&self, class: RoadClass, diagonal: bool) -> f64 {
        if diagonal {
            self.diagonal[class as usize]
        } else {
            self.straight[class as usize]
        }
    }

    /// Checks the model can drive an optimal A*: positive finite road costs with
    /// straight ≤ diagonal ≤ 2 × straight, so the scaled octile heuristic is consistent.
    pub fn validate(&self) -> Result<(), PlanError> {
        for class in [RoadClass::Good, RoadClass::Bad] {
            let s = self.straight[class as usize];
            let d = self.diagonal[class as usize];
            if !(s.is_finite() && d.is_finite() && s > 0.0 && s <= d && d <= 2.0 * s) {
                return Err(PlanError::BadCostModel(format!(
                    "{class:?} road: straight {s}, diagonal {d}; need 0 < straight ≤ diagonal ≤ 2·straight"
                )));
            }
        }
        Ok(())
    }

    /// The re-scored cost of a path under this model (the cost of each cell entered).
    pub fn path_cost(&self, map: &RoadMap, cells: &[Cell]) -> f64 {
        cells
            .windows(2)
            .map(|w| self.step_cost(map.class(w[1]), w[0].x != w[1].x && w[0].y != w[1].y))
            .sum()
    }
}

/// Which end of a request an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    Start,
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        })
    }
}

/// Why a plan failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(
        "{which} {cell} is outside the map ({width}×{height}; x must be < {width}, y < {height})"
    )]
    OutOfBounds {
        which: Endpoint,
        cell: Cell,
        width: u32,
        height: u32,
    },
    #[error("{which} {cell} is not on a traversable road ({reason}); {}", nearest_text(*.nearest))]
    OffRoad {
        which: Endpoint,
        cell: Cell,
        reason: &'static str,
        nearest: Option<(Cell, f64)>,
    },
    #[error("goal not reachable from start; start's road component has {component_cells} cells")]
    Unreachable { component_cells: usize },
    #[error("blocked mask is {mask_width}×{mask_height} but the map is {width}×{height}")]
    MaskSize {
        mask_width: u32,
        mask_height: u32,
        width: u32,
        height: u32,
    },
    #[error("invalid cost model: {0}")]
    BadCostModel(String),
}

fn nearest_text(nearest: Option<(Cell, f64)>) -> String {
    match nearest {
        Some((c, d)) => {
            format!("the nearest road cell is {c}, {d:.1} cells away: use it (`plan --snap` does)")
        }
        None => "the map has no traversable road cell".into(),
    }
}

/// A planned route.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Route {
    pub planner: PlannerKind,
    /// From start to goal, both included.
    pub cells: Vec<Cell>,
    /// The planner's cost (for `paper-compat`: its path re-scored with the paper's costs).
    pub cost: f64,
    /// Geometric length in cells: 1 per straight step, √2 per diagonal step.
    pub length_cells: f64,
    pub length_m: f64,
    /// Cells taken off the open list and expanded.
    pub expanded: usize,
    pub search_ms: f64,
    /// Diagonal steps that pass between two cells of which one is not traversable
    /// (only `paper-compat` makes them).
    pub corner_cuts: usize,
}

/// Geometric length of a path in cells.
pub fn path_length_cells(cells: &[Cell]) -> f64 {
    cells
        .windows(2)
        .map(|w| {
            Step {
                dx: w[1].x as i32 - w[0].x as i32,
                dy: w[1].y as i32 - w[0].y as i32,
            }
            .length_cells()
        })
        .sum()
}

/// Diagonal steps of a path that cut a corner of untraversable cells.
pub fn count_corner_cuts(map: &RoadMap, blocked: Option<&BitGrid>, cells: &[Cell]) -> usize {
    cells
        .windows(2)
        .filter(|w| {
            let (a, b) = (w[0], w[1]);
            a.x != b.x
                && a.y != b.y
                && !(map.is_traversable(Cell::new(b.x, a.y), blocked)
                    && map.is_traversable(Cell::new(a.x, b.y), blocked))
        })
        .count()
}

/// A planner with its search buffers, which are reused from one plan to the next.
#[derive(Debug)]
pub struct Planner {
    kind: PlannerKind,
    cost: CostModel,
    astar: AStar,
    compat: paper_compat::PaperCompat,
    landmarks: Option<landmarks::Landmarks>,
}

impl Planner {
    /// A planner of `kind`; `bad_road_cost` only affects `optimal`.
    pub fn new(kind: PlannerKind, bad_road_cost: f64) -> Result<Self, PlanError> {
        let cost = match kind {
            PlannerKind::Optimal | PlannerKind::TimeAware => CostModel::optimal(bad_road_cost),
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
            compat: paper_compat::PaperCompat::default(),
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
            self.landmarks = Some(landmarks::Landmarks::build(map, &self.cost));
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
        check_request(map, blocked, start, goal)?;
        let timer = Instant::now();
        let found = match self.kind {
            PlannerKind::Optimal | PlannerKind::Paper | PlannerKind::TimeAware => {
                let landmarks = self.landmarks.as_ref().filter(|l| l.fits(map, &self.cost));
                self.astar
                    .search(map, blocked, &self.cost, landmarks, start, goal)
            }
            PlannerKind::PaperCompat => self.compat.search(map, blocked, start, goal),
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

/// What a search returns before it is dressed as a [`Route`].
#[derive(Debug)]
pub(crate) struct Found {
    pub cells: Vec<Cell>,
    pub cost: f64,
    pub expanded: usize,
}

/// Validates the endpoints and the mask before a search.
pub fn check_request(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    start: Cell,
    goal: Cell,
) -> Result<(), PlanError> {
    if let Some(b) = blocked
        && (b.width() != map.width() || b.height() != map.height())
    {
        return Err(PlanError::MaskSize {
            mask_width: b.width(),
            mask_height: b.height(),
            width: map.width(),
            height: map.height(),
        });
    }
    check_endpoint(map, blocked, Endpoint::Start, start)?;
    check_endpoint(map, blocked, Endpoint::Goal, goal)
}

/// Checks that one endpoint is a traversable cell of the map.
pub fn check_endpoint(
    map: &RoadMap,
    blocked: Option<&BitGrid>,
    which: Endpoint,
    cell: Cell,
) -> Result<(), PlanError> {
    if !map.contains(cell) {
        return Err(PlanError::OutOfBounds {
            which,
            cell,
            width: map.width(),
            height: map.height(),
        });
    }
    if !map.is_traversable(cell, blocked) {
        let reason = if map.class(cell).is_road() {
            "the road there is blocked"
        } else {
            "it is background"
        };
        return Err(PlanError::OffRoad {
            which,
            cell,
            reason,
            nearest: map.nearest_traversable(cell, blocked),
        });
    }
    Ok(())
}
