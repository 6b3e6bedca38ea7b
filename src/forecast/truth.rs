//! The true future of a run, for the `clairvoyant` bound: fire and smoke do not depend on the
//! evacuee, so a copy of the run stepped on alone (the same seeds) shows exactly when each cell
//! will be closed (`sim::World::future_truth` makes it). No real planner can know this; it is
//! the ceiling planners are measured against.
//!
//! The walk checks a cell entered during step k (time in (t_{k−1}, t_k]) against the closed
//! cells at the end of step k, so [`Truth::usable`] asks the same: fire closed by t_k, or smoke
//! over the threshold at step k. Smoke is kept per step (it comes and goes), fire as the time it
//! first closes a cell (it never reopens).

/// When each cell is closed in this run's future.
#[derive(Clone, Debug, PartialEq)]
pub struct Truth {
    step_s: f64,
    /// Per cell, when fire first closes it, seconds (−∞: already closed; ∞: never).
    fire_closed_s: Vec<f64>,
    /// Per cell `i`, `smoke_steps[smoke_start[i]..smoke_start[i + 1]]`: the steps (sorted) at
    /// whose end smoke blocks it.
    smoke_start: Vec<u32>,
    smoke_steps: Vec<u32>,
}

impl Truth {
    /// The future from `fire_closed_s` (per cell, when fire first closes it) and `smoke`
    /// (cell, step) pairs at whose step's end smoke blocks the cell.
    pub fn new(step_s: f64, fire_closed_s: Vec<f64>, mut smoke: Vec<(u32, u32)>) -> Self {
        let n = fire_closed_s.len();
        smoke.sort_unstable();
        let mut smoke_start = vec![0u32; n + 1];
        for &(i, _) in &smoke {
            smoke_start[i as usize + 1] += 1;
        }
        for i in 0..n {
            smoke_start[i + 1] += smoke_start[i];
        }
        Self {
            step_s,
            fire_closed_s,
            smoke_start,
            smoke_steps: smoke.into_iter().map(|(_, k)| k).collect(),
        }
    }

    /// The step whose end decides a cell entered at `t_s`: t in (t_{k−1}, t_k] → k.
    fn step_of(&self, t_s: f64) -> u64 {
        (t_s / self.step_s - 1e-9).ceil().max(0.0) as u64
    }

    /// Whether the walk may enter cell `i` (row-major) at `t_s`.
    pub fn usable(&self, i: usize, t_s: f64) -> bool {
        let k = self.step_of(t_s);
        let t_k = k as f64 * self.step_s;
        if self.fire_closed_s[i] <= t_k + 1e-9 {
            return false;
        }
        let (a, b) = (
            self.smoke_start[i] as usize,
            self.smoke_start[i + 1] as usize,
        );
        u32::try_from(k).map_or(true, |k| self.smoke_steps[a..b].binary_search(&k).is_err())
    }

    /// When fire first closes cell `i`, seconds.
    pub fn fire_closed_s(&self, i: usize) -> f64 {
        self.fire_closed_s[i]
    }

    /// Cell-steps at which smoke blocks a cell, in all.
    pub fn smoke_cell_steps(&self) -> usize {
        self.smoke_steps.len()
    }
}
