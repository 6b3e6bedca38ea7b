//! What every planner shares: the checks of a request, its errors, and the route it returns.

use std::fmt;

use serde::Serialize;

use super::kind::PlannerKind;
use crate::grid::{BitGrid, Cell, Step};
use crate::roads::RoadMap;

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
