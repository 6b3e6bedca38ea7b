//! A heap entry for the plain Dijkstra searches (fire arrival, the time-aware planner, road
//! routing in the scene generator): `BinaryHeap<Smallest>` pops the smallest key first.

use std::cmp::Ordering;

/// A key and a cell index, ordered so that the smallest key is the greatest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smallest(pub f64, pub u32);

impl Eq for Smallest {}

impl PartialOrd for Smallest {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Smallest {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0)
    }
}
