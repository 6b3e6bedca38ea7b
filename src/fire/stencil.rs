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

/// What the first pass over a cell's moves reads of up to 64 moves, by move (index `k & 63`,
/// so that reading it needs no bounds check): index step, unit vector and half the length
/// (a move's time is its length times the mean of its two ends' slownesses).
pub(crate) struct MoveTable {
    /// Moves in the table.
    pub(crate) len: usize,
    pub(crate) step: [isize; 64],
    pub(crate) east: [f32; 64],
    pub(crate) south: [f32; 64],
    pub(crate) half_length_m: [f64; 64],
}

impl MoveTable {
    /// The table of `moves` (at most 64; the rest of it zero).
    pub(crate) fn of(moves: &[Move]) -> Self {
        let mut table = MoveTable {
            len: moves.len().min(64),
            step: [0; 64],
            east: [0.0; 64],
            south: [0.0; 64],
            half_length_m: [0.0; 64],
        };
        for (k, m) in moves.iter().take(64).enumerate() {
            table.step[k] = m.step;
            table.east[k] = m.east;
            table.south[k] = m.south;
            // Halving is exact: `half × (a + b)` is `length × ½ (a + b)` to the bit.
            table.half_length_m[k] = 0.5 * m.length_m;
        }
        table
    }
}

/// The 7 × 7 cells around a cell, a bit each, read off a [`BitGrid`] a row at a time: bit
/// `(dy + 3)·7 + dx + 3` is the cell at offset (dx, dy). Every stencil up to reach 3 fits it,
/// so a move's far cell and path are tested with one AND each; its size is fixed, so that
/// reading it and sorting moves on it are unrolled loops over fixed tables.
#[derive(Clone, Copy)]
pub(crate) struct Window;

impl Window {
    /// Cells from the centre to the window's edge: a window is read only this far inside a map.
    pub(crate) const REACH: usize = 3;
    const SIDE: usize = 2 * Self::REACH + 1;
    const ROW_MASK: u64 = (1 << Self::SIDE) - 1;

    pub(crate) fn of(stencil: Stencil) -> Option<Self> {
        (usize::from(stencil.reach.max(1)) <= Self::REACH && stencil.offsets().len() <= 64)
            .then_some(Window)
    }

    fn bit(dx: i32, dy: i32) -> u64 {
        let reach = Self::REACH as i32;
        1u64 << ((dy + reach) as usize * Self::SIDE + (dx + reach) as usize)
    }

    /// The bits of `grid` around (cx, cy), which must lie [`Self::REACH`] cells or more inside it.
    #[inline(always)]
    pub(crate) fn read(&self, grid: &WindowBits, cx: usize, cy: usize) -> u64 {
        let (x0, row_bytes) = (cx - Self::REACH, grid.row_bytes);
        let shift = x0 & 7;
        let mut at = (cy - Self::REACH) * row_bytes + (x0 >> 3);
        let mut out = 0u64;
        for row in 0..Self::SIDE {
            // The row's 7 bits lie in the two bytes from the one holding the first.
            let pair = match grid.bytes.get(at..at + 2) {
                Some(&[lo, hi]) => u64::from(u16::from_le_bytes([lo, hi])),
                _ => 0,
            };
            out |= (pair >> shift & Self::ROW_MASK) << (row * Self::SIDE);
            at += row_bytes;
        }
        out
    }
}

/// A bit per cell laid out for [`Window`] reads: each row starts on a byte, so that a row of a
/// window is one two-byte load and a shift. (On a row-major [`BitGrid`] each row of a window
/// cost a word index, a shift and perhaps a second word: a few hundred instructions a cell,
/// a tenth of the search.)
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct WindowBits {
    /// Row y's cell x is bit `x % 8` of byte `y · row_bytes + x / 8`; one byte more at the end,
    /// so that the last row's pair is whole.
    bytes: Vec<u8>,
    row_bytes: usize,
}

impl WindowBits {
    /// The bits of `grid`, laid out so.
    pub(crate) fn of(grid: &BitGrid) -> Self {
        let (w, h) = (grid.width() as usize, grid.height() as usize);
        let row_bytes = w.div_ceil(8);
        let mut bytes = vec![0u8; row_bytes * h + 1];
        for (y, row) in bytes.chunks_mut(row_bytes).take(h).enumerate() {
            for (b, byte) in row.iter_mut().enumerate() {
                let len = (w - 8 * b).min(8) as u32;
                *byte = grid.run(y * w + 8 * b, len) as u8;
            }
        }
        WindowBits { bytes, row_bytes }
    }

    pub(crate) fn heap_bytes(&self) -> usize {
        self.bytes.capacity()
    }

    /// Sets the bit of cell (x, y), which must lie on the grid.
    #[inline]
    pub(crate) fn set(&mut self, x: usize, y: usize) {
        if let Some(byte) = self.bytes.get_mut(y * self.row_bytes + (x >> 3)) {
            *byte |= 1 << (x & 7);
        }
    }
}

/// Which of a stencil's moves a pair of [`Window`] reads leaves open, found a row at a time
/// instead of move by move: per window row, the moves ending in it for each pattern of the
/// row's closed cells; per bit, the moves passing over that cell.
pub(crate) struct OpenMoves {
    /// Per window row, per pattern of its closed cells, the moves ending in it left open (bit
    /// `k`: move `k`).
    by_row: Box<[[u64; 1 << Window::SIDE]; Window::SIDE]>,
    /// Per window bit, the moves whose path crosses it.
    crossing: [u64; 64],
    /// Every bit some path crosses.
    crossed: u64,
    /// The farthest (in cells, either axis) a crossed cell lies from the centre.
    crossed_reach: u32,
}

impl OpenMoves {
    pub(crate) fn of(moves: &[Move]) -> Self {
        let side = Window::SIDE;
        let mut by_row = Box::new([[0u64; 1 << Window::SIDE]; Window::SIDE]);
        for (row, table) in by_row.iter_mut().enumerate() {
            for (closed, open) in table.iter_mut().enumerate() {
                *open = (moves.iter().enumerate())
                    .filter(|(_, m)| {
                        let bits = m.target_bit >> (row * side) & Window::ROW_MASK;
                        bits != 0 && bits & closed as u64 == 0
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
        let crossed_reach = (moves.iter())
            .flat_map(|m| passed_cells(m.dx, m.dy))
            .map(|(x, y)| x.unsigned_abs().max(y.unsigned_abs()))
            .max()
            .unwrap_or(0);
        Self {
            by_row,
            crossing,
            crossed,
            crossed_reach,
        }
    }

    /// How far from the centre a bare cell can block a move's path: a window with no bare cell
    /// this near opens the same moves as with no bare cell at all.
    pub(crate) fn crossed_reach(&self) -> u32 {
        self.crossed_reach
    }

    /// The moves (bit `k`: move `k`) whose far cell is not set in `closed` and whose path
    /// crosses no cell set in `bare` (windows read around one cell).
    #[inline]
    pub(crate) fn open(&self, closed: u64, bare: u64) -> u64 {
        let mut open = 0;
        for (row, table) in self.by_row.iter().enumerate() {
            open |= table[(closed >> (row * Window::SIDE) & Window::ROW_MASK) as usize];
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
                    target_bit: window.map_or(0, |_| Window::bit(dx, dy)),
                    over_bits: window.map_or(0, |_| {
                        over.iter()
                            .fold(0, |bits, &(ox, oy)| bits | Window::bit(ox, oy))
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
    use crate::grid::Cell;
    use crate::rng::{Rng as _, SimRng, seeded};

    /// The row tables open exactly the moves that testing each move's far cell and path on
    /// the windows opens, whatever the windows hold (few bare cells or many).
    #[test]
    fn open_moves_are_those_each_move_tested_alone_leaves() {
        let mut rng = seeded(11);
        for stencil in [Stencil::EIGHT, Stencil::SIXTEEN, Stencil::THIRTY_TWO] {
            let window = Window::of(stencil).expect("fits a word");
            let moves = Move::all(stencil, 100, 1.0, Some(window));
            let open_moves = OpenMoves::of(&moves);
            let cells = Window::SIDE * Window::SIDE;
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
                let r = open_moves.crossed_reach() as i32;
                let near = (0..cells).any(|b| {
                    let (dx, dy) = ((b % Window::SIDE) as i32, (b / Window::SIDE) as i32);
                    let reach = Window::REACH as i32;
                    bare >> b & 1 == 1 && (dx - reach).abs().max((dy - reach).abs()) <= r
                });
                if !near {
                    assert_eq!(
                        open_moves.open(closed, 0),
                        alone,
                        "{stencil:?} round {round}"
                    );
                }
            }
        }
    }

    /// A window read off [`WindowBits`] holds, bit by bit, the cells around its centre, on
    /// maps whose rows do not fill whole bytes, with cells set before and after laying out.
    #[test]
    fn windows_read_the_cells_around_their_centre() {
        let mut rng = seeded(5);
        for (w, h) in [(7u32, 7u32), (13, 9), (64, 8), (70, 11)] {
            let mut grid = BitGrid::new(w, h);
            for i in 0..(w * h) as usize {
                grid.set_index(i, rng.random_range(0..3) == 0);
            }
            let mut bits = WindowBits::of(&grid);
            for round in 0..2 {
                let r = Window::REACH;
                for cy in r..h as usize - r {
                    for cx in r..w as usize - r {
                        let mut want = 0u64;
                        for dy in -3i32..=3 {
                            for dx in -3i32..=3 {
                                let (x, y) = (cx as i32 + dx, cy as i32 + dy);
                                let set = grid.get(Cell::new(x as u32, y as u32));
                                want |= u64::from(set) * Window::bit(dx, dy);
                            }
                        }
                        assert_eq!(
                            Window.read(&bits, cx, cy),
                            want,
                            "{w}×{h} at ({cx}, {cy}), round {round}"
                        );
                    }
                }
                // Then some cells set on both.
                for _ in 0..20 {
                    let (x, y) = (rng.random_range(0..w), rng.random_range(0..h));
                    grid.set(Cell::new(x, y), true);
                    bits.set(x as usize, y as usize);
                }
            }
        }
    }
}
