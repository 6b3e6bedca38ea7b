//! What one arrival-time search leaves for the next on a map of the same size
//! ([`super::arrival_into`]).

use crate::fire::nodes::Nodes;
use crate::fire::stencil::WindowBits;
use crate::grid::BitGrid;
use crate::queue::BucketQueue;

/// The per-cell records one search leaves for the next on a map of the same size, cleared
/// where it wrote them: new ones cost a page fault for each page the search touches.
#[derive(Default)]
pub struct SearchScratch {
    pub(super) nodes: Option<Nodes>,
    /// The queue, its buckets' buffers grown by the last search.
    pub(super) queue: Option<BucketQueue>,
    /// The last search's bare cells, the cells near one, and the bare cells laid out for
    /// window reads: the same in every update of a run (they hang on the fuel alone), and a
    /// few milliseconds to find.
    pub(super) near_bare: Option<(BitGrid, u32, BitGrid, WindowBits)>,
}

/// A copy starts with records of its own (a forecast member's model is a copy).
impl Clone for SearchScratch {
    fn clone(&self) -> Self {
        SearchScratch::default()
    }
}

impl std::fmt::Debug for SearchScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SearchScratch")
    }
}

impl SearchScratch {
    pub fn heap_bytes(&self) -> usize {
        self.nodes.as_ref().map_or(0, Nodes::heap_bytes)
            + self.queue.as_ref().map_or(0, BucketQueue::heap_bytes)
            + (self.near_bare.as_ref()).map_or(0, |(b, _, n, w)| {
                b.heap_bytes() + n.heap_bytes() + w.heap_bytes()
            })
    }
}
