//! The condition of a road cell.

use serde::{Deserialize, Serialize};

/// The condition of the road in a cell, as the paper's masks colour it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum RoadClass {
    /// Not a road (black in the paper's masks): never traversable.
    #[default]
    Background = 0,
    /// Road in good condition (green): preferred.
    Good = 1,
    /// Road in bad condition (white): passable at a high cost.
    Bad = 2,
}

impl RoadClass {
    pub fn is_road(self) -> bool {
        self != RoadClass::Background
    }
}
