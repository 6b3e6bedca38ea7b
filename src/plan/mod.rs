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
mod cost;
pub mod departure;
mod kind;
pub mod landmarks;
pub mod paper_compat;
mod planner;
mod request;
pub mod time_aware;

pub use astar::AStar;
pub use cost::{CostModel, DEFAULT_BAD_ROAD_COST};
pub use kind::PlannerKind;
pub use planner::Planner;
pub use request::{
    Endpoint, PlanError, Route, check_endpoint, check_request, count_corner_cuts, path_length_cells,
};
