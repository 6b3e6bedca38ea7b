//! The World's re-planning: from where the evacuee stands to the best exit, with the planner the
//! scenario names.

use std::time::Instant;

use super::{Outcome, World};
use crate::plan::time_aware::{TimedRoute, fastest_route_where};
use crate::plan::{PlanError, PlannerKind, Route};

impl World {
    /// A timed route dressed as a [`Route`] of `kind`.
    fn timed_to_route(&self, kind: PlannerKind, t: TimedRoute) -> Route {
        Route {
            planner: kind,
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
        }
    }

    /// The best route without any margin: what is left when no route keeps one.
    fn plan_without_margin(&mut self) -> Result<Route, PlanError> {
        self.planner.plan_to_any(
            &self.scenario.map,
            Some(&self.blocked),
            self.evacuee,
            &self.exits,
        )
    }

    /// The time-aware route: the fastest that keeps the margin from the predicted fire.
    pub(super) fn time_aware_route(&self) -> Result<TimedRoute, PlanError> {
        let predicted = self.predicted_fire_arrival_s();
        let margin = self.scenario.file.planner.safety_margin_s;
        if self.time_s + margin > predicted[self.evacuee] {
            return Err(PlanError::OffRoad {
                which: crate::plan::Endpoint::Start,
                cell: self.evacuee,
                reason: "the fire is predicted there within the safety margin",
                nearest: None,
            });
        }
        let arrival = predicted.as_slice();
        fastest_route_where(
            &self.scenario.map,
            Some(&self.blocked),
            self.scenario.file.evacuee.speeds(),
            self.time_landmarks.as_deref(),
            self.evacuee,
            self.time_s,
            &self.exits,
            |i, t| t + margin <= arrival[i],
        )
    }

    fn plan_time_aware(&mut self) -> Result<Route, PlanError> {
        match self.time_aware_route() {
            Ok(t) => Ok(self.timed_to_route(PlannerKind::TimeAware, t)),
            Err(e) => {
                // No route keeps the margin: the best route without it beats standing still.
                let margin = self.scenario.file.planner.safety_margin_s;
                self.log(format!(
                    "no route keeps a {margin:.0} s margin ({e}); taking the best one without it"
                ));
                self.plan_without_margin()
            }
        }
    }

    fn plan_robust(&mut self) -> Result<Route, PlanError> {
        if self.outlook.is_none() {
            self.refresh_forecast();
        }
        if let Some((t, p)) = self.robust_candidate() {
            self.p_safe = Some(p);
            return Ok(self.timed_to_route(PlannerKind::Robust, t));
        }
        self.log("no forecast level leaves a route that keeps the margin".into());
        let route = self.plan_time_aware()?;
        self.p_safe = self.outlook.as_ref().map(|o| {
            let times = self.times_along(&route.cells);
            o.ensemble.p_safe(
                &route.cells,
                &times,
                self.scenario.file.planner.safety_margin_s,
            )
        });
        Ok(route)
    }

    fn plan_clairvoyant(&mut self) -> Result<Route, PlanError> {
        if self.truth.is_none() {
            self.truth = Some(std::sync::Arc::new(self.future_truth()));
        }
        let found = self.truth.as_ref().map(|truth| {
            fastest_route_where(
                &self.scenario.map,
                None,
                self.scenario.file.evacuee.speeds(),
                // Only the straight-line bound: smoke comes and goes, and a first arrival is
                // only final under a consistent bound popped in order.
                None,
                self.evacuee,
                self.time_s,
                &self.exits,
                |i, t| truth.usable(i, t),
            )
        });
        match found {
            Some(Ok(t)) => Ok(self.timed_to_route(PlannerKind::Clairvoyant, t)),
            _ => {
                self.log(
                    "even the run's true future leaves no way out; taking the best route".into(),
                );
                self.plan_without_margin()
            }
        }
    }

    /// Plans from the evacuee's cell; ends the run as trapped when no route is left.
    pub(super) fn replan(&mut self, why: &str) {
        // The evacuee may stand in smoke: its own cell never blocks its escape.
        let was = self.blocked.get(self.evacuee);
        self.blocked.set(self.evacuee, false);
        let timer = Instant::now();
        let result = match self.planner.kind() {
            PlannerKind::TimeAware => self.plan_time_aware(),
            PlannerKind::Robust => self.plan_robust(),
            PlannerKind::Clairvoyant => self.plan_clairvoyant(),
            _ => self.plan_without_margin(),
        };
        self.last_replan_ms = timer.elapsed().as_secs_f64() * 1e3;
        self.blocked.set(self.evacuee, was);
        self.replans += 1;
        match result {
            Ok(route) => {
                self.log(format!(
                    "re-planned ({why}): cost {:.1}, {:.0} m, {:.2} ms{}",
                    route.cost,
                    route.length_m,
                    self.last_replan_ms,
                    self.p_safe
                        .filter(|_| self.planner.kind() == PlannerKind::Robust)
                        .map(|p| format!(", P(safe) {:.0} %", p * 100.0))
                        .unwrap_or_default()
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
