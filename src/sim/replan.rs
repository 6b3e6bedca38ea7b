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

    /// The best route without a margin through cells only the fire has closed: smoke comes and
    /// goes, so where it alone closes every way out the evacuee takes the way it covers and waits
    /// at its edge (the walk does not enter a closed cell) rather than give up.
    fn plan_through_smoke(&mut self) -> Result<Route, PlanError> {
        let was = self.fire_blocked.get(self.evacuee);
        self.fire_blocked.set(self.evacuee, false);
        let route = self.planner.plan_to_any(
            &self.scenario.map,
            Some(&self.fire_blocked),
            self.evacuee,
            &self.exits,
        );
        self.fire_blocked.set(self.evacuee, was);
        if route.is_ok() {
            self.log(
                "only smoke closes the way out: waiting for it to clear on the best route".into(),
            );
        }
        route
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
        let result = match result {
            Err(e) if self.smoke_blocks() => self.plan_through_smoke().map_err(|_| e),
            r => r,
        };
        self.last_replan_ms = timer.elapsed().as_secs_f64() * 1e3;
        self.blocked.set(self.evacuee, was);
        self.replans += 1;
        match result {
            Ok(route) => {
                self.log_kind(
                    super::EventKind::Replan,
                    format!(
                        "re-planned ({why}): cost {:.1}, {:.0} m, {:.2} ms{}",
                        route.cost,
                        route.length_m,
                        self.last_replan_ms,
                        self.p_safe
                            .filter(|_| self.planner.kind() == PlannerKind::Robust)
                            .map(|p| format!(", P(safe) {:.0} %", p * 100.0))
                            .unwrap_or_default()
                    ),
                );
                // The way into the next cell, if unchanged, keeps the progress made along it.
                let same_next = self.route_ahead().get(1).is_some()
                    && self.route_ahead().get(1) == route.cells.get(1);
                if !same_next {
                    self.step_progress_s = 0.0;
                }
                self.route = Some(route);
                self.route_index = 0;
            }
            Err(e) => {
                self.route = None;
                self.finish(Outcome::Trapped, &format!("no route left: {e}"));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;
    use crate::plan::PlannerKind;

    /// Every road cell on the square ring `r` cells from `centre`.
    fn ring(world: &World, centre: Cell, r: i64) -> Vec<Cell> {
        let map = &world.scenario.map;
        let (w, h) = (i64::from(map.width()), i64::from(map.height()));
        let mut out = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (i64::from(centre.x) + dx, i64::from(centre.y) + dy);
                let on_ring = dx.abs() == r || dy.abs() == r;
                if on_ring && x >= 0 && y >= 0 && x < w && y < h {
                    let c = Cell::new(x as u32, y as u32);
                    if map.class(c).is_road() {
                        out.push(c);
                    }
                }
            }
        }
        out
    }

    /// Smoke alone across every way out leaves a route through it (the evacuee waits at its
    /// edge); the same cells closed by fire leave none, and the run ends trapped.
    #[test]
    fn only_fire_traps_smoke_is_waited_out() {
        for planner in [PlannerKind::Optimal, PlannerKind::TimeAware] {
            let mut scenario = crate::scenario::Scenario::default_scene().expect("default scene");
            scenario.file.planner.kind = planner;
            let mut world = World::new(scenario).expect("first route");
            let start = world.evacuee;
            let wall = ring(&world, start, 4);
            assert!(!wall.is_empty(), "roads leave the start");
            for &c in &wall {
                world.blocked.set(c, true);
            }
            world.replan("smoke all round");
            assert_eq!(world.outcome, Outcome::Running, "{planner:?}");
            let route = world.route.as_ref().expect("a route through the smoke");
            assert!(
                route.cells.iter().any(|c| wall.contains(c)),
                "{planner:?}: the route crosses the smoke"
            );
            // The walk stops at the smoke's edge and goes no further while it stands.
            for _ in 0..3 {
                world.walk(world.scenario.file.run.step_s);
            }
            assert!(
                !wall.contains(&world.evacuee),
                "{planner:?}: entered the smoke"
            );
            for &c in &wall {
                world.fire_blocked.set(c, true);
            }
            world.replan("fire all round");
            assert_eq!(world.outcome, Outcome::Trapped, "{planner:?}");
        }
    }
}
