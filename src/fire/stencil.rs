//! The moves of the fire's arrival-time search ([`super::spread`]): which offsets a cell
//! spreads to, and the cells a long move passes over.

use crate::grid::BitGrid;

/// Which moves fire may make from a cell: every primitive (dx, dy) with |dx|, |dy| ≤ `reach`.
/// Reach 1 is the 8 neighbours, 2 gives 16, 3 gives 32, 5 gives 80. The contour error against
/// the analytic ellipse grows with the largest angle between two moves (it is a polygon inscribed
/// in the ellipse) and with the fire's elongation: on flat FM 1 fuel under a 3 mph wind, with the
/// head 100 cells out, it is 15 cells with reach 1, 3.2 with reach 3 and 1.3 with reach 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stencil {
    pub reach: u8,
}

impl Default for Stencil {
    fn default() -> Self {
        Self::REACH_5
    }
}

impl Stencil {
    pub const EIGHT: Stencil = Stencil { reach: 1 };
    pub const SIXTEEN: Stencil = Stencil { reach: 2 };
    pub const THIRTY_TWO: Stencil = Stencil { reach: 3 };
    pub const REACH_5: Stencil = Stencil { reach: 5 };

    /// The moves, as (dx, dy).
    pub fn offsets(self) -> Vec<(i32, i32)> {
        let reach = i32::from(self.reach.max(1));
        let gcd = |mut a: i32, mut b: i32| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a.abs()
        };
        let mut out = Vec::new();
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                if (dx, dy) != (0, 0) && gcd(dx, dy) == 1 {
                    out.push((dx, dy));
                }
            }
        }
        out
    }
}

/// The cells strictly between (0,0) and (dx,dy) that a straight move passes over (the cells its
/// centre line enters, sampled finely).
pub(crate) fn passed_cells(dx: i32, dy: i32) -> Vec<(i32, i32)> {
    let steps = 8 * dx.abs().max(dy.abs());
    let mut out: Vec<(i32, i32)> = Vec::new();
    for s in 1..steps {
        let f = f64::from(s) / f64::from(steps);
        let c = (
            (f * f64::from(dx)).round() as i32,
            (f * f64::from(dy)).round() as i32,
        );
        if c != (0, 0) && c != (dx, dy) && !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// Heading of a grid move, radians clockwise from north, with y growing downwards (south).
pub fn heading_of(dx: i32, dy: i32) -> f64 {
    f64::from(dx).atan2(-f64::from(dy))
}

/// One stencil move as the search takes it: offset, index step, length, unit vector and the
/// cells it passes over (as index steps: they lie between the two ends, so inside the map).
pub(crate) struct Move {
    pub(crate) dx: i32,
    pub(crate) dy: i32,
    /// One of the 8 neighbours.
    pub(crate) neighbour: bool,
    pub(crate) step: isize,
    pub(crate) length_m: f64,
    pub(crate) east: f32,
    pub(crate) south: f32,
    pub(crate) over: Vec<isize>,
    /// In a [`Window`] around the cell: the far cell's bit, and those of the cells passed over.
    pub(crate) target_bit: u64,
    pub(crate) over_bits: u64,
}

/// The cells around a cell a stencil reaches, a bit each, read off a [`BitGrid`] a row at a
/// time: bit `(dy + reach)·side + dx + reach` is the cell at offset (dx, dy). Stencils up to
/// reach 3 fit a word (7 × 7 bits), so a move's path is tested with one AND.
#[derive(Clone, Copy)]
pub(crate) struct Window {
    reach: usize,
    side: usize,
}

impl Window {
    pub(crate) fn of(stencil: Stencil) -> Option<Self> {
        let reach = usize::from(stencil.reach.max(1));
        let side = 2 * reach + 1;
        (side * side <= 64 && stencil.offsets().len() <= 64).then_some(Window { reach, side })
    }

    fn bit(&self, dx: i32, dy: i32) -> u64 {
        let (x, y) = (
            dx as isize + self.reach as isize,
            dy as isize + self.reach as isize,
        );
        1u64 << (y as usize * self.side + x as usize)
    }

    /// The bits of `grid` around (cx, cy), which must lie `reach` cells or more inside it.
    #[inline(always)]
    pub(crate) fn read(&self, grid: &BitGrid, width: usize, cx: usize, cy: usize) -> u64 {
        let mut out = 0u64;
        let mut start = (cy - self.reach) * width + cx - self.reach;
        for row in 0..self.side {
            out |= grid.run(start, self.side as u32) << (row * self.side);
            start += width;
        }
        out
    }
}

/// Which of a stencil's moves a pair of [`Window`] reads leaves open, found a row at a time
/// instead of move by move: per window row, the moves ending in it for each pattern of the
/// row's closed cells; per bit, the moves passing over that cell.
pub(crate) struct OpenMoves {
    side: usize,
    /// `side` tables of `2^side` masks (bit `k`: move `k`).
    by_row: Vec<u64>,
    /// Per window bit, the moves whose path crosses it.
    crossing: [u64; 64],
    /// Every bit some path crosses.
    crossed: u64,
}

impl OpenMoves {
    pub(crate) fn of(window: Window, moves: &[Move]) -> Self {
        let side = window.side;
        let row_mask = (1u64 << side) - 1;
        let mut by_row = vec![0u64; side << side];
        for row in 0..side {
            for closed in 0..1u64 << side {
                by_row[row << side | closed as usize] = (moves.iter().enumerate())
                    .filter(|(_, m)| {
                        let bits = m.target_bit >> (row * side) & row_mask;
                        bits != 0 && bits & closed == 0
                    })
                    .fold(0, |open, (k, _)| open | 1 << k);
            }
        }
        let mut crossing = [0u64; 64];
        for (bit, c) in crossing.iter_mut().enumerate() {
            *c = (moves.iter().enumerate())
                .filter(|(_, m)| m.over_bits >> bit & 1 == 1)
                .fold(0, |on, (k, _)| on | 1 << k);
        }
        let crossed = moves.iter().fold(0, |all, m| all | m.over_bits);
        Self {
            side,
            by_row,
            crossing,
            crossed,
        }
    }

    /// The moves (bit `k`: move `k`) whose far cell is not set in `closed` and whose path
    /// crosses no cell set in `bare` (windows read around one cell).
    #[inline]
    pub(crate) fn open(&self, closed: u64, bare: u64) -> u64 {
        let row_mask = (1u64 << self.side) - 1;
        let mut open = 0;
        for row in 0..self.side {
            let bits = (closed >> (row * self.side) & row_mask) as usize;
            open |= self.by_row[row << self.side | bits];
        }
        // Bare cells are few (roads, rivers, rock): most windows hold none.
        let mut crossed = bare & self.crossed;
        while crossed != 0 {
            open &= !self.crossing[crossed.trailing_zeros() as usize];
            crossed &= crossed - 1;
        }
        open
    }
}

impl Move {
    /// The moves of `stencil` on a map `width` cells wide of `cell_size_m` cells, with their
    /// bits in `window` where there is one.
    pub(crate) fn all(
        stencil: Stencil,
        width: usize,
        cell_size_m: f64,
        window: Option<Window>,
    ) -> Vec<Move> {
        stencil
            .offsets()
            .into_iter()
            .map(|(dx, dy)| {
                let length = f64::from(dx).hypot(f64::from(dy));
                let over = passed_cells(dx, dy);
                Move {
                    dx,
                    dy,
                    neighbour: dx.abs() <= 1 && dy.abs() <= 1,
                    step: dy as isize * width as isize + dx as isize,
                    length_m: length * cell_size_m,
                    east: (f64::from(dx) / length) as f32,
                    south: (f64::from(dy) / length) as f32,
                    over: (over.iter())
                        .map(|&(ox, oy)| oy as isize * width as isize + ox as isize)
                        .collect(),
                    target_bit: window.map_or(0, |w| w.bit(dx, dy)),
                    over_bits: window.map_or(0, |w| {
                        over.iter().fold(0, |bits, &(ox, oy)| bits | w.bit(ox, oy))
                    }),
                }
            })
            .collect()
    }
}

/// The headings of a stencil's moves, in the order of [`Stencil::offsets`], radians clockwise
/// from north.
pub fn move_headings(stencil: Stencil) -> Vec<f64> {
    stencil
        .offsets()
        .into_iter()
        .map(|(dx, dy)| heading_of(dx, dy))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Rng as _, SimRng, seeded};

    /// The row tables open exactly the moves that testing each move's far cell and path on
    /// the windows opens, whatever the windows hold (few bare cells or many).
    #[test]
    fn open_moves_are_those_each_move_tested_alone_leaves() {
        let mut rng = seeded(11);
        for stencil in [Stencil::EIGHT, Stencil::SIXTEEN, Stencil::THIRTY_TWO] {
            let window = Window::of(stencil).expect("fits a word");
            let moves = Move::all(stencil, 100, 1.0, Some(window));
            let open_moves = OpenMoves::of(window, &moves);
            let cells = window.side * window.side;
            for round in 0..4000 {
                let bits = |rng: &mut SimRng, one_in: u32| {
                    (0..cells).fold(0u64, |w, b| {
                        w | u64::from(rng.random_range(0..one_in) == 0) << b
                    })
                };
                let bare = bits(&mut rng, [2, 8, 40, 1000][round % 4]);
                let closed = bare | bits(&mut rng, 2);
                let alone = moves.iter().enumerate().fold(0u64, |open, (k, m)| {
                    let free = closed & m.target_bit == 0 && bare & m.over_bits == 0;
                    open | u64::from(free) << k
                });
                assert_eq!(
                    open_moves.open(closed, bare),
                    alone,
                    "{stencil:?} round {round}"
                );
            }
        }
    }
}
