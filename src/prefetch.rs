//! Asking the processor for memory before it is read: the one place the crate uses `unsafe`,
//! for the intrinsic alone.
//!
//! The fire's search reads records scattered over tens of megabytes, most of them out of the
//! few megabytes of cache a process gets on the machines here (beyond them a load takes some
//! 150–290 ns). It knows which cell it takes out next, so it asks for that cell's 7 × 7 window
//! of records while it works on this one (`fire/spread.rs`): side by side with the build
//! before (`benches/ab/run.sh`, four comparisons of 10–16 rounds), 0.92–0.97 of the time of the
//! 12 dry what-ifs, the most where the machine was slowest, with the same arrival times.

/// Asks for the cache lines holding `slice[start..start + len]` (those of it within the
/// slice; nothing on processors other than x86-64). It changes nothing the program sees.
#[inline(always)]
pub(crate) fn prefetch_run<T>(slice: &[T], start: usize, len: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(run) = slice.get(start..slice.len().min(start.saturating_add(len)))
        && !run.is_empty()
    {
        let first = run.as_ptr().cast::<u8>();
        let bytes = size_of_val(run);
        // The lines from the one holding the run's first byte to the one holding its last.
        let lines = ((first as usize & 63) + bytes - 1) / 64 + 1;
        let line = first.wrapping_sub(first as usize & 63);
        for k in 0..lines {
            prefetch_address(line.wrapping_add(64 * k));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (slice, start, len);
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn prefetch_address(address: *const u8) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    // SAFETY: a prefetch is a hint: it reads nothing the program sees, never faults (whatever
    // the address) and writes nothing; SSE, which it needs, is part of every x86-64 processor.
    unsafe { _mm_prefetch::<_MM_HINT_T0>(address.cast()) };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prefetching anywhere, in the slice, at its end or past it, changes nothing.
    #[test]
    fn prefetching_is_harmless_anywhere() {
        let v: Vec<u64> = (0..1000).collect();
        for i in [0, 1, 7, 8, 999, 1000, usize::MAX] {
            for len in [0, 1, 7, 64, usize::MAX] {
                prefetch_run(&v, i, len);
            }
        }
        prefetch_run::<u64>(&[], 0, 5);
        assert_eq!(v, (0..1000).collect::<Vec<u64>>());
    }
}
