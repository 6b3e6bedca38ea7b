//! The World's re-planning: from where the evacuee stands, with the planner the scenario names.

use std::time::Instant;

use super::{Outcome, World};
use crate::plan::time_aware::fastest_safe_route;
use crate::plan::{PlanError, PlannerKind, Route};

impl World {
    /// The time-aware planner's route from the evacuee, as a [`Route`].
    fn plan_time_aware(&mut self) -> Result<Route, PlanError> {
        let predicted = self.predicted_fire_arrival_s();
        let margin = self.scenario.file.planner.safety_margin_s;
        let timed = fastest_safe_route(
            &self.scenario.map,
            Some(&self.blocked),
            &predicted,
            self.scenario.file.evacuee.speeds(),
            margin,
            self.evacuee,
            self.time_s,
            self.goal,
        );
        match timed {
            Ok(t) => Ok(Route {
                planner: PlannerKind::TimeAware,
                cost: self
                    .planner
                    .cost_model()
                    .path_cost(&self.scenario.map, &t.cells),
                length_cells: crate::plan::path_length_cells(&t.cells),
                length_m: t.length_m,
                expanded: t.expanded,
                search_ms: 0.0,
                corner_cuts: 0,
                cells: t.cells,
            }),
            Err(e) => {
                // No route keeps the margin: the best route without it beats standing still.
                self.log(format!(
                    "no route keeps a {margin:.0} s margin ({e}); taking the best one without it"
                ));
                self.planner.plan(
                    &self.scenario.map,
                    Some(&self.blocked),
                    self.evacuee,
                    self.goal,
                )
            }
        }
    }

    /// Plans from the evacuee's cell; ends the run as trapped when no route is left.
    pub(super) fn replan(&mut self, why: &str) {
        // The evacuee may stand in smoke: its own cell never blocks its escape.
        let was = self.blocked.get(self.evacuee);
        self.blocked.set(self.evacuee, false);
        let timer = Instant::now();
        let result = if self.planner.kind() == PlannerKind::TimeAware {
            self.plan_time_aware()
        } else {
            self.planner.plan(
                &self.scenario.map,
                Some(&self.blocked),
                self.evacuee,
                self.goal,
            )
        };
        self.last_replan_ms = timer.elapsed().as_secs_f64() * 1e3;
        self.blocked.set(self.evacuee, was);
        self.replans += 1;
        match result {
            Ok(route) => {
                self.log(format!(
                    "re-planned ({why}): cost {:.1}, {:.0} m, {:.2} ms",
                    route.cost, route.length_m, self.last_replan_ms
                ));
                self.route = Some(route);
                self.route_index = 0;
                self.step_progress_s = 0.0;
            }
            Err(e) => {
                self.route = None;
                self.finish(Outcome::Trapped, &format!("no route left: {e}"));
            }
        }
    }
}
