//! The arrival-time search's unit tests.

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

/// A cell the fire reaches exactly at the horizon is given that time; one beyond it is not.
#[test]
fn the_horizon_is_reached_but_not_passed() {
    let fuel = CellSpread {
        head_ros_mps: 1.0,
        head_heading_rad: 0.0,
        eccentricity: 0.0,
    };
    let grid = Grid::new(12, 3, fuel);
    let until = |horizon_s| {
        let source = [(Cell::new(0, 1), 0.0)];
        arrival_times(&grid, 1.0, &source, Stencil::THIRTY_TWO, horizon_s)
    };
    let t = until(3.0);
    assert_eq!(t[Cell::new(3, 1)], 3.0);
    assert!(t[Cell::new(4, 1)].is_infinite());
    assert!(until(2.999)[Cell::new(3, 1)].is_infinite());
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
