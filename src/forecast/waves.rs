//! How many forecast members run at once. Each holds a copy of the fire and makes its own
//! updates (for Rothermel, hundreds of bytes per cell at their peak), so one per core would pass
//! the memory budget on a machine of many cores. The members run in waves, as many at once as
//! the budget leaves room for once the World and the ensemble's times are counted: at least one
//! (the World's estimate counts one, [`crate::scenario`]'s check) and at most one per thread.

use rayon::prelude::*;

use super::member::run_member;
use super::params::ForecastParams;
use super::start::ForecastStart;
use crate::fire::model::MemoryPerCell;
use crate::rng::substream;

/// Members that fit at once in `budget_bytes` on a map of `cells` cells, with `members` in the
/// ensemble (their `u16` times held throughout) and `threads` to run them on.
pub(super) fn members_at_once(
    budget_bytes: u64,
    cells: u64,
    members: u32,
    memory: MemoryPerCell,
    threads: usize,
) -> usize {
    let held = cells.saturating_mul(memory.world.saturating_add(2 * u64::from(members)));
    let per_member = cells.saturating_mul(memory.member).max(1);
    let fit = usize::try_from(budget_bytes.saturating_sub(held) / per_member).unwrap_or(usize::MAX);
    fit.max(1)
        .min(threads.max(1))
        .min(usize::try_from(members.max(1)).unwrap_or(usize::MAX))
}

/// Every member's times, in order of member, run in waves that fit the budget.
pub(super) fn run_members(
    start: &ForecastStart<'_>,
    params: &ForecastParams,
    base_seed: u64,
) -> Vec<Vec<u16>> {
    let cells = u64::from(start.burn_time_s.width()) * u64::from(start.burn_time_s.height());
    let at_once = members_at_once(
        crate::limits::current().max_world_bytes,
        cells,
        params.members,
        start.fire.memory_per_cell(),
        rayon::current_num_threads(),
    );
    let all: Vec<u64> = (0..u64::from(params.members)).collect();
    let mut rows = Vec::with_capacity(all.len());
    for wave in all.chunks(at_once) {
        let done: Vec<Vec<u16>> = wave
            .par_iter()
            .map(|&k| run_member(start, params, substream(base_seed, k)))
            .collect();
        rows.extend(done);
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fire::paper::PAPER_MEMORY;
    use crate::fire::surface::ROTHERMEL_MEMORY;

    #[test]
    fn as_many_members_run_at_once_as_the_budget_leaves_room_for() {
        let budget = 2u64 << 30;
        let scene = 1024 * 1024;
        // The default scene under Rothermel: 2 GiB less the World (328 bytes a cell) and 32
        // members' times (64) leave room for five members' peaks (280 each).
        assert_eq!(members_at_once(budget, scene, 32, ROTHERMEL_MEMORY, 64), 5);
        // Never more than the threads, nor than the members.
        assert_eq!(members_at_once(budget, scene, 32, ROTHERMEL_MEMORY, 2), 2);
        assert_eq!(members_at_once(budget, scene, 3, PAPER_MEMORY, 64), 3);
        // The paper model's members are small: one per thread.
        assert_eq!(members_at_once(budget, scene, 32, PAPER_MEMORY, 16), 16);
        // A budget the World already fills still runs them, one at a time.
        assert_eq!(members_at_once(1 << 20, scene, 32, ROTHERMEL_MEMORY, 64), 1);
        assert_eq!(members_at_once(budget, 0, 32, ROTHERMEL_MEMORY, 8), 8);
    }
}
