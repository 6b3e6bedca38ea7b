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

/// One stencil move: offset, heading, length and the cells it passes over.
struct Move {
    dx: i32,
    dy: i32,
    heading: f64,
    length_m: f64,
    over: Vec<(i32, i32)>,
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
    let (w, h) = (spread.width(), spread.height());
    let mut arrival = Grid::new(w, h, f64::INFINITY);
    let mut heap = BinaryHeap::new();
    for &(cell, t) in sources {
        if spread.contains(cell) && t < arrival[cell] {
            arrival[cell] = t;
            heap.push(Smallest(t, spread.index(cell) as u32));
        }
    }
    let moves: Vec<Move> = stencil
        .offsets()
        .into_iter()
        .map(|(dx, dy)| Move {
            dx,
            dy,
            heading: heading_of(dx, dy),
            length_m: f64::from(dx).hypot(f64::from(dy)) * cell_size_m,
            over: passed_cells(dx, dy),
        })
        .collect();
    let slice = spread.as_slice();
    while let Some(Smallest(t, i)) = heap.pop() {
        let cell = spread.cell_at(i as usize);
        if t > arrival[cell] {
            continue;
        }
        let from = slice[i as usize];
        if !from.burns() {
            continue; // an ignition on bare ground does not spread
        }
        for Move {
            dx,
            dy,
            heading,
            length_m,
            over,
        } in &moves
        {
            let (nx, ny) = (
                i64::from(cell.x) + i64::from(*dx),
                i64::from(cell.y) + i64::from(*dy),
            );
            if !spread.contains_xy(nx, ny) {
                continue;
            }
            let next = Cell::new(nx as u32, ny as u32);
            let to = spread[next];
            if !to.burns() {
                continue;
            }
            let blocked = over.iter().any(|&(ox, oy)| {
                let c = Cell::new(
                    (i64::from(cell.x) + i64::from(ox)) as u32,
                    (i64::from(cell.y) + i64::from(oy)) as u32,
                );
                !spread[c].burns()
            });
            if blocked {
                continue;
            }
            let slowness =
                0.5 * (1.0 / from.ros_towards(*heading) + 1.0 / to.ros_towards(*heading));
            let t_new = t + length_m * slowness;
            if t_new < arrival[next] && t_new <= until_s {
                arrival[next] = t_new;
                heap.push(Smallest(t_new, spread.index(next) as u32));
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
