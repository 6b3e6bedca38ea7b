//! The one raster convention of the project: `x` is the column, `y` the row, (0,0) is the top
//! left cell, and cells are stored row-major (`index = y * width + x`).

use std::fmt;

use serde::{Deserialize, Serialize};

/// A cell of a raster: `x` is the column, `y` the row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    pub x: u32,
    pub y: u32,
}

impl Cell {
    pub const fn new(x: u32, y: u32) -> Self {
        Self { x, y }
    }

    /// Euclidean distance in cells.
    pub fn distance(self, other: Cell) -> f64 {
        let dx = f64::from(self.x) - f64::from(other.x);
        let dy = f64::from(self.y) - f64::from(other.y);
        dx.hypot(dy)
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// One of the eight moves between neighbouring cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub dx: i32,
    pub dy: i32,
}

impl Step {
    pub const fn is_diagonal(self) -> bool {
        self.dx != 0 && self.dy != 0
    }

    /// Geometric length of the step in cells (1 or √2).
    pub fn length_cells(self) -> f64 {
        if self.is_diagonal() {
            std::f64::consts::SQRT_2
        } else {
            1.0
        }
    }
}

/// The eight neighbours, the four straight moves first (W, E, S, N), then the diagonals.
pub const NEIGHBOURS_8: [Step; 8] = [
    Step { dx: -1, dy: 0 },
    Step { dx: 1, dy: 0 },
    Step { dx: 0, dy: 1 },
    Step { dx: 0, dy: -1 },
    Step { dx: -1, dy: 1 },
    Step { dx: -1, dy: -1 },
    Step { dx: 1, dy: 1 },
    Step { dx: 1, dy: -1 },
];

/// The no-corner-cutting rule: a diagonal step from `from` along `step` is allowed only when
/// both orthogonal neighbours it passes between are passable (a person cannot squeeze between
/// two burning cells). Straight steps are always allowed by this rule.
pub fn diagonal_allowed(from: Cell, step: Step, mut passable: impl FnMut(Cell) -> bool) -> bool {
    if !step.is_diagonal() {
        return true;
    }
    // Both cells exist whenever the diagonal target exists, so the casts cannot wrap.
    let side_x = Cell::new(from.x.wrapping_add_signed(step.dx), from.y);
    let side_y = Cell::new(from.x, from.y.wrapping_add_signed(step.dy));
    passable(side_x) && passable(side_y)
}

/// A dense raster of `T`.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid<T> {
    width: u32,
    height: u32,
    cells: Vec<T>,
}

impl<T: Clone> Grid<T> {
    /// A `width × height` grid filled with `value`.
    pub fn new(width: u32, height: u32, value: T) -> Self {
        Self {
            width,
            height,
            cells: vec![value; width as usize * height as usize],
        }
    }
}

impl<T> Grid<T> {
    /// Wraps row-major `cells`; `None` when their number is not `width × height`.
    pub fn from_vec(width: u32, height: u32, cells: Vec<T>) -> Option<Self> {
        (cells.len() == width as usize * height as usize).then_some(Self {
            width,
            height,
            cells,
        })
    }

    /// The grid of `f(value)` for every cell.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> Grid<U> {
        Grid {
            width: self.width,
            height: self.height,
            cells: self.cells.iter().map(f).collect(),
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Whether signed coordinates fall inside the grid.
    pub fn contains_xy(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && x < i64::from(self.width) && y < i64::from(self.height)
    }

    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Row-major index of a cell that is inside the grid.
    #[inline]
    pub fn index(&self, cell: Cell) -> usize {
        cell.y as usize * self.width as usize + cell.x as usize
    }

    #[inline]
    pub fn cell_at(&self, index: usize) -> Cell {
        let w = self.width as usize;
        Cell::new((index % w) as u32, (index / w) as u32)
    }

    pub fn get(&self, cell: Cell) -> Option<&T> {
        self.contains(cell).then(|| &self.cells[self.index(cell)])
    }

    pub fn get_mut(&mut self, cell: Cell) -> Option<&mut T> {
        if self.contains(cell) {
            let i = self.index(cell);
            Some(&mut self.cells[i])
        } else {
            None
        }
    }

    /// Bytes its cells take on the heap.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.cells.as_slice())
    }

    pub fn as_slice(&self) -> &[T] {
        &self.cells
    }

    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.cells
    }

    /// The neighbour of `cell` along `step`, if it is inside the grid.
    #[inline]
    pub fn neighbour(&self, cell: Cell, step: Step) -> Option<Cell> {
        let x = i64::from(cell.x) + i64::from(step.dx);
        let y = i64::from(cell.y) + i64::from(step.dy);
        self.contains_xy(x, y)
            .then(|| Cell::new(x as u32, y as u32))
    }

    /// Every cell with its value, row by row.
    pub fn iter_cells(&self) -> impl Iterator<Item = (Cell, &T)> {
        self.cells
            .iter()
            .enumerate()
            .map(|(i, v)| (self.cell_at(i), v))
    }
}

impl<T> std::ops::Index<Cell> for Grid<T> {
    type Output = T;
    fn index(&self, cell: Cell) -> &T {
        &self.cells[Grid::index(self, cell)]
    }
}

impl<T> std::ops::IndexMut<Cell> for Grid<T> {
    fn index_mut(&mut self, cell: Cell) -> &mut T {
        let i = Grid::index(self, cell);
        &mut self.cells[i]
    }
}

/// A raster of booleans packed 64 to a word, for masks such as "blocked by fire or smoke".
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BitGrid {
    width: u32,
    height: u32,
    words: Vec<u64>,
}

impl BitGrid {
    /// Bytes its words take on the heap.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.words.as_slice())
    }

    /// An all-clear mask.
    pub fn new(width: u32, height: u32) -> Self {
        let bits = width as usize * height as usize;
        Self {
            width,
            height,
            words: vec![0; bits.div_ceil(64)],
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    #[inline]
    pub fn get_index(&self, index: usize) -> bool {
        self.words[index >> 6] >> (index & 63) & 1 == 1
    }

    #[inline]
    pub fn set_index(&mut self, index: usize, value: bool) {
        let word = &mut self.words[index >> 6];
        let bit = 1u64 << (index & 63);
        if value {
            *word |= bit;
        } else {
            *word &= !bit;
        }
    }

    /// The bit of a cell; cells outside the grid read as clear.
    pub fn get(&self, cell: Cell) -> bool {
        cell.x < self.width
            && cell.y < self.height
            && self.get_index(cell.y as usize * self.width as usize + cell.x as usize)
    }

    /// Sets the bit of a cell; cells outside the grid are ignored.
    pub fn set(&mut self, cell: Cell, value: bool) {
        if cell.x < self.width && cell.y < self.height {
            self.set_index(
                cell.y as usize * self.width as usize + cell.x as usize,
                value,
            );
        }
    }

    /// The 64 bits of cells `64·i … 64·i + 63` (bit k is cell 64·i + k).
    #[inline]
    pub fn word(&self, i: usize) -> u64 {
        self.words.get(i).copied().unwrap_or(0)
    }

    /// The `len` (1–57) bits from row-major index `start` on, bit k being cell `start + k`;
    /// bits past the grid read as clear.
    #[inline]
    pub fn run(&self, start: usize, len: u32) -> u64 {
        debug_assert!((1..=57).contains(&len));
        let (i, shift) = (start >> 6, (start & 63) as u32);
        let mut bits = self.word(i) >> shift;
        // Any bits beyond the first word start the next one.
        if shift + len > 64 {
            bits |= self.word(i + 1) << (64 - shift);
        }
        bits & ((1u64 << len) - 1)
    }

    /// Every cell within `r` cells (Chebyshev distance, `r` < 64) of a set one set, and at the
    /// ends of rows perhaps a few more: the bits are spread along the row-major stream, so
    /// spreading past a row's end spills onto the next row's start. For a test that only needs
    /// "no set cell nearby" where this is clear.
    pub fn spread_at_least(&self, r: u32) -> BitGrid {
        let r = i64::from(r.min(63));
        let width = i64::from(self.width);
        // The 64 bits from stream position `p` on (clear outside the grid's words).
        let bits_at = |words: &[u64], p: i64| -> u64 {
            let (i, shift) = (p.div_euclid(64), p.rem_euclid(64) as u32);
            let word = |i: i64| usize::try_from(i).ok().and_then(|i| words.get(i)).copied();
            let lo = word(i).unwrap_or(0) >> shift;
            let hi = match shift {
                0 => 0,
                s => word(i + 1).unwrap_or(0) << (64 - s),
            };
            lo | hi
        };
        let spread = |words: &[u64], step: i64| -> Vec<u64> {
            (0..words.len() as i64)
                .map(|i| (-r..=r).fold(0, |w, d| w | bits_at(words, 64 * i + d * step)))
                .collect()
        };
        let along = spread(&self.words, 1);
        let mut words = spread(&along, width);
        let bits = self.width as usize * self.height as usize;
        if let Some(last) = words.last_mut()
            && !bits.is_multiple_of(64)
        {
            *last &= (1u64 << (bits % 64)) - 1;
        }
        BitGrid {
            width: self.width,
            height: self.height,
            words,
        }
    }

    pub fn clear(&mut self) {
        self.words.fill(0);
    }

    /// Sets this mask to `a ∪ b` (all three the same size; a mismatch leaves it unchanged).
    pub fn set_union(&mut self, a: &BitGrid, b: &BitGrid) {
        if a.words.len() != self.words.len() || b.words.len() != self.words.len() {
            return;
        }
        for ((out, x), y) in self.words.iter_mut().zip(&a.words).zip(&b.words) {
            *out = x | y;
        }
    }

    /// The indices of the set bits, ascending.
    pub fn ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(i, &w)| {
            let mut rest = w;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let bit = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    i * 64 + bit
                })
            })
        })
    }

    /// Number of set bits.
    pub fn count_ones(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreading_covers_every_cell_near_a_set_one_and_no_other_inside_the_rows() {
        let (w, h) = (70u32, 9u32);
        let mut grid = BitGrid::new(w, h);
        for (x, y) in [(0, 0), (69, 3), (35, 4), (63, 8), (64, 8), (10, 6)] {
            grid.set(Cell::new(x, y), true);
        }
        for r in [0, 1, 2] {
            let spread = grid.spread_at_least(r);
            for y in 0..h {
                for x in 0..w {
                    let near = grid.ones().any(|i| {
                        let (sx, sy) = ((i as u32 % w) as i64, (i as u32 / w) as i64);
                        (sx - i64::from(x)).abs().max((sy - i64::from(y)).abs()) <= i64::from(r)
                    });
                    let got = spread.get(Cell::new(x, y));
                    assert!(got || !near, "({x}, {y}) is within {r} of a set cell");
                    if x >= r && x + r < w {
                        assert_eq!(got, near, "({x}, {y}) at {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_bit_grid_lists_its_set_bits_in_order() {
        let mut bits = BitGrid::new(70, 3);
        for i in [209, 0, 63, 64, 130] {
            bits.set_index(i, true);
        }
        assert_eq!(bits.ones().collect::<Vec<_>>(), vec![0, 63, 64, 130, 209]);
        assert_eq!(BitGrid::new(5, 5).ones().count(), 0);
        // Runs read across words, and past the grid as clear.
        assert_eq!(bits.run(60, 7), 0b11000);
        assert_eq!(bits.run(128, 3), 0b100);
        assert_eq!(bits.run(205, 7), 0b10000);
        assert_eq!(bits.run(0, 1), 1);
    }

    #[test]
    fn index_is_row_major_with_x_as_column() {
        let g = Grid::from_vec(3, 2, vec![0, 1, 2, 3, 4, 5]).expect("sizes match");
        assert_eq!(g[Cell::new(2, 0)], 2);
        assert_eq!(g[Cell::new(0, 1)], 3);
        assert_eq!(g.cell_at(5), Cell::new(2, 1));
        assert!(g.get(Cell::new(3, 0)).is_none());
        assert!(Grid::from_vec(3, 2, vec![0; 5]).is_none());
    }

    #[test]
    fn bitgrid_sets_and_counts() {
        let mut b = BitGrid::new(70, 3);
        b.set(Cell::new(69, 2), true);
        b.set(Cell::new(0, 1), true);
        b.set(Cell::new(70, 0), true); // outside: ignored
        assert!(b.get(Cell::new(69, 2)));
        assert!(!b.get(Cell::new(68, 2)));
        assert_eq!(b.count_ones(), 2);
        b.set(Cell::new(0, 1), false);
        assert_eq!(b.count_ones(), 1);
    }

    #[test]
    fn corner_cutting_needs_both_sides() {
        let open = |c: Cell| c != Cell::new(2, 1);
        // From (1,1) to (2,2): passes (2,1), which is closed.
        assert!(!diagonal_allowed(
            Cell::new(1, 1),
            Step { dx: 1, dy: 1 },
            open
        ));
        assert!(diagonal_allowed(
            Cell::new(1, 1),
            Step { dx: -1, dy: 1 },
            open
        ));
        assert!(diagonal_allowed(
            Cell::new(1, 1),
            Step { dx: 1, dy: 0 },
            open
        ));
    }
}
