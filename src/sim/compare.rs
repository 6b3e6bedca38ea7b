//! Comparing planners: many varied runs of one scenario with each planner, counted.

use serde::Serialize;

use super::{Outcome, World};
use crate::grid::Cell;
use crate::plan::{PlanError, PlannerKind};
use crate::rng::{Rng as _, seeded, substream};
use crate::scenario::Scenario;

/// The random stream of compare's variations (apart from the runs' own fire and smoke).
const VARIATION_STREAM: u64 = 0xC0FFEE;

/// One planner's record over many runs of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerStats {
    pub planner: PlannerKind,
    pub runs: u32,
    pub escaped: u32,
    pub overtaken: u32,
    pub trapped: u32,
    /// Means over the escaped runs; costs in one model for every planner (`optimal`'s, with the
    /// scenario's bad-road cost), so they compare.
    pub mean_route_cost: Option<f64>,
    pub mean_travel_time_s: Option<f64>,
    /// The smallest margin between the evacuee and the fire seen in any run.
    pub min_margin_s: Option<f64>,
}

impl PlannerStats {
    pub fn escape_rate(&self) -> f64 {
        f64::from(self.escaped) / f64::from(self.runs.max(1))
    }
}

/// The scenario as run `k` of a comparison sees it: ignitions shifted by up to 5 % of the map,
/// the wind turned by up to ±30° and scaled by 0.7–1.3, and the run's seed set to `k`.
pub fn varied(base: &Scenario, k: u64) -> Scenario {
    let mut s = base.clone();
    let mut rng = seeded(substream(k, VARIATION_STREAM));
    let (w, h) = (i64::from(s.map.width()), i64::from(s.map.height()));
    let shift = (w.max(h) as f64 * 0.05) as i64;
    for src in &mut s.sources {
        let x = (i64::from(src.x) + rng.random_range(-shift..=shift)).clamp(0, w - 1) as u32;
        let y = (i64::from(src.y) + rng.random_range(-shift..=shift)).clamp(0, h - 1) as u32;
        let moved = Cell::new(x, y);
        let clear = src.radius_cells + 5.0;
        if moved.distance(s.start) > clear && moved.distance(s.goal) > clear {
            (src.x, src.y) = (x, y);
        }
    }
    let turn = rng.random_range(-30.0..30.0);
    let scale = rng.random_range(0.7..1.3);
    for wx in &mut s.file.weather {
        wx.wind_from_deg = (wx.wind_from_deg + turn).rem_euclid(360.0);
        wx.wind_speed_mps *= scale;
    }
    s.file.run.seed = k;
    s
}

/// Runs `runs` varied copies of `base` with each planner. `progress` is called after each run.
pub fn compare(
    base: &Scenario,
    runs: u32,
    planners: &[PlannerKind],
    mut progress: impl FnMut(),
) -> Result<Vec<PlannerStats>, PlanError> {
    let common = crate::plan::CostModel::optimal(base.file.planner.bad_road_cost);
    let mut out = Vec::new();
    for &planner in planners {
        let mut stats = PlannerStats {
            planner,
            runs,
            escaped: 0,
            overtaken: 0,
            trapped: 0,
            mean_route_cost: None,
            mean_travel_time_s: None,
            min_margin_s: None,
        };
        let (mut cost_sum, mut time_sum) = (0.0, 0.0);
        for k in 0..u64::from(runs) {
            let mut scenario = varied(base, k);
            scenario.file.planner.kind = planner;
            let mut world = World::new(scenario)?;
            world.run(|_| {});
            let summary = world.summary();
            match summary.outcome {
                Outcome::Escaped => {
                    stats.escaped += 1;
                    cost_sum += common.path_cost(&world.scenario().map, &world.travelled());
                    time_sum += summary.travel_time_s;
                }
                Outcome::Overtaken => stats.overtaken += 1,
                _ => stats.trapped += 1,
            }
            if let Some(m) = summary.min_margin_s {
                stats.min_margin_s = Some(stats.min_margin_s.map_or(m, |x: f64| x.min(m)));
            }
            progress();
        }
        if stats.escaped > 0 {
            stats.mean_route_cost = Some(cost_sum / f64::from(stats.escaped));
            stats.mean_travel_time_s = Some(time_sum / f64::from(stats.escaped));
        }
        out.push(stats);
    }
    Ok(out)
}
