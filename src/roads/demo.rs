//! The small demo map in `assets/`, drawn by code so it can be regenerated and checked:
//! a good-condition ring road with a good east–west main road, bad tracks across it, a bad
//! diagonal shortcut, and one bad loop that no other road touches.

use super::class::RoadClass;
use super::map::RoadMap;
use crate::grid::{Cell, Grid};

/// Side of the square demo map, in cells.
pub const DEMO_SIZE: u32 = 256;
/// Cell size of the demo map: 5 m, a road 2 cells (10 m) wide.
pub const DEMO_CELL_SIZE_M: f64 = 5.0;
/// A start and goal that give an interesting route (used by the README).
pub const DEMO_START: Cell = Cell::new(17, 200);
pub const DEMO_GOAL: Cell = Cell::new(200, 17);

/// Paints a `width`-cell-wide line from `a` to `b` made of 4-connected steps, so it stays
/// passable under the no-corner-cutting rule.
pub fn draw_line_4(grid: &mut Grid<RoadClass>, a: Cell, b: Cell, class: RoadClass, width: u32) {
    let (mut x, mut y) = (i64::from(a.x), i64::from(a.y));
    let (bx, by) = (i64::from(b.x), i64::from(b.y));
    let (dx, dy) = ((bx - x).abs(), (by - y).abs());
    let (sx, sy) = ((bx - x).signum(), (by - y).signum());
    // Error term of the line through a and b, as in Bresenham, but only one axis moves a step.
    let mut err = 0i64;
    loop {
        for oy in 0..i64::from(width) {
            for ox in 0..i64::from(width) {
                let (px, py) = (x + ox, y + oy);
                if grid.contains_xy(px, py) {
                    grid[Cell::new(px as u32, py as u32)] = class;
                }
            }
        }
        if x == bx && y == by {
            break;
        }
        // Moving in x adds dy to the error, moving in y subtracts dx: pick the smaller |error|.
        if (err + dy).abs() <= (err - dx).abs() && x != bx {
            x += sx;
            err += dy;
        } else {
            y += sy;
            err -= dx;
        }
    }
}

/// The demo road map.
pub fn demo_map() -> RoadMap {
    use RoadClass::{Bad, Good};
    let mut grid = Grid::new(DEMO_SIZE, DEMO_SIZE, RoadClass::Background);
    let c = Cell::new;
    let lines: [(Cell, Cell, RoadClass); 12] = [
        // Ring road (good).
        (c(16, 16), c(238, 16), Good),
        (c(238, 16), c(238, 238), Good),
        (c(238, 238), c(16, 238), Good),
        (c(16, 238), c(16, 16), Good),
        // East-west main road (good) that stops short of the east side.
        (c(16, 128), c(200, 128), Good),
        // Tracks (bad) across the ring.
        (c(80, 16), c(80, 238), Bad),
        (c(176, 16), c(176, 238), Bad),
        // Diagonal shortcut (bad) from the south-west corner to the north-east.
        (c(16, 238), c(238, 16), Bad),
        // A winding good road in the north-west quarter.
        (c(16, 60), c(50, 90), Good),
        (c(50, 90), c(80, 70), Good),
        // An isolated bad loop: reachable from nowhere else.
        (c(196, 160), c(226, 160), Bad),
        (c(226, 160), c(226, 200), Bad),
    ];
    for (a, b, class) in lines {
        draw_line_4(&mut grid, a, b, class, 2);
    }
    for (a, b) in [(c(226, 200), c(196, 200)), (c(196, 200), c(196, 160))] {
        draw_line_4(&mut grid, a, b, Bad, 2);
    }
    RoadMap::new(grid, DEMO_CELL_SIZE_M)
}
