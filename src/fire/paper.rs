//! The paper's fire model, as its published code (`dynamic_fire_smoke_by_wind.py`) runs it:
//! each step every source moves `round(wind_speed · heading)` cells, its heading then turns by a
//! random whole number of degrees in [−max_turn, max_turn] (a random walk; 0 keeps it steady), a
//! filled circle of the current radius intersected with a random mask (cells with `rand < p`,
//! p = 0.2, dilated 3×3, so about 87 % of the circle) catches fire and stays burned, and the
//! radius grows by one cell. Seeded: the same seed gives the same fire.

use crate::fire::model::{Ignition, paper_smoke_weight};
use crate::grid::{BitGrid, Cell};
use crate::rng::Rng;

/// Parameters of the paper's model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperFireParams {
    /// Probability of a cell in the random mask before dilation.
    pub spread_probability: f64,
    /// Largest random turn of a source's heading per step, degrees.
    pub max_turn_deg: f64,
    /// Growth of the radius per step, cells.
    pub growth_cells_per_step: f64,
}

impl Default for PaperFireParams {
    fn default() -> Self {
        Self {
            spread_probability: 0.2,
            max_turn_deg: 45.0,
            growth_cells_per_step: 1.0,
        }
    }
}

/// One moving, growing fire source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    pub x: f64,
    pub y: f64,
    pub radius_cells: f64,
    /// Accumulated random turn relative to the wind heading, radians.
    pub turn_rad: f64,
    /// Steps before the source starts (its start time, in steps).
    pub starts_in_steps: u32,
}

/// The paper's fire: sources and the cells they have burned.
#[derive(Clone, Debug)]
pub struct PaperFire {
    params: PaperFireParams,
    sources: Vec<Source>,
    burned: BitGrid,
    rng: Rng,
}

impl PaperFire {
    pub fn new(
        width: u32,
        height: u32,
        sources: Vec<Source>,
        params: PaperFireParams,
        seed: u64,
    ) -> Self {
        Self {
            params,
            sources,
            burned: BitGrid::new(width, height),
            rng: Rng::new(seed),
        }
    }

    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    pub fn burned(&self) -> &BitGrid {
        &self.burned
    }

    /// Advances one step with the wind heading `wind_heading_rad` (the direction the wind blows
    /// towards, clockwise from north) at `wind_speed_cells_per_step`. Returns the cells that
    /// caught fire in this step, each smoking by the radius of the source that lit it.
    pub fn step(&mut self, wind_heading_rad: f64, wind_speed_cells_per_step: f64) -> Vec<Ignition> {
        let mut caught = Vec::new();
        let (w, h) = (self.burned.width(), self.burned.height());
        let max_turn = self.params.max_turn_deg.round() as i64;
        for s in &mut self.sources {
            if s.starts_in_steps > 0 {
                s.starts_in_steps -= 1;
                continue;
            }
            let heading = wind_heading_rad + s.turn_rad;
            // Clockwise from north with y growing south: east is +x, north is −y.
            s.x += (wind_speed_cells_per_step * heading.sin()).round();
            s.y -= (wind_speed_cells_per_step * heading.cos()).round();
            if max_turn > 0 {
                let turn = self.rng.int_inclusive(-max_turn, max_turn) as f64;
                s.turn_rad += turn.to_radians();
            }
            // Random mask over the circle's box (one cell wider for the dilation), dilated 3×3.
            let r = s.radius_cells;
            let (x0, x1) = ((s.x - r).floor() as i64 - 1, (s.x + r).ceil() as i64 + 1);
            let (y0, y1) = ((s.y - r).floor() as i64 - 1, (s.y + r).ceil() as i64 + 1);
            let bw = (x1 - x0 + 1) as usize;
            let bh = (y1 - y0 + 1) as usize;
            let seeds: Vec<bool> = (0..bw * bh)
                .map(|_| self.rng.uniform() < self.params.spread_probability)
                .collect();
            for by in 0..bh {
                for bx in 0..bw {
                    let (x, y) = (x0 + bx as i64, y0 + by as i64);
                    let (dx, dy) = (x as f64 - s.x, y as f64 - s.y);
                    if dx * dx + dy * dy > r * r
                        || x < 0
                        || y < 0
                        || x >= i64::from(w)
                        || y >= i64::from(h)
                    {
                        continue;
                    }
                    let dilated = (by.saturating_sub(1)..(by + 2).min(bh)).any(|yy| {
                        (bx.saturating_sub(1)..(bx + 2).min(bw)).any(|xx| seeds[yy * bw + xx])
                    });
                    let cell = Cell::new(x as u32, y as u32);
                    if dilated && !self.burned.get(cell) {
                        self.burned.set(cell, true);
                        caught.push(Ignition {
                            cell,
                            smoke_weight: paper_smoke_weight(r),
                        });
                    }
                }
            }
            s.radius_cells += self.params.growth_cells_per_step;
        }
        caught
    }
}
