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
/// seconds) almost always lands in a later bucket than the one being taken out. A later bucket
/// holds cells alone (4 bytes each): the key is the cell's time when the bucket's turn comes,
/// so a cell bettered within one bucket is queued once. Each cell carries a stamp, the bucket
/// it was last queued in (kept by the caller: [`Self::push`] takes and gives it), which tells
/// whether a cell in a bucket still belongs there. A bucket is sorted once when its turn comes
/// (a few dozen entries, in cache), and a pop takes the last of it. The rare key that falls in
/// the current bucket (or below it: such keys come out next) is put in its sorted place.
///
/// The buckets are grouped in blocks of [`Self::BLOCK`]. Only the current block's buckets
/// hold cells; a push beyond it goes to its block's list, with its bucket, and the list is
/// dealt into the buckets when the block's turn comes. On a dry fire most moves land hundreds
/// of seconds (thousands of buckets) ahead: pushing each straight into its bucket wrote to
/// thousands of buffers, each out of cache, while the block lists are a few dozen.
#[derive(Debug)]
pub(crate) struct BucketQueue {
    /// Buckets per unit of key, the inverse of a bucket's width (zero: one bucket, sorted as
    /// it fills). A product, not a quotient, at every push: any bucket of a key that grows with
    /// the key takes cells out in the same order (by bucket, then by key within it).
    per_key: f64,
    /// The current block's buckets after the current one, their cells: bucket `b` at
    /// `b % BLOCK`.
    buckets: Vec<Vec<u32>>,
    /// The later blocks' cells, each with its bucket.
    blocks: Vec<Vec<(u32, u32)>>,
    current: usize,
    /// The current bucket's entries, keys (as bits: they are not negative) descending, then
    /// cells descending.
    sorted: Vec<(u64, u32)>,
    /// Emptied buffers of buckets and of blocks taken out, for those yet to fill (no
    /// regrowing each).
    spare: Vec<Vec<u32>>,
    spare_blocks: Vec<Vec<(u32, u32)>>,
}

impl BucketQueue {
    /// Buckets across a horizon.
    const BUCKETS: usize = 32768;
    /// Buckets in a block (a power of two that divides [`Self::BUCKETS`]).
    const BLOCK: usize = 1024;

    /// A queue for keys in 0–`horizon` (larger keys share the last bucket).
    pub(crate) fn new(horizon: f64) -> Self {
        Self {
            per_key: Self::per_key(horizon),
            buckets: std::iter::repeat_with(Vec::new).take(Self::BLOCK).collect(),
            blocks: std::iter::repeat_with(Vec::new)
                .take(Self::BUCKETS / Self::BLOCK)
                .collect(),
            current: 0,
            sorted: Vec::new(),
            spare: Vec::new(),
            spare_blocks: Vec::new(),
        }
    }

    /// Bytes held on the heap: the buckets' and blocks' buffers and the spare ones.
    pub(crate) fn heap_bytes(&self) -> usize {
        let cells = |v: &Vec<u32>| v.capacity() * size_of::<u32>();
        let pairs = |v: &Vec<(u32, u32)>| v.capacity() * size_of::<(u32, u32)>();
        (self.buckets.capacity() + self.spare.capacity()) * size_of::<Vec<u32>>()
            + (self.blocks.capacity() + self.spare_blocks.capacity()) * size_of::<Vec<(u32, u32)>>()
            + self
                .buckets
                .iter()
                .chain(&self.spare)
                .map(cells)
                .sum::<usize>()
            + (self.blocks.iter().chain(&self.spare_blocks))
                .map(pairs)
                .sum::<usize>()
            + self.sorted.capacity() * size_of::<(u64, u32)>()
    }

    fn per_key(horizon: f64) -> f64 {
        if horizon.is_finite() && horizon > 0.0 {
            Self::BUCKETS as f64 / horizon
        } else {
            0.0
        }
    }

    /// This queue emptied, for keys in 0–`horizon`: its buffers are kept, so that a search
    /// after another does not grow each bucket's anew (some 40 000 regrowths a dry update).
    pub(crate) fn reset(&mut self, horizon: f64) {
        self.per_key = Self::per_key(horizon);
        self.current = 0;
        self.sorted.clear();
        for bucket in &mut self.buckets {
            if bucket.capacity() > 0 {
                bucket.clear();
                self.spare.push(std::mem::take(bucket));
            }
        }
        for block in &mut self.blocks {
            if block.capacity() > 0 {
                block.clear();
                self.spare_blocks.push(std::mem::take(block));
            }
        }
    }

    /// Queues `node` at `key` (not negative), which must be the time the node will hold when
    /// its bucket's turn comes unless it is bettered meanwhile. `stamp` is the node's stamp
    /// (0 at first); the one returned is its new stamp.
    #[inline]
    pub(crate) fn push(&mut self, key: f64, node: u32, stamp: u32) -> u32 {
        debug_assert!(key >= 0.0, "bucket queue keys must not be negative");
        // NaN goes to the first bucket, as `as` saturates.
        let b = ((key * self.per_key) as usize).min(Self::BUCKETS - 1);
        if b <= self.current {
            let bits = key.to_bits();
            let at = self.sorted.partition_point(|&e| e > (bits, node));
            self.sorted.insert(at, (bits, node));
            return stamp;
        }
        let new_stamp = b as u32;
        if stamp != new_stamp {
            if b / Self::BLOCK == self.current / Self::BLOCK {
                let bucket = &mut self.buckets[b % Self::BLOCK];
                if bucket.capacity() == 0
                    && let Some(buffer) = self.spare.pop()
                {
                    *bucket = buffer;
                }
                bucket.push(node);
            } else {
                let block = &mut self.blocks[b / Self::BLOCK];
                if block.capacity() == 0
                    && let Some(buffer) = self.spare_blocks.pop()
                {
                    *block = buffer;
                }
                block.push((node, new_stamp));
            }
        }
        new_stamp
    }

    /// Moves on to the next bucket with entries, keeping of a bucket it moves into the nodes
    /// `key_of` gives a key (given the node and the bucket: `None` where the node is taken out
    /// or was last queued in another bucket); false when there is none.
    fn advance(&mut self, key_of: &impl Fn(u32, u32) -> Option<f64>) -> bool {
        while self.sorted.is_empty() {
            if self.current + 1 >= Self::BUCKETS {
                return false;
            }
            self.current += 1;
            if self.current.is_multiple_of(Self::BLOCK) {
                self.deal(self.current / Self::BLOCK);
            }
            let mut next = std::mem::take(&mut self.buckets[self.current % Self::BLOCK]);
            let b = self.current as u32;
            self.sorted.extend(
                next.iter()
                    .filter_map(|&n| key_of(n, b).map(|k| (k.to_bits(), n))),
            );
            next.clear();
            if next.capacity() > 0 {
                self.spare.push(next);
            }
            self.sorted.sort_unstable_by(|a, b| b.cmp(a));
        }
        true
    }

    /// Deals block `k`'s cells into its buckets, its turn come.
    fn deal(&mut self, k: usize) {
        let Some(block) = self.blocks.get_mut(k) else {
            return;
        };
        let mut cells = std::mem::take(block);
        for &(node, b) in &cells {
            let bucket = &mut self.buckets[b as usize % Self::BLOCK];
            if bucket.capacity() == 0
                && let Some(buffer) = self.spare.pop()
            {
                *bucket = buffer;
            }
            bucket.push(node);
        }
        cells.clear();
        if cells.capacity() > 0 {
            self.spare_blocks.push(cells);
        }
    }

    /// The entry of smallest key, with its key (`key_of` as for [`Self::advance`]; it is asked
    /// of a bucket's nodes when its turn comes, not of those pushed into the bucket being
    /// taken out).
    pub(crate) fn pop(&mut self, key_of: &impl Fn(u32, u32) -> Option<f64>) -> Option<(f64, u32)> {
        if !self.advance(key_of) {
            return None;
        }
        self.sorted.pop().map(|(k, n)| (f64::from_bits(k), n))
    }

    /// The node to be taken out next as things stand (the current bucket's; none between
    /// buckets).
    #[inline]
    pub(crate) fn peek_node(&self) -> Option<u32> {
        self.sorted.last().map(|&(_, n)| n)
    }

    /// The smallest key, leaving it in (`key_of` as for [`Self::pop`]).
    pub(crate) fn min_key(&mut self, key_of: &impl Fn(u32, u32) -> Option<f64>) -> Option<f64> {
        if !self.advance(key_of) {
            return None;
        }
        self.sorted.last().map(|&(k, _)| f64::from_bits(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nodes' times, stamps and whether taken out, kept as a search keeps them.
    struct Nodes {
        t: Vec<f64>,
        stamp: Vec<u32>,
        done: Vec<bool>,
    }

    impl Nodes {
        fn new(n: usize) -> Self {
            Nodes {
                t: vec![f64::INFINITY; n],
                stamp: vec![0; n],
                done: vec![false; n],
            }
        }

        /// Gives `node` the time `key` and queues it.
        fn queue(&mut self, q: &mut BucketQueue, key: f64, node: u32) {
            let n = node as usize;
            self.t[n] = key;
            self.stamp[n] = q.push(key, node, self.stamp[n]);
        }

        fn key_of(&self) -> impl Fn(u32, u32) -> Option<f64> + '_ {
            |node, b| {
                let n = node as usize;
                (!self.done[n] && self.stamp[n] == b).then_some(self.t[n])
            }
        }

        fn pop(&mut self, q: &mut BucketQueue) -> Option<(f64, u32)> {
            let popped = q.pop(&self.key_of());
            if let Some((_, n)) = popped {
                self.done[n as usize] = true;
            }
            popped
        }
    }

    /// Within a bucket the node peeked at is the one taken out next; between buckets none is.
    #[test]
    fn a_bucket_queue_peeks_at_its_next_node() {
        let mut q = BucketQueue::new(100.0);
        let mut nodes = Nodes::new(8);
        assert_eq!(q.peek_node(), None);
        for (k, key) in [3.0002, 3.0, 3.0001, 60.0].into_iter().enumerate() {
            nodes.queue(&mut q, key, k as u32);
        }
        // Nothing is peeked at before the queue moves into the first bucket.
        assert_eq!(q.peek_node(), None);
        assert_eq!(nodes.pop(&mut q), Some((3.0, 1)));
        assert_eq!(q.peek_node(), Some(2));
        assert_eq!(nodes.pop(&mut q), Some((3.0001, 2)));
        assert_eq!(q.peek_node(), Some(0));
        assert_eq!(nodes.pop(&mut q), Some((3.0002, 0)));
        assert_eq!(q.peek_node(), None);
        assert_eq!(nodes.pop(&mut q), Some((60.0, 3)));
    }

    /// Keys come out in order, whether they land in later buckets, in the current one, below
    /// it (they come out next) or past the horizon (in the last bucket).
    #[test]
    fn a_bucket_queue_gives_its_keys_in_order() {
        let mut q = BucketQueue::new(100.0);
        let mut nodes = Nodes::new(12);
        assert_eq!(nodes.pop(&mut q), None);
        for (k, key) in [50.0, 3.0, 99.99, 0.0, 3.0001, 250.0, 42.0]
            .into_iter()
            .enumerate()
        {
            nodes.queue(&mut q, key, k as u32);
        }
        assert_eq!(q.min_key(&nodes.key_of()), Some(0.0));
        assert_eq!(nodes.pop(&mut q), Some((0.0, 3)));
        assert_eq!(nodes.pop(&mut q), Some((3.0, 1)));
        // Into the bucket being taken out, and below what came out last.
        nodes.queue(&mut q, 3.00005, 10);
        nodes.queue(&mut q, 1.0, 11);
        let rest: Vec<(f64, u32)> = std::iter::from_fn(|| nodes.pop(&mut q)).collect();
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
        assert_eq!(q.min_key(&nodes.key_of()), None);
        // An unbounded horizon is one bucket.
        let mut one = BucketQueue::new(f64::INFINITY);
        let mut nodes = Nodes::new(3);
        for (k, key) in [5.0, 1e12, 2.0].into_iter().enumerate() {
            nodes.queue(&mut one, key, k as u32);
        }
        let keys: Vec<f64> = std::iter::from_fn(|| nodes.pop(&mut one))
            .map(|(k, _)| k)
            .collect();
        assert_eq!(keys, vec![2.0, 5.0, 1e12]);
    }

    /// A node bettered comes out once, at its best key: queued again in an earlier bucket (its
    /// entry in the later one dropped), or queued once within one bucket (the key read when
    /// the bucket's turn comes); a node taken out meanwhile does not come out again, and equal
    /// keys come out in the order of their nodes.
    #[test]
    fn a_bettered_node_comes_out_once_at_its_best_key() {
        let mut q = BucketQueue::new(100.0);
        let mut nodes = Nodes::new(8);
        nodes.queue(&mut q, 90.0, 0);
        nodes.queue(&mut q, 60.0, 0); // an earlier bucket
        nodes.queue(&mut q, 60.5, 1);
        let stamp = nodes.stamp[1];
        nodes.queue(&mut q, 60.501, 1); // the same bucket: not queued twice
        nodes.t[1] = 60.5005; // bettered again in its bucket, without a push
        assert_eq!(nodes.stamp[1], stamp);
        let queued = q.buckets.iter().map(Vec::len).sum::<usize>()
            + q.blocks.iter().map(Vec::len).sum::<usize>();
        assert_eq!(queued, 3);
        nodes.queue(&mut q, 30.0, 5);
        nodes.queue(&mut q, 30.0, 2);
        nodes.queue(&mut q, 95.0, 3);
        nodes.done[3] = true; // taken out by other means
        let out: Vec<(f64, u32)> = std::iter::from_fn(|| nodes.pop(&mut q)).collect();
        assert_eq!(out, vec![(30.0, 2), (30.0, 5), (60.0, 0), (60.5005, 1)]);
    }
}
