//! What a step costs: the cost models of the planners.

use super::request::PlanError;
use crate::grid::Cell;
use crate::roads::{RoadClass, RoadMap};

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
