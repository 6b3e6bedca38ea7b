//! Everything of a step but the evacuee: the wind, the fire, the smoke and the closed cells;
//! what smoke does to the evacuee; the run's environment stepped on alone.

use super::World;
use crate::fire::model::Ignition;
use crate::grid::Cell;
use crate::smoke::Emitter;

impl World {
    /// One step of everything but the evacuee: the wind, the fire, the smoke, the closed cells.
    pub(super) fn step_environment(&mut self) {
        let dt = self.scenario.file.run.step_s;
        self.step += 1;
        self.time_s += dt;
        self.wind = self.weather.wind_at(self.time_s);
        let caught = self.advance_fire();
        self.advance_smoke(&caught);
        self.update_blocked(&caught);
    }

    /// A copy of this run with fire and smoke stepped on to `t_s` (the evacuee left where it
    /// is): the state a forecast or a departure map at `t_s` starts from.
    pub fn environment_at(&self, t_s: f64) -> World {
        let mut w = self.clone();
        while w.time_s < t_s - 1e-9 {
            w.step_environment();
        }
        w
    }

    /// Removes the smoke from this copy (a benchmark's fire-only forecast).
    #[doc(hidden)]
    pub fn drop_smoke_for_bench(&mut self) {
        self.smoke = None;
    }

    /// Advances the fire to the current time; returns the cells that caught fire.
    fn advance_fire(&mut self) -> Vec<Ignition> {
        let now = self.time_s;
        let caught = self.fire.advance(
            now,
            self.scenario.file.run.step_s,
            self.wind,
            &self.burn_time_s,
        );
        for c in &caught {
            self.burn_time_s[c.cell] = now;
        }
        self.burned_cells += caught.len();
        caught
    }

    fn advance_smoke(&mut self, caught: &[Ignition]) {
        let Some(smoke) = &mut self.smoke else { return };
        let rate = self.scenario.file.smoke.particles_per_burning_cell;
        let dt = self.scenario.file.run.step_s;
        // Smoke comes from the fire front, more where the fire is more intense (Rothermel) or the
        // source larger (paper).
        let emitters: Vec<Emitter> = caught
            .iter()
            .map(|c| Emitter {
                cell: c.cell,
                particles: rate * c.smoke_weight * dt,
            })
            .collect();
        let (east, south) = self.wind.east_south_mps();
        smoke.step(dt, east, south, &emitters);
    }

    /// Adds this step's fire to the closed cells and takes the smoke's blocked cells as they
    /// are now.
    fn update_blocked(&mut self, caught: &[Ignition]) {
        let (w, h) = (self.blocked.width(), self.blocked.height());
        // A road beside a burning slope is not passable either.
        let reach: i64 = if self.fire.blocks_neighbours() { 1 } else { 0 };
        for c in caught {
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (x, y) = (i64::from(c.cell.x) + dx, i64::from(c.cell.y) + dy);
                    if x >= 0 && y >= 0 && x < i64::from(w) && y < i64::from(h) {
                        self.fire_blocked.set(Cell::new(x as u32, y as u32), true);
                    }
                }
            }
        }
        match &self.smoke {
            Some(smoke) if self.smoke_blocks() => {
                self.blocked.set_union(&self.fire_blocked, smoke.blocked());
            }
            _ => self.blocked.clone_from(&self.fire_blocked),
        }
    }

    /// Whether smoke closes cells (`smoke.effect = "block"`) rather than slowing the evacuee.
    pub fn smoke_blocks(&self) -> bool {
        self.scenario.file.smoke.effect == crate::scenario::SmokeEffect::Block
    }

    /// What smoke does to the evacuee's speed on `cell`: 1 unless `smoke.effect = "slow"`.
    pub fn smoke_speed_factor(&self, cell: Cell) -> f64 {
        match &self.smoke {
            Some(smoke) if !self.smoke_blocks() => {
                let particles = f64::from(smoke.concentration().get(cell).copied().unwrap_or(0.0));
                crate::smoke::visibility_speed_factor(
                    particles * self.scenario.file.smoke.optical_density_per_particle_per_m,
                )
            }
            _ => 1.0,
        }
    }
}
