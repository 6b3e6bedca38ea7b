//! Priority queues of the searches: [`Smallest`], a heap entry for the plain Dijkstra searches
//! (the time-aware planner, road routing in the scene generator), so that
//! `BinaryHeap<Smallest>` pops the smallest key first; and [`RadixHeap`], the monotone queue of
//! the A* planners, the landmark tables and the fire's arrival times.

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

/// A monotone priority queue over non-negative f64 keys (a radix heap). A* with a consistent
/// heuristic pops f in non-decreasing order, which is all a radix heap needs; non-negative
/// floats order like their bit patterns, so keys are compared as integers. Pushing is a
/// `leading_zeros` and a `Vec::push`; each entry moves down at most 64 buckets in its life,
/// which beats a binary heap's sifts through a large, cache-cold array.
#[derive(Debug)]
pub(crate) struct RadixHeap {
    /// Bucket `b > 0` holds keys whose highest bit differing from `last` is bit `b - 1`;
    /// bucket 0 holds keys equal to `last`.
    buckets: [Vec<(u64, u32)>; 65],
    last: u64,
    len: usize,
}

impl Default for RadixHeap {
    fn default() -> Self {
        Self {
            buckets: std::array::from_fn(|_| Vec::new()),
            last: 0,
            len: 0,
        }
    }
}

impl RadixHeap {
    pub(crate) fn clear(&mut self) {
        self.buckets.iter_mut().for_each(Vec::clear);
        self.last = 0;
        self.len = 0;
    }

    #[inline]
    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }

    /// `key` must not be below the last key popped.
    #[inline]
    pub(crate) fn push(&mut self, key: f64, node: u32) {
        let bits = key.to_bits();
        debug_assert!(bits >= self.last, "radix heap keys must be monotone");
        let b = self.bucket(bits);
        self.buckets[b].push((bits, node));
        self.len += 1;
    }

    /// The entry of smallest key, with its key.
    pub(crate) fn pop(&mut self) -> Option<(f64, u32)> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let b = (1..65).find(|&b| !self.buckets[b].is_empty())?;
            let moving = std::mem::take(&mut self.buckets[b]);
            self.last = moving.iter().map(|&(k, _)| k).min()?;
            for &(k, n) in &moving {
                let to = self.bucket(k);
                self.buckets[to].push((k, n));
            }
            // Hand the emptied vector back so its capacity is reused.
            let mut spare = moving;
            spare.clear();
            self.buckets[b] = spare;
        }
        let (k, n) = self.buckets[0].pop()?;
        self.len -= 1;
        Some((f64::from_bits(k), n))
    }
}
