//! The arrival-time search's state per cell ([`super::spread`]): one 32-byte record of time,
//! rate, class, anchor and queue stamp, and the key of a queued cell when its bucket's turn
//! comes.

use crate::fire::rate::{CellRate, SpreadField};
use crate::grid::BitGrid;

/// The search's state per cell in one 32-byte record (arrival time, rate, class and anchor
/// together: a move reads all of them for its far cell, so one cache line serves it), zeroed
/// by the allocator so that a short search touches only the pages it reaches. Word 0: the
/// arrival time's bits XOR those of infinity (0: not reached); 1: inverse rate | e·east;
/// 2: e·south | class; 3: anchor + 1 (0: the cell itself), the queue's stamp and the flag of
/// a spot fire's time (below).
pub(crate) struct Nodes {
    records: Vec<[u64; 4]>,
    /// A bit for each run of [`PAGE_RECORDS`] records, set where one was written, so that a
    /// later search clears only those runs instead of taking new zeroed pages (a page fault
    /// for each 128 cells it touches: some 3 000 in a dry update). Set where a record is first
    /// written, with its cell's rate: every other write comes after that one.
    written: Vec<u64>,
}

/// Records per bit of [`Nodes::written`]: 4 KiB of them, a memory page.
const PAGE_SHIFT: u32 = 7;
const PAGE_RECORDS: usize = 1 << PAGE_SHIFT;

const INF_BITS: u64 = 0x7ff0_0000_0000_0000;
/// Word 3: the anchor + 1 in its low 33 bits (cells are under 2³²), the queue's stamp above
/// (the bucket the cell was last queued in, [`crate::queue::BucketQueue::push`]), and the
/// flag of a cell whose time is a spot fire's on top.
const ANCHOR: u64 = (1 << 33) - 1;
const STAMP_SHIFT: u32 = 33;
const STAMP: u64 = ((1 << 30) - 1) << STAMP_SHIFT;
const SPOT_LIT: u64 = 1 << 63;

impl Nodes {
    pub(crate) fn new(n: usize) -> Self {
        Nodes {
            records: vec![[0; 4]; n],
            written: vec![0; n.div_ceil(PAGE_RECORDS).div_ceil(64)],
        }
    }

    pub(crate) fn heap_bytes(&self) -> usize {
        self.records.capacity() * size_of::<[u64; 4]>() + self.written.capacity() * size_of::<u64>()
    }

    /// These records, cleared, for `n` cells; new ones if they are for another size.
    pub(crate) fn cleared(mut self, n: usize) -> Self {
        if self.records.len() != n {
            return Nodes::new(n);
        }
        for (w, word) in self.written.iter_mut().enumerate() {
            while *word != 0 {
                let page = w * 64 + word.trailing_zeros() as usize;
                *word &= *word - 1;
                let start = page * PAGE_RECORDS;
                let end = (start + PAGE_RECORDS).min(n);
                if let Some(run) = self.records.get_mut(start..end) {
                    run.fill([0; 4]);
                }
            }
        }
        self
    }

    /// Asks for the records of the cells within `reach` of cell `i` (on a map `width` cells
    /// wide) ahead of their reads ([`crate::prefetch`]); rows off the map are left out.
    #[inline]
    pub(crate) fn prefetch_window(&self, i: usize, width: usize, reach: usize) {
        let (x, y) = (i % width, i / width);
        let (x0, y0) = (x.saturating_sub(reach), y.saturating_sub(reach));
        let len = (x + reach + 1).min(width) - x0;
        for row in y0..=y + reach {
            crate::prefetch::prefetch_run(&self.records, row * width + x0, len);
        }
    }

    #[inline]
    pub(crate) fn t(&self, i: usize) -> f64 {
        f64::from_bits(self.records[i][0] ^ INF_BITS)
    }

    #[inline]
    pub(crate) fn set_t(&mut self, i: usize, t: f64) {
        self.records[i][0] = t.to_bits() ^ INF_BITS;
    }

    #[inline]
    pub(crate) fn known_rate(&self, i: usize) -> Option<CellRate> {
        self.known_rate_of(self.records[i])
    }

    #[inline]
    pub(crate) fn known_rate_of(&self, [_, a, b, _]: [u64; 4]) -> Option<CellRate> {
        (a != 0).then(|| CellRate {
            inv_s_per_m: f32::from_bits(a as u32),
            e_east: f32::from_bits((a >> 32) as u32),
            e_south: f32::from_bits(b as u32),
            class: (b >> 32) as u32,
        })
    }

    #[inline]
    pub(crate) fn rate<F: SpreadField>(&mut self, field: &mut F, i: usize) -> CellRate {
        if let Some(r) = self.known_rate(i) {
            return r;
        }
        let r = field.rate(i);
        self.keep_rate(i, r);
        r
    }

    /// Keeps cell `i`'s rate (the field's answer, perhaps computed ahead of the search).
    #[inline]
    pub(crate) fn keep_rate(&mut self, i: usize, r: CellRate) {
        let node = &mut self.records[i];
        node[1] = u64::from(r.inv_s_per_m.to_bits()) | (u64::from(r.e_east.to_bits()) << 32);
        node[2] = u64::from(r.e_south.to_bits()) | (u64::from(r.class) << 32);
        let page = i >> PAGE_SHIFT;
        self.written[page >> 6] |= 1 << (page & 63);
    }

    /// Whether the record `node` holds its cell's rate.
    #[inline]
    pub(crate) fn rate_known(node: &[u64; 4]) -> bool {
        node[1] != 0
    }

    /// The rate and time of a record that holds its rate ([`Self::rate_known`]).
    #[inline]
    pub(crate) fn rate_and_time_known([t, a, b, _]: [u64; 4]) -> (CellRate, f64) {
        let rate = CellRate {
            inv_s_per_m: f32::from_bits(a as u32),
            e_east: f32::from_bits((a >> 32) as u32),
            e_south: f32::from_bits(b as u32),
            class: (b >> 32) as u32,
        };
        (rate, f64::from_bits(t ^ INF_BITS))
    }

    /// Every cell's record (row-major), for [`Self::rate_and_time_known`].
    #[inline]
    pub(crate) fn records(&self) -> &[[u64; 4]] {
        &self.records
    }

    /// Cell `i`'s record, for [`Self::rate_and_time_known`].
    #[inline]
    pub(crate) fn record(&self, i: usize) -> [u64; 4] {
        self.records[i]
    }

    /// A better time for cell `i`, with the cell where the fire entered its patch of one class
    /// on the way (`None`: the cell itself).
    #[inline]
    pub(crate) fn better(&mut self, i: usize, t: f64, anchor: Option<usize>) {
        let node = &mut self.records[i];
        node[0] = t.to_bits() ^ INF_BITS;
        node[3] = (node[3] & STAMP) | anchor.map_or(0, |a| a as u64 + 1);
    }

    /// Cell `i`'s class, once its rate is known.
    #[inline]
    pub(crate) fn class_of(&self, i: usize) -> u32 {
        (self.records[i][2] >> 32) as u32
    }

    /// The cell where the fire entered cell `i`'s patch of one class.
    #[inline]
    pub(crate) fn anchor(&self, i: usize) -> usize {
        match self.records[i][3] & ANCHOR {
            0 => i,
            a => a as usize - 1,
        }
    }

    /// The queue's stamp of cell `i` (0 before it is first queued).
    #[inline]
    pub(crate) fn stamp(&self, i: usize) -> u32 {
        ((self.records[i][3] & STAMP) >> STAMP_SHIFT) as u32
    }

    #[inline]
    pub(crate) fn set_stamp(&mut self, i: usize, stamp: u32) {
        let node = &mut self.records[i];
        node[3] = (node[3] & !STAMP) | (u64::from(stamp) << STAMP_SHIFT) & STAMP;
    }

    /// The cell's time is a spot fire's (no line from an anchor, until a move brings it sooner).
    #[inline]
    pub(crate) fn set_spot_lit(&mut self, i: usize) {
        let node = &mut self.records[i];
        node[3] = (node[3] & STAMP) | SPOT_LIT;
    }

    pub(crate) fn spot_lit(&self, i: usize) -> bool {
        self.records[i][3] & SPOT_LIT != 0
    }
}

/// The key of a queued cell when its bucket's turn comes (bucket `b`): its time from `t0`,
/// unless it is taken out or was last queued in another bucket. Each time given a cell is
/// queued, unless the cell is already queued in that time's bucket.
pub(crate) fn queued<'a>(
    nodes: &'a Nodes,
    done: &'a BitGrid,
    t0: f64,
) -> impl Fn(u32, u32) -> Option<f64> + 'a {
    move |i, b| {
        let i = i as usize;
        (!done.get_index(i) && nodes.stamp(i) == b).then(|| nodes.t(i) - t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asking for a window's records anywhere on the map, its corners and edges included, reads
    /// and changes nothing.
    #[test]
    fn prefetching_a_window_changes_nothing() {
        let (w, h) = (9usize, 5usize);
        let mut nodes = Nodes::new(w * h);
        nodes.set_t(7, 12.5);
        for i in 0..w * h {
            for reach in [1, 3, 8] {
                nodes.prefetch_window(i, w, reach);
            }
        }
        assert_eq!(nodes.t(7), 12.5);
        assert!(
            (0..w * h)
                .filter(|&i| i != 7)
                .all(|i| nodes.t(i).is_infinite())
        );
    }

    /// Cleared records read as new ones: every record written is zero again.
    #[test]
    fn cleared_records_are_all_zero() {
        let mut nodes = Nodes::new(64);
        let rate = CellRate {
            inv_s_per_m: 0.5,
            e_east: 0.1,
            e_south: -0.2,
            class: 3,
        };
        for i in [0, 5, 63, 5] {
            nodes.keep_rate(i, rate);
            nodes.set_t(i, 12.0);
            nodes.better(i, 10.0, Some(1));
            nodes.set_stamp(i, 9);
        }
        nodes.keep_rate(7, CellRate::BARE);
        nodes.set_spot_lit(7);
        let nodes = nodes.cleared(64);
        assert!(nodes.records.iter().all(|r| *r == [0; 4]));
        assert!(nodes.written.iter().all(|&w| w == 0));
        assert_eq!(
            nodes.cleared(32).records.len(),
            32,
            "another size: new records"
        );
        // Over several pages, the last one short: only the pages written are cleared.
        let n = 5 * PAGE_RECORDS + 17;
        let mut nodes = Nodes::new(n);
        for i in [3, 2 * PAGE_RECORDS + 9, n - 1] {
            nodes.keep_rate(i, rate);
            nodes.set_t(i, 1.0);
        }
        assert_eq!(nodes.written[0], 0b100101);
        let nodes = nodes.cleared(n);
        assert!(nodes.records.iter().all(|r| *r == [0; 4]));
    }
}
