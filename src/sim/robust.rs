//! The `robust` planner in a run: an ensemble forecast from the World's present state
//! ([`crate::forecast`]), re-made every `forecast.every_s` of simulated time, and routes against
//! its conservative quantiles, chosen by P(safe).
//!
//! A re-plan searches, for each level of [`LEVELS`] (the earliest member, then the 10th, 25th
//! and 50th percentiles of the members' unusable times), the fastest route that passes every
//! cell at least the safety margin before that level says it becomes unusable; the time-aware
//! route on the single deterministic prediction is one more candidate. Each candidate's
//! P(safe) is counted exactly over the members along its own timings; the highest wins, then
//! the shorter travel time. When no candidate reaches `forecast.replan_below_p_safe`, the own
//! ways out of [`MEMBER_ROUTES`] members are candidates too: the routes keeping the most slack
//! to each one's unusable times, from latest-departure trees made with the forecast (members
//! that disagree on which way the fire goes close every way at every quantile, while one of
//! their routes may hold in most).
//! With no candidate at all it falls back to the time-aware route, then to the best route
//! without a margin, as the time-aware planner does.

use std::sync::Arc;

use super::World;
use crate::forecast::{
    Ensemble, ForecastError, ForecastParams, ForecastStart, Outlook, SmokeStart,
};
use crate::grid::Cell;
use crate::plan::PlanError;
use crate::plan::departure::latest_departure_s;
use crate::plan::time_aware::{TimedRoute, fastest_route_where};

/// The quantiles of the members' unusable times the robust planner tries, most cautious first.
pub const LEVELS: [f64; 4] = [0.0, 0.1, 0.25, 0.5];

/// How many members' own ways out a re-plan below the floor tries. Each is a reverse search
/// made with the forecast (about 3 ms on the default scene, off the re-plan); a re-plan follows
/// them and counts their P(safe).
pub const MEMBER_ROUTES: usize = 8;

/// The quantile the departure map made with each forecast keeps the margin against (safe in
/// 90 % of the members), as `emberpath departure`'s default.
pub const DEPARTURE_QUANTILE: f64 = 0.1;

impl World {
    /// An ensemble forecast from the present state, with the scenario's `[forecast]` settings.
    pub fn run_forecast(&self) -> Result<Outlook, ForecastError> {
        self.run_forecast_with(&self.scenario.file.forecast)
    }

    /// An ensemble forecast from the present state with `params`.
    pub fn run_forecast_with(&self, params: &ForecastParams) -> Result<Outlook, ForecastError> {
        let timer = std::time::Instant::now();
        let file = &self.scenario.file;
        // Smoke that only slows the evacuee closes no cell: the members need not carry it.
        let smoke = self
            .smoke
            .as_ref()
            .filter(|_| self.smoke_blocks())
            .map(|s| SmokeStart {
                particles: s.particles(),
                threshold: file.smoke.threshold,
                lifetime_s: file.smoke.lifetime_s,
                particles_per_burning_cell: file.smoke.particles_per_burning_cell,
            });
        let start = ForecastStart {
            now_s: self.time_s,
            step_s: file.run.step_s,
            cell_size_m: self.scenario.map.cell_size_m(),
            fire: self.fire.as_ref(),
            burn_time_s: &self.burn_time_s,
            unusable_now: &self.blocked,
            weather: &self.weather,
            smoke,
            run_seed: file.run.seed,
            step: self.step,
        };
        let ensemble = Ensemble::run(&start, params)?;
        let classes = self.scenario.map.classes().as_slice();
        let levels = ensemble.quantile_ticks(&LEVELS, |i| classes[i].is_road());
        let arrival = crate::plan::time_aware::arrival_times(
            &self.scenario.map,
            Some(&self.blocked),
            self.scenario.file.evacuee.speeds(),
            self.evacuee,
            self.time_s,
        );
        let risk = ensemble.fraction_unusable_on_arrival(&arrival);
        // No exit reachable (all closed) leaves the layer empty rather than failing the forecast.
        // Its quantile is one of the levels: their ticks are reused, not sorted again.
        let departure_level = LEVELS
            .iter()
            .position(|&q| q == DEPARTURE_QUANTILE)
            .map(|k| &levels[k]);
        let departure = match departure_level {
            Some(level) => self.latest_departure_on(&ensemble, level),
            None => self.latest_departure_under(&ensemble, DEPARTURE_QUANTILE),
        }
        .ok()
        .map(|g| g.map(|&l| l as f32));
        let escape_trees = self.escape_trees(&ensemble);
        Ok(Outlook {
            ensemble,
            quantiles: LEVELS.to_vec(),
            levels,
            took_ms: timer.elapsed().as_secs_f64() * 1e3,
            risk_on_arrival: Some(risk),
            latest_departure_s: departure,
            escape_trees,
        })
    }

    /// Per cell, the latest time (seconds of simulated time) one can leave it and reach an exit
    /// passing every cell at least the safety margin before the `quantile` of the members'
    /// unusable times (`-∞` where no departure is safe or off road, `+∞` where nothing closes
    /// within the horizon): one reverse search from the exits ([`latest_departure_s`]).
    pub fn latest_departure_under(
        &self,
        ensemble: &Ensemble,
        quantile: f64,
    ) -> Result<crate::grid::Grid<f64>, PlanError> {
        let classes = self.scenario.map.classes().as_slice();
        let level = ensemble
            .quantile_ticks(&[quantile], |i| classes[i].is_road())
            .remove(0);
        self.latest_departure_on(ensemble, &level)
    }

    /// [`World::latest_departure_under`] with the quantile's ticks per cell already taken.
    fn latest_departure_on(
        &self,
        ensemble: &Ensemble,
        level: &[u16],
    ) -> Result<crate::grid::Grid<f64>, PlanError> {
        let map = &self.scenario.map;
        let margin = self.scenario.file.planner.safety_margin_s;
        latest_departure_s(
            map,
            None,
            self.scenario.file.evacuee.speeds(),
            &self.exits,
            |i| ensemble.tick_time_s(level[i]) - margin,
        )
    }

    /// The latest safe departure per cell made with the present forecast (seconds of simulated
    /// time, f32; see [`World::latest_departure_under`]), for the app's departure layer.
    pub fn latest_departure(&self) -> Option<&crate::grid::Grid<f32>> {
        self.outlook.as_ref()?.latest_departure_s.as_ref()
    }

    /// Per cell of the route ahead, the share of the forecast's members in which that cell is
    /// unusable before the evacuee, at the route's own timings, passes it with the margin: the
    /// route's risk, cell by cell (the route's P(safe) is at most one minus the largest).
    pub fn route_ahead_risk(&self) -> Option<Vec<f32>> {
        let o = self.outlook.as_ref()?;
        let ahead = self.route_ahead();
        let times = self.times_along(ahead);
        Some(
            o.ensemble
                .risk_along(ahead, &times, self.scenario.file.planner.safety_margin_s),
        )
    }

    /// The forecast the robust planner routes on, if one was made.
    pub fn outlook(&self) -> Option<&Outlook> {
        self.outlook.as_deref()
    }

    /// How old the forecast is, seconds of simulated time.
    pub fn forecast_age_s(&self) -> Option<f64> {
        self.outlook
            .as_ref()
            .map(|o| self.time_s - o.ensemble.t0_s())
    }

    /// P(safe) of the route ahead under the present forecast (robust runs).
    pub fn p_safe(&self) -> Option<f64> {
        self.p_safe
    }

    /// P(safe) of the first route, at departure (robust runs).
    pub fn p_safe_at_departure(&self) -> Option<f64> {
        self.p_safe_at_departure
    }

    /// Per cell, the share of the forecast's members in which it is unusable by the time the
    /// evacuee could first get there (NaN where it cannot), as of the forecast: the risk map,
    /// made with the forecast on the World's thread.
    pub fn risk_on_arrival(&self) -> Option<&crate::grid::Grid<f32>> {
        self.outlook.as_ref()?.risk_on_arrival.as_ref()
    }

    /// Whether a new forecast is due.
    pub(super) fn forecast_due(&self) -> bool {
        self.forecast_age_s()
            .is_none_or(|age| age >= self.scenario.file.forecast.every_s - 1e-9)
    }

    /// Makes a new forecast for the robust planner (its settings were checked when the scenario
    /// loaded; a failure keeps the old one and is logged).
    pub fn refresh_forecast(&mut self) {
        // The same state makes the same forecast (each member seeds itself from the run's seed
        // and step): one the run made at this very step is taken as it is.
        let offered = self
            .offered_forecast
            .take()
            .filter(|o| o.ensemble.t0_s() == self.time_s);
        let made = match offered {
            Some(o) => Ok(o),
            None => self.run_forecast().map(Arc::new),
        };
        match made {
            Ok(o) => {
                self.log(format!(
                    "forecast: {} members over {:.0} s in {:.0} ms",
                    o.ensemble.members(),
                    o.ensemble.horizon_s(),
                    o.took_ms
                ));
                self.outlook = Some(o);
            }
            Err(e) => self.log(format!("no new forecast: {e}")),
        }
    }

    /// Offers the forecast the run made at the step about to be replayed ([`Self::step`] takes
    /// it if a forecast is due then); `None` withdraws the offer.
    pub(super) fn offer_forecast(&mut self, outlook: Option<Arc<Outlook>>) {
        self.offered_forecast = outlook;
    }

    /// Times the evacuee reaches each cell of `cells` from now, at the scenario's speeds.
    pub(super) fn times_along(&self, cells: &[Cell]) -> Vec<f64> {
        let map = &self.scenario.map;
        let speeds = self.scenario.file.evacuee.speeds();
        let mut t = self.time_s;
        let mut out = Vec::with_capacity(cells.len());
        if !cells.is_empty() {
            out.push(t);
        }
        for pair in cells.windows(2) {
            t += crate::plan::time_aware::travel_time_along(map, pair, speeds);
            out.push(t);
        }
        out
    }

    /// P(safe) of the route ahead under the present forecast.
    pub(super) fn route_ahead_p_safe(&self) -> Option<f64> {
        let o = self.outlook.as_ref()?;
        let ahead = self.route_ahead();
        if ahead.is_empty() {
            return None;
        }
        let times = self.times_along(ahead);
        Some(
            o.ensemble
                .p_safe(ahead, &times, self.scenario.file.planner.safety_margin_s),
        )
    }

    /// The robust route from the evacuee with its P(safe), or `None` when no level has one (or
    /// no forecast was made).
    pub fn robust_candidate(&self) -> Option<(TimedRoute, f64)> {
        let o = self.outlook.as_ref()?;
        let margin = self.scenario.file.planner.safety_margin_s;
        // The levels' searches are independent: one per thread. The time-aware route (the
        // single deterministic prediction) is one more candidate, judged by the same members.
        let e = &o.ensemble;
        let deterministic = || {
            let route = self.time_aware_route().ok()?;
            let p = e.p_safe(&route.cells, &route.times_s, margin);
            Some((route, p))
        };
        let level_route = |k: usize| {
            let route = self.route_keeping_margin(e, &o.levels[k], margin)?;
            let p = e.p_safe(&route.cells, &route.times_s, margin);
            Some((route, p))
        };
        let (mut found, extra) = rayon::join(
            || feasible_levels(o.levels.len(), level_route),
            deterministic,
        );
        found.push(extra);
        // The route being walked is judged by the same members, first: a new forecast switches
        // away from it only for a route it rates safer, or as safe and faster, so the evacuee
        // does not turn back and forth between routes that each forecast rates alike.
        found.insert(0, self.current_route_candidate(e, margin));
        let best = best_of(found.into_iter().flatten());
        // Quantiles taken cell by cell close every way some members close: where the members
        // disagree on which way the fire goes, no level may leave a good route. Below the
        // re-plan floor, each member's own fastest safe route (a scenario of the fire taken
        // whole) is a candidate too, judged by all members.
        let floor = self.scenario.file.forecast.replan_below_p_safe;
        if best.as_ref().is_some_and(|(_, p)| *p >= floor) {
            return best;
        }
        let scenario_routes = self.member_routes(e, margin);
        best_of(best.into_iter().chain(scenario_routes))
    }

    /// The fastest route from the evacuee that passes every cell at least `margin` before
    /// `ticks` (a level's or a member's) says it closes.
    fn route_keeping_margin(&self, e: &Ensemble, ticks: &[u16], margin: f64) -> Option<TimedRoute> {
        fastest_route_where(
            &self.scenario.map,
            Some(&self.blocked),
            self.scenario.file.evacuee.speeds(),
            self.time_landmarks.as_deref(),
            self.evacuee,
            self.time_s,
            &self.exits,
            |i, t| t + margin <= e.tick_time_s(ticks[i]),
        )
        .ok()
    }
}

/// The candidate with the highest P(safe), then the shortest travel time; the first of equals.
fn best_of(candidates: impl IntoIterator<Item = (TimedRoute, f64)>) -> Option<(TimedRoute, f64)> {
    let mut best: Option<(TimedRoute, f64)> = None;
    for (route, p) in candidates {
        let better = best.as_ref().is_none_or(|(b, bp)| {
            p > *bp || (p == *bp && route.travel_time_s() < b.travel_time_s())
        });
        if better {
            best = Some((route, p));
        }
    }
    best
}

impl World {
    /// The rest of the route being walked as a candidate with its P(safe), if it still leads to
    /// an exit through cells open now.
    fn current_route_candidate(&self, e: &Ensemble, margin: f64) -> Option<(TimedRoute, f64)> {
        let ahead = self.route_ahead();
        let ends_at_exit = ahead.last().is_some_and(|c| self.exits.contains(c));
        if ahead.len() < 2 || !ends_at_exit || ahead[1..].iter().any(|c| self.blocked.get(*c)) {
            return None;
        }
        let times_s = self.times_along(ahead);
        let p = e.p_safe(ahead, &times_s, margin);
        let route = TimedRoute {
            cells: ahead.to_vec(),
            length_m: crate::plan::path_length_cells(ahead) * self.scenario.map.cell_size_m(),
            // Margins to the single prediction are the time-aware search's; this route was not
            // searched against one.
            min_margin_s: f64::INFINITY,
            expanded: 0,
            times_s,
        };
        Some((route, p))
    }
}

/// Each level's route (`search(k)`, level `k` of `n`, most cautious first), searching only the
/// levels that can have one. A more cautious level has every deadline at or before a less
/// cautious one's, so where a level has no route no more cautious level has one (the search is
/// exact with deadlines): the levels are tried from the least cautious, two at a time (the
/// second in parallel, ahead of knowing whether it is needed), and the search stops at the
/// first without a route. The result is what searching every level would give.
fn feasible_levels<R: Send>(
    n: usize,
    search: impl Fn(usize) -> Option<R> + Sync,
) -> Vec<Option<R>> {
    let mut found: Vec<Option<R>> = (0..n).map(|_| None).collect();
    // `next` levels (0..next) are left to try, the least cautious of them is `next - 1`.
    let mut next = n;
    while next > 0 {
        if next == 1 {
            found[0] = search(0);
            break;
        }
        let (a, b) = rayon::join(|| search(next - 1), || search(next - 2));
        let (a_found, b_found) = (a.is_some(), b.is_some());
        found[next - 1] = a;
        if !a_found {
            // b is more cautious and cannot have a route either.
            break;
        }
        found[next - 2] = b;
        if !b_found {
            break;
        }
        next -= 2;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::feasible_levels;
    use crate::plan::PlannerKind;
    use crate::sim::World;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A robust run of varied run `k` of `base`, with 16 members.
    fn robust_run(base: &crate::scenario::Scenario, k: u64) -> World {
        let mut s = crate::sim::compare::varied(base, k);
        s.file.planner.kind = PlannerKind::Robust;
        s.file.forecast.members = 16;
        World::new(s).expect("first route")
    }

    /// Steps `world` `n` steps and makes a new forecast; false once the run has ended.
    fn step_and_forecast(world: &mut World, n: usize) -> bool {
        for _ in 0..n {
            world.step();
        }
        if world.is_finished() {
            return false;
        }
        world.refresh_forecast();
        true
    }

    /// A re-plan never leaves the route being walked for one the same forecast rates less safe:
    /// checked along varied runs of the default scene, each re-plan against the route it
    /// replaces.
    #[test]
    fn a_replan_keeps_the_route_unless_another_is_rated_safer() {
        let base = crate::scenario::Scenario::default_scene().expect("default scene");
        let mut checked = 0;
        for k in [19u64, 20, 25] {
            let mut world = robust_run(&base, k);
            for _ in 0..4 {
                if !step_and_forecast(&mut world, 8) {
                    break;
                }
                let Some(current) = world.route_ahead_p_safe() else {
                    continue;
                };
                let ahead = world.route_ahead().to_vec();
                let (route, p) = world
                    .robust_candidate()
                    .expect("the current route at least");
                assert!(
                    p >= current,
                    "run {k} at {} s: {p} < {current}",
                    world.time_s()
                );
                if route.cells != ahead {
                    let faster = route.travel_time_s()
                        < world.times_along(&ahead).last().copied().unwrap_or(0.0) - world.time_s();
                    assert!(
                        p > current || faster,
                        "run {k} at {} s: an equal, slower route",
                        world.time_s()
                    );
                }
                checked += 1;
            }
        }
        assert!(checked >= 6, "{checked} re-plans checked");
    }

    /// Where no candidate reaches the re-plan floor, the route taken is rated at least as safe
    /// as each sampled member's own fastest safe route: checked at each forecast of varied runs of the
    /// corridor scene (where members disagree on which way the fires go).
    #[test]
    fn below_the_floor_no_member_route_is_rated_safer() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/corridor.toml");
        let base = crate::scenario::Scenario::load(&path).expect("corridor scene");
        let mut below = 0;
        for k in [4u64, 22] {
            let mut world = robust_run(&base, k);
            let floor = world.scenario.file.forecast.replan_below_p_safe;
            for _ in 0..3 {
                if !step_and_forecast(&mut world, 10) {
                    break;
                }
                let Some((_, p)) = world.robust_candidate() else {
                    continue;
                };
                if p >= floor {
                    continue;
                }
                below += 1;
                let o = world.outlook.clone().expect("a forecast");
                let margin = world.scenario.file.planner.safety_margin_s;
                for (route, q) in world.member_routes(&o.ensemble, margin) {
                    assert!(
                        p >= q,
                        "run {k} at {} s: taken {p}, a member's route {q} ({} cells)",
                        world.time_s(),
                        route.cells.len()
                    );
                }
            }
        }
        assert!(below >= 1, "no forecast below the floor was checked");
    }

    /// With routes at levels `first..n` only, every level that has one is found, and at most
    /// one level past the first without a route is searched.
    #[test]
    fn levels_stop_at_the_first_without_a_route() {
        for n in 1..=6usize {
            for first in 0..=n {
                let searched = AtomicUsize::new(0);
                let found = feasible_levels(n, |k| {
                    searched.fetch_add(1, Ordering::Relaxed);
                    (k >= first).then_some(k)
                });
                let want: Vec<Option<usize>> = (0..n).map(|k| (k >= first).then_some(k)).collect();
                assert_eq!(found, want, "n {n}, routes from level {first}");
                let with_route = n - first;
                let s = searched.load(Ordering::Relaxed);
                assert!(
                    s <= (with_route + 2).min(n),
                    "n {n}, first {first}: {s} searches"
                );
            }
        }
    }
}
