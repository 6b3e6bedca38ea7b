//! Terrain: a height field on the road grid, with slope and the upslope direction.

use crate::grid::{Cell, Grid};

/// Elevations in metres on the map's cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    elevation_m: Grid<f32>,
    cell_size_m: f64,
}

impl Heightfield {
    pub fn new(elevation_m: Grid<f32>, cell_size_m: f64) -> Self {
        Self {
            elevation_m,
            cell_size_m,
        }
    }

    /// Level ground at 0 m.
    pub fn flat(width: u32, height: u32, cell_size_m: f64) -> Self {
        Self::new(Grid::new(width, height, 0.0), cell_size_m)
    }

    pub fn elevations(&self) -> &Grid<f32> {
        &self.elevation_m
    }

    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    pub fn elevation_m(&self, cell: Cell) -> f64 {
        f64::from(self.elevation_m[cell])
    }

    /// Elevation gradient (∂z/∂x east, ∂z/∂y south) by central differences, one-sided at edges.
    pub fn gradient(&self, cell: Cell) -> (f64, f64) {
        let g = &self.elevation_m;
        let at = |x: u32, y: u32| f64::from(g[Cell::new(x, y)]);
        let (w, h) = (g.width(), g.height());
        let (x0, x1) = (cell.x.saturating_sub(1), (cell.x + 1).min(w - 1));
        let (y0, y1) = (cell.y.saturating_sub(1), (cell.y + 1).min(h - 1));
        let dzdx = if x1 > x0 {
            (at(x1, cell.y) - at(x0, cell.y)) / (f64::from(x1 - x0) * self.cell_size_m)
        } else {
            0.0
        };
        let dzdy = if y1 > y0 {
            (at(cell.x, y1) - at(cell.x, y0)) / (f64::from(y1 - y0) * self.cell_size_m)
        } else {
            0.0
        };
        (dzdx, dzdy)
    }

    /// Slope as rise over run (0.3 = 30 %).
    pub fn slope_fraction(&self, cell: Cell) -> f64 {
        let (gx, gy) = self.gradient(cell);
        gx.hypot(gy)
    }

    /// Direction of steepest ascent, radians clockwise from north (0 on level ground).
    pub fn upslope_heading_rad(&self, cell: Cell) -> f64 {
        let (gx, gy) = self.gradient(cell);
        if gx == 0.0 && gy == 0.0 {
            0.0
        } else {
            // North is −y.
            gx.atan2(-gy)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_and_upslope_of_a_tilted_plane() {
        // Rises 0.5 m per 1 m cell towards the east.
        let g =
            Grid::from_vec(4, 3, (0..12).map(|i| (i % 4) as f32 * 0.5).collect()).expect("sizes");
        let hf = Heightfield::new(g, 1.0);
        let c = Cell::new(1, 1);
        assert!((hf.slope_fraction(c) - 0.5).abs() < 1e-12);
        assert!((hf.upslope_heading_rad(c) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(Heightfield::flat(3, 3, 1.0).slope_fraction(c), 0.0);
    }
}
