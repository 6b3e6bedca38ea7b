//! Priority queues of the searches: [`Smallest`], a heap entry for the plain Dijkstra searches
//! (the time-aware planner, road routing in the scene generator), so that
//! `BinaryHeap<Smallest>` pops the smallest key first; [`RadixHeap`], the monotone queue of
//! the A* planners and the landmark tables; and [`BucketQueue`], the fire's arrival times over
//! a known horizon.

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

/// The monotone queue of the fire's arrival-time search: keys (times from the search's start)
/// fall into fixed-width buckets over the horizon, so narrow that a cell's move (tens of
/// seconds) almost always lands in a later bucket than the one being taken out. A push is a
/// division and a `Vec::push`; a bucket is sorted once when its turn comes (about a hundred
/// entries on a large fire, in cache), and a pop takes the last of it. The rare key that falls in the current bucket (or below it:
/// such keys come out next) is put in its sorted place.
#[derive(Debug)]
pub(crate) struct BucketQueue {
    /// Key width of one bucket (infinite: one bucket, sorted as it fills).
    width: f64,
    /// The buckets after the current one.
    buckets: Vec<Vec<(u64, u32)>>,
    current: usize,
    /// The current bucket's entries, keys (as bits: they are not negative) descending.
    sorted: Vec<(u64, u32)>,
    /// Emptied buffers of buckets taken out, for buckets yet to fill (no regrowing each).
    spare: Vec<Vec<(u64, u32)>>,
}

impl BucketQueue {
    /// Buckets across a horizon.
    const BUCKETS: usize = 8192;

    /// A queue for keys in 0–`horizon` (larger keys share the last bucket).
    pub(crate) fn new(horizon: f64) -> Self {
        let width = if horizon.is_finite() && horizon > 0.0 {
            horizon / Self::BUCKETS as f64
        } else {
            f64::INFINITY
        };
        Self {
            width,
            buckets: std::iter::repeat_with(Vec::new)
                .take(Self::BUCKETS)
                .collect(),
            current: 0,
            sorted: Vec::new(),
            spare: Vec::new(),
        }
    }

    /// `key` must not be negative.
    #[inline]
    pub(crate) fn push(&mut self, key: f64, node: u32) {
        debug_assert!(key >= 0.0, "bucket queue keys must not be negative");
        // NaN goes to the first bucket, as `as` saturates.
        let b = ((key / self.width) as usize).min(Self::BUCKETS - 1);
        let bits = key.to_bits();
        if b <= self.current {
            let at = self.sorted.partition_point(|&(k, _)| k > bits);
            self.sorted.insert(at, (bits, node));
        } else {
            let bucket = &mut self.buckets[b];
            if bucket.capacity() == 0
                && let Some(buffer) = self.spare.pop()
            {
                *bucket = buffer;
            }
            bucket.push((bits, node));
        }
    }

    /// Moves on to the next bucket with entries, keeping of a bucket it moves into only the
    /// entries `live` keeps (given key and node); false when there is none. A search's queue
    /// holds an entry for every time it gave a cell, most of them bettered before their turn:
    /// dropped unsorted, they cost one test each instead of a place in the sort and a pop.
    fn advance(&mut self, live: &impl Fn(f64, u32) -> bool) -> bool {
        while self.sorted.is_empty() {
            if self.current + 1 >= Self::BUCKETS {
                return false;
            }
            self.current += 1;
            let next = std::mem::take(&mut self.buckets[self.current]);
            let emptied = std::mem::replace(&mut self.sorted, next);
            if emptied.capacity() > 0 {
                self.spare.push(emptied);
            }
            self.sorted.retain(|&(k, n)| live(f64::from_bits(k), n));
            self.sorted
                .sort_unstable_by_key(|&(k, _)| std::cmp::Reverse(k));
        }
        true
    }

    /// The entry of smallest key, with its key, among those `live` keeps (it is asked of an
    /// entry when its bucket's turn comes, not of those pushed into the bucket being taken
    /// out).
    pub(crate) fn pop(&mut self, live: &impl Fn(f64, u32) -> bool) -> Option<(f64, u32)> {
        if !self.advance(live) {
            return None;
        }
        self.sorted.pop().map(|(k, n)| (f64::from_bits(k), n))
    }

    /// The smallest key, leaving it in (`live` as for [`Self::pop`]).
    pub(crate) fn min_key(&mut self, live: &impl Fn(f64, u32) -> bool) -> Option<f64> {
        if !self.advance(live) {
            return None;
        }
        self.sorted.last().map(|&(k, _)| f64::from_bits(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: fn(f64, u32) -> bool = |_, _| true;

    /// Keys come out in order, whether they land in later buckets, in the current one, below
    /// it (they come out next) or past the horizon (in the last bucket).
    #[test]
    fn a_bucket_queue_gives_its_keys_in_order() {
        let mut q = BucketQueue::new(100.0);
        assert_eq!(q.pop(&ALL), None);
        for (k, key) in [50.0, 3.0, 99.99, 0.0, 3.0001, 250.0, 42.0]
            .into_iter()
            .enumerate()
        {
            q.push(key, k as u32);
        }
        assert_eq!(q.min_key(&ALL), Some(0.0));
        assert_eq!(q.pop(&ALL), Some((0.0, 3)));
        assert_eq!(q.pop(&ALL), Some((3.0, 1)));
        // Into the bucket being taken out, and below what came out last.
        q.push(3.00005, 10);
        q.push(1.0, 11);
        let rest: Vec<(f64, u32)> = std::iter::from_fn(|| q.pop(&ALL)).collect();
        assert_eq!(
            rest,
            vec![
                (1.0, 11),
                (3.00005, 10),
                (3.0001, 4),
                (42.0, 6),
                (50.0, 0),
                (99.99, 2),
                (250.0, 5)
            ]
        );
        assert_eq!(q.min_key(&ALL), None);
        // An unbounded horizon is one bucket.
        let mut one = BucketQueue::new(f64::INFINITY);
        for (k, key) in [5.0, 1e12, 2.0].into_iter().enumerate() {
            one.push(key, k as u32);
        }
        let keys: Vec<f64> = std::iter::from_fn(|| one.pop(&ALL))
            .map(|(k, _)| k)
            .collect();
        assert_eq!(keys, vec![2.0, 5.0, 1e12]);
    }

    /// Entries the test drops never come out, even the smallest, and the test is asked only of
    /// a bucket's entries when its turn comes: an entry pushed into the bucket being taken out
    /// comes out whatever the test says.
    #[test]
    fn dropped_entries_do_not_come_out() {
        let mut q = BucketQueue::new(100.0);
        for (node, key) in [(0, 5.0), (1, 1.0), (2, 60.0), (3, 60.5), (4, 90.0)] {
            q.push(key, node);
        }
        let odd = |_: f64, node: u32| node % 2 == 1;
        assert_eq!(q.min_key(&odd), Some(1.0));
        assert_eq!(q.pop(&odd), Some((1.0, 1)));
        q.push(1.0, 6);
        assert_eq!(
            q.pop(&odd),
            Some((1.0, 6)),
            "pushed into the current bucket"
        );
        assert_eq!(q.pop(&odd), Some((60.5, 3)));
        assert_eq!(q.pop(&odd), None);
    }
}
