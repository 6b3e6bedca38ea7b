//! The two passes over a cell's moves that every cell taken out makes ([`super::arrival_into`]),
//! each a small function of its own: inlined into the search, whose loop holds many values, the
//! compiler kept the passes' own values on the stack and reloaded them at every move.

use crate::fire::nodes::Nodes;
use crate::fire::rate::CellRate;
use crate::fire::stencil::MoveTable;

/// The first pass: the record of each live move's far cell (bit k of `live`: move k, cell
/// `i + table.step[k]`) into `far[k]`, in a loop of loads alone so that they are all in flight
/// at once. The moves whose far cell's rate is not yet known.
#[inline(never)]
pub(super) fn read_far(
    records: &[[u64; 4]],
    i: usize,
    table: &MoveTable,
    live: u64,
    far: &mut [[u64; 4]; 64],
) -> u64 {
    let (mut rest, mut unknown) = (live, 0u64);
    while rest != 0 {
        let k = rest.trailing_zeros() as usize & 63;
        rest &= rest - 1;
        let record = records[(i as isize + table.step[k]) as usize];
        unknown |= u64::from(!Nodes::rate_known(&record)) << k;
        far[k] = record;
    }
    unknown
}

/// What the second pass finds of a cell's live moves.
pub(super) struct Times {
    /// Bit k: move k gives its far cell a time below the far cell's own and the horizon.
    pub better: u64,
    /// Bit k: move k's far cell is of class `class_a` (a line from the anchor may reach it).
    pub lines: u64,
}

/// The second pass: each live move's time into `t_news[k]`, from the cell of rate `ri` whose
/// fire spreads from `t_from`, with no branch on what it gives; every far record in `far` holds
/// its rate. A time is below `past_horizon_s` where it is within the horizon.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub(super) fn move_times(
    ri: &CellRate,
    table: &MoveTable,
    live: u64,
    far: &[[u64; 4]; 64],
    t_from: f64,
    class_a: u32,
    past_horizon_s: f64,
    t_news: &mut [f64; 64],
) -> Times {
    // This cell's slowness along every move of the table, in a loop of fixed length (it
    // vectorises; the table's unused moves are zero).
    let mut own = [0.0f32; 64];
    let fill = |own: &mut [f32], east: &[f32], south: &[f32]| {
        for ((s, &east), &south) in own.iter_mut().zip(east).zip(south) {
            *s = ri.slowness(east, south);
        }
    };
    if table.len <= 32 {
        fill(&mut own[..32], &table.east[..32], &table.south[..32]);
    } else {
        fill(&mut own, &table.east, &table.south);
    }
    let (mut better, mut lines) = (0u64, 0u64);
    let mut rest = live;
    while rest != 0 {
        let k = rest.trailing_zeros() as usize & 63;
        rest &= rest - 1;
        let (rj, t_j) = Nodes::rate_and_time_known(far[k]);
        let s_j = rj.slowness(table.east[k], table.south[k]);
        // Halving the length is exact: this is `length × ½ (s_i + s_j)` to the bit.
        let t_new = t_from + table.half_length_m[k] * (f64::from(own[k]) + f64::from(s_j));
        t_news[k] = t_new;
        lines |= u64::from(rj.class == class_a) << k;
        // Times are never NaN: the plain comparison, not `f64::min`'s NaN cases.
        let limit = if t_j < past_horizon_s {
            t_j
        } else {
            past_horizon_s
        };
        better |= u64::from(t_new < limit) << k;
    }
    Times { better, lines }
}
