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

/// A search whose caller writes its own outputs beside the time grid's filling finds what a
/// search alone finds, gives the caller the cells reached and the field, and leaves its records
/// cleared for the next search on the same scratch, which again finds the same.
#[test]
fn writing_beside_the_time_grid_changes_nothing_the_search_finds() {
    // Rates and heads varying over the map, a strip of bare ground across it.
    let cells = (0..60 * 50)
        .map(|i| {
            let (x, y) = (i % 60, i / 60);
            if x == 30 && y > 10 {
                CellSpread::default()
            } else {
                CellSpread {
                    head_ros_mps: 0.2 + 0.01 * f64::from((x * 7 + y * 3) % 11),
                    head_heading_rad: 0.1 * f64::from(y % 7),
                    eccentricity: 0.6,
                }
            }
        })
        .collect();
    let grid = Grid::from_vec(60, 50, cells).expect("60 × 50 cells");
    let sources = [(Cell::new(10, 25), 0.0), (Cell::new(45, 5), 20.0)];
    let alone = arrival_in(
        &mut Known { spread: &grid },
        30.0,
        &sources,
        f64::NEG_INFINITY,
        Stencil::THIRTY_TWO,
        4000.0,
    );
    assert!(alone.reached.len() > 500, "{} reached", alone.reached.len());
    let mut scratch = SearchScratch::default();
    for _ in 0..2 {
        let mut field = Known { spread: &grid };
        let after = |field: &mut Known, reached: &[u32]| (field.size(), reached.to_vec());
        let (arrival, given) = arrival_into(
            &mut field,
            30.0,
            &sources,
            f64::NEG_INFINITY,
            Stencil::THIRTY_TWO,
            4000.0,
            None,
            &mut scratch,
            Some(after),
        );
        assert_eq!(arrival, alone);
        assert_eq!(given, Some(((60, 50), alone.reached.clone())));
        let nodes = scratch.nodes.as_ref().expect("the records are kept");
        assert!(
            (0..60 * 50).all(|i| nodes.t(i).is_infinite() && nodes.known_rate(i).is_none()),
            "the records are cleared for the next search"
        );
    }
}

/// A field that also tells its bare cells, so that the search sorts moves on bit windows.
struct KnownBare<'a> {
    spread: &'a Grid<CellSpread>,
    bare: BitGrid,
}

impl SpreadField for KnownBare<'_> {
    fn size(&self) -> (u32, u32) {
        (self.spread.width(), self.spread.height())
    }

    fn rate(&mut self, i: usize) -> CellRate {
        CellRate::of(&self.spread.as_slice()[i], 0)
    }

    fn bare_cells(&self) -> Option<&BitGrid> {
        Some(&self.bare)
    }
}

/// Restarted from a burned area, the search that closes the cells burning by the restart at
/// once (bit windows) finds what the search that tests every move finds; a source lit after
/// the restart is still bettered where the fire gets there sooner.
#[test]
fn sources_burning_by_the_restart_are_final() {
    let (w, h) = (80u32, 60u32);
    let cells = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if x == 50 && y > 12 {
                CellSpread::default()
            } else {
                CellSpread {
                    head_ros_mps: 0.3 + 0.02 * f64::from((x * 5 + y * 3) % 13),
                    head_heading_rad: 0.2 * f64::from(x % 9),
                    eccentricity: 0.7,
                }
            }
        })
        .collect();
    let grid = Grid::from_vec(w, h, cells).expect("80 × 60 cells");
    let mut bare = BitGrid::new(w, h);
    for (i, c) in grid.as_slice().iter().enumerate() {
        bare.set_index(i, !c.burns());
    }
    // What burns by 1500 s of a first spread, and a source lit late (beyond the burned area,
    // at 1e5 s): the restart at 1500 s reaches it long before.
    let first = arrival_times(
        &grid,
        30.0,
        &[(Cell::new(20, 30), 0.0)],
        Stencil::THIRTY_TWO,
        1e6,
    );
    let restart_s = 1500.0;
    let mut sources: Vec<(Cell, f64)> = (first.iter_cells())
        .filter(|(_, t)| **t <= restart_s)
        .map(|(c, t)| (c, *t))
        .collect();
    assert!(sources.len() > 200, "{} cells burning", sources.len());
    let late = Cell::new(40, 30);
    assert!(first[late] > restart_s);
    sources.push((late, 1e5));
    // A source with no time is no source: its cell is reached as any other.
    let timeless = Cell::new(30, 40);
    assert!(first[timeless] > restart_s);
    sources.push((timeless, f64::NEG_INFINITY));
    let tested = arrival_in(
        &mut Known { spread: &grid },
        30.0,
        &sources,
        restart_s,
        Stencil::THIRTY_TWO,
        1e6,
    );
    let mut windowed_field = KnownBare {
        spread: &grid,
        bare,
    };
    let windowed = arrival_in(
        &mut windowed_field,
        30.0,
        &sources,
        restart_s,
        Stencil::THIRTY_TWO,
        1e6,
    );
    assert_eq!(windowed, tested);
    let t = &windowed.time_s;
    assert!(t[late] < 1e5 && t[late] > restart_s, "{}", t[late]);
    assert!(t[timeless].is_finite() && t[timeless] > restart_s);
    for &(c, s) in &sources[..sources.len() - 2] {
        assert_eq!(t[c], s, "a cell burning by the restart keeps its time");
    }
    assert!(
        (t.iter_cells()).any(|(c, t)| c.x > 50 && t.is_finite()),
        "the fire goes round the break"
    );
}
