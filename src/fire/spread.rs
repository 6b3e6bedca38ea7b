//! Fire arrival time by minimum travel time (a Dijkstra over a wide stencil).
//!
//! Each cell has an elliptical spread rate: head rate `R`, head direction and eccentricity `e`,
//! so the rate at angle ψ from the head is `R (1 − e) / (1 − e cos ψ)`. Fire goes from a cell
//! to a stencil neighbour in the time `distance × ½ (1/R_a(θ) + 1/R_b(θ))`. An 8-neighbour
//! stencil only knows 8 directions and turns ellipses into octagons and diamonds; wider
//! stencils (see [`Stencil`]) add more directions. A long move is refused when any cell it
//! passes over cannot burn, so a road or river breaks the fire as it should.

use std::collections::BinaryHeap;

use crate::grid::{Cell, Grid};
use crate::queue::Smallest;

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

/// The elliptical spread of one cell.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CellSpread {
    /// Head fire rate of spread, m/s; 0 where nothing burns.
    pub head_ros_mps: f64,
    /// Direction the head fire travels, radians clockwise from north (grid "up", −y).
    pub head_heading_rad: f64,
    pub eccentricity: f64,
}

impl CellSpread {
    pub fn burns(&self) -> bool {
        self.head_ros_mps > 0.0
    }

    /// Rate of spread along `heading_rad` (clockwise from north), m/s.
    #[inline]
    pub fn ros_towards(&self, heading_rad: f64) -> f64 {
        let e = self.eccentricity;
        self.head_ros_mps * (1.0 - e) / (1.0 - e * (heading_rad - self.head_heading_rad).cos())
    }
}

/// Heading of a grid move, radians clockwise from north, with y growing downwards (south).
pub fn heading_of(dx: i32, dy: i32) -> f64 {
    f64::from(dx).atan2(-f64::from(dy))
}

/// One stencil move: offset, length and the cells it passes over.
struct Move {
    dx: i32,
    dy: i32,
    length_m: f64,
    over: Vec<(i32, i32)>,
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

/// What the arrival-time search asks of a map's spread: the time per metre along each stencil
/// move, and the spot fires a burning cell lights. A field may compute a cell's spread only
/// when the search first reaches it (see [`super::field`]), so that a short horizon touches
/// only the cells the fire can reach.
pub trait SpreadField {
    /// Width and height in cells.
    fn size(&self) -> (u32, u32);
    /// Whether fuel in cell `i` (a row-major index) can burn.
    fn burns(&mut self, i: usize) -> bool;
    /// Slowness (s/m) of fire in cell `i` along stencil move `k`; infinite where it cannot burn.
    fn slowness(&mut self, i: usize, k: usize) -> f64;
    /// Spot fires lit by firebrands from cell `i`, burning since `t_s`: pushed onto `out` as
    /// (cell index, ignition time). None by default.
    fn embers(&mut self, _i: usize, _t_s: f64, _out: &mut Vec<(usize, f64)>) {}
    /// The class of cell `i` when the field knows one: a class spreads alike everywhere, so
    /// fire crosses a patch of one class in straight lines from where it entered.
    fn class(&mut self, _i: usize) -> Option<u32> {
        None
    }
    /// Time (s) for fire in `class` to cover (east_m, south_m) in a straight line.
    fn straight_time_s(&mut self, _class: u32, _east_m: f64, _south_m: f64) -> f64 {
        f64::INFINITY
    }
}

/// A field whose every cell's spread is known beforehand.
struct Known<'a> {
    spread: &'a Grid<CellSpread>,
    headings: Vec<f64>,
}

impl SpreadField for Known<'_> {
    fn size(&self) -> (u32, u32) {
        (self.spread.width(), self.spread.height())
    }

    fn burns(&mut self, i: usize) -> bool {
        self.spread.as_slice()[i].burns()
    }

    fn slowness(&mut self, i: usize, k: usize) -> f64 {
        let s = self.spread.as_slice()[i];
        if s.burns() {
            1.0 / s.ros_towards(self.headings[k])
        } else {
            f64::INFINITY
        }
    }
}

/// Arrival time of fire in seconds at every cell (infinity where it never arrives before
/// `until_s`). `sources` are cells already burning, with the time they caught fire: ignitions,
/// or the current perimeter when the wind changes and the spread is recomputed from it.
pub fn arrival_times(
    spread: &Grid<CellSpread>,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    stencil: Stencil,
    until_s: f64,
) -> Grid<f64> {
    let mut field = Known {
        spread,
        headings: move_headings(stencil),
    };
    arrival_times_in(&mut field, cell_size_m, sources, stencil, until_s)
}

/// [`arrival_times`] over any [`SpreadField`], with its spot fires: a spot fire lights its
/// cell at its time whatever lies between (so it crosses roads and rivers), then spreads.
///
/// Where the field knows classes, each cell also keeps an anchor: the cell where the fire
/// entered its patch of one class. Reaching a neighbour of the same class, the fire may come
/// straight from the anchor (an any-angle path, as Theta* does for robots), so within a uniform
/// patch the arrival time is the exact straight-line one and the contours are the true
/// ellipses, not the stencil's polygons. Only the 8 neighbours take the anchor's line: the line
/// from the anchor to them lies within a cell of the fire's own path, which crossed that class
/// alone.
pub fn arrival_times_in<F: SpreadField>(
    field: &mut F,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    stencil: Stencil,
    until_s: f64,
) -> Grid<f64> {
    let (w, h) = field.size();
    let mut arrival = Grid::new(w, h, f64::INFINITY);
    let mut heap = BinaryHeap::new();
    for &(cell, t) in sources {
        if arrival.contains(cell) && t < arrival[cell] {
            arrival[cell] = t;
            heap.push(Smallest(t, arrival.index(cell) as u32));
        }
    }
    let moves: Vec<Move> = stencil
        .offsets()
        .into_iter()
        .map(|(dx, dy)| Move {
            dx,
            dy,
            length_m: f64::from(dx).hypot(f64::from(dy)) * cell_size_m,
            over: passed_cells(dx, dy),
        })
        .collect();
    let width = w as usize;
    let mut spots = Vec::new();
    // The anchor of each cell reached, plus one (0: the cell itself, so the buffer comes
    // zeroed from the allocator).
    let mut anchor_1: Vec<u32> = Vec::new();
    // Fields that know classes: asked of the sources (one on bare ground has none).
    let anchoring = sources
        .iter()
        .any(|&(c, _)| arrival.contains(c) && field.class(arrival.index(c)).is_some());
    if anchoring {
        anchor_1 = vec![0; w as usize * h as usize];
    }
    let anchor = |anchor_1: &[u32], i: usize| match anchor_1[i] {
        0 => i,
        a => a as usize - 1,
    };
    while let Some(Smallest(t, i)) = heap.pop() {
        let i = i as usize;
        if t > arrival.as_slice()[i] {
            continue;
        }
        if !field.burns(i) {
            continue; // an ignition on bare ground does not spread
        }
        let (cx, cy) = ((i % width) as i64, (i / width) as i64);
        for (k, m) in moves.iter().enumerate() {
            let (nx, ny) = (cx + i64::from(m.dx), cy + i64::from(m.dy));
            if !arrival.contains_xy(nx, ny) {
                continue;
            }
            let j = ny as usize * width + nx as usize;
            if !field.burns(j) {
                continue;
            }
            let blocked = m.over.iter().any(|&(ox, oy)| {
                let o = (cy + i64::from(oy)) as usize * width + (cx + i64::from(ox)) as usize;
                !field.burns(o)
            });
            if blocked {
                continue;
            }
            let slowness = 0.5 * (field.slowness(i, k) + field.slowness(j, k));
            let mut t_new = t + m.length_m * slowness;
            let mut via = None;
            let neighbour = m.dx.abs() <= 1 && m.dy.abs() <= 1;
            if anchoring {
                let a = anchor(&anchor_1, i);
                let (ax, ay) = ((a % width) as i64, (a / width) as i64);
                let (vx, vy) = (ax - nx, ay - ny);
                // Two ways the straight line from the anchor may be taken: from a neighbour on
                // the line back towards the anchor (the fire's own chain of cells then follows
                // that line, all of one class), or by any move that continues the line from
                // the anchor through this cell (so a long move keeps the anchor).
                let on_line = if neighbour {
                    let l = (vx as f64).hypot(vy as f64);
                    l > 0.0
                        && (
                            nx + (vx as f64 / l).round() as i64,
                            ny + (vy as f64 / l).round() as i64,
                        ) == (cx, cy)
                } else {
                    false
                };
                let (ux, uy) = (cx - ax, cy - ay);
                let collinear = ux * i64::from(m.dy) - uy * i64::from(m.dx) == 0
                    && ux * i64::from(m.dx) + uy * i64::from(m.dy) >= 0;
                if (on_line || collinear)
                    && (vx, vy) != (0, 0)
                    && let (Some(ca), Some(cj)) = (field.class(a), field.class(j))
                    && ca == cj
                {
                    let straight = arrival.as_slice()[a]
                        + field.straight_time_s(
                            cj,
                            -vx as f64 * cell_size_m,
                            -vy as f64 * cell_size_m,
                        );
                    // Along the line itself the move and the line are equal within the f32
                    // slownesses' precision: take the line, keeping the anchor.
                    if straight < t_new || collinear {
                        (t_new, via) = (straight.min(t_new), Some(a));
                    }
                }
            }
            if t_new < arrival.as_slice()[j] && t_new <= until_s {
                arrival.as_mut_slice()[j] = t_new;
                if anchoring {
                    // A cell entered from another class, or by a long move, starts a new line.
                    anchor_1[j] = match via {
                        Some(a) => a as u32 + 1,
                        None if neighbour && field.class(i) == field.class(j) => i as u32 + 1,
                        None => 0,
                    };
                }
                heap.push(Smallest(t_new, j as u32));
            }
        }
        spots.clear();
        field.embers(i, t, &mut spots);
        for &(j, t_spot) in &spots {
            if j < arrival.as_slice().len()
                && t_spot < arrival.as_slice()[j]
                && t_spot <= until_s
                && field.burns(j)
            {
                arrival.as_mut_slice()[j] = t_spot;
                if anchoring {
                    anchor_1[j] = 0;
                }
                heap.push(Smallest(t_spot, j as u32));
            }
        }
    }
    arrival
}

/// The cells strictly between (0,0) and (dx,dy) that a straight move passes over (the cells its
/// centre line enters, sampled finely).
fn passed_cells(dx: i32, dy: i32) -> Vec<(i32, i32)> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stencil_sizes() {
        assert_eq!(Stencil::EIGHT.offsets().len(), 8);
        assert_eq!(Stencil::SIXTEEN.offsets().len(), 16);
        assert_eq!(Stencil::THIRTY_TWO.offsets().len(), 32);
        assert_eq!(Stencil::REACH_5.offsets().len(), 80);
    }

    #[test]
    fn headings_are_clockwise_from_north() {
        assert!((heading_of(0, -1) - 0.0).abs() < 1e-12);
        assert!((heading_of(1, 0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((heading_of(0, 1).abs() - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn a_fuel_break_stops_long_moves() {
        let fuel = CellSpread {
            head_ros_mps: 1.0,
            head_heading_rad: 0.0,
            eccentricity: 0.0,
        };
        let mut grid = Grid::new(9, 9, fuel);
        for y in 0..9 {
            grid[Cell::new(4, y)] = CellSpread::default();
        }
        let t = arrival_times(&grid, 1.0, &[(Cell::new(2, 4), 0.0)], Stencil::REACH_5, 1e9);
        assert!(t[Cell::new(3, 4)].is_finite());
        assert!(t[Cell::new(6, 4)].is_infinite(), "fire jumped the break");
    }
}
