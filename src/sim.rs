//! The simulation: a [`World`] steps fire, smoke and the evacuee forward in fixed steps and
//! re-plans the evacuee's route as the fire and smoke close roads.
//!
//! Each step: the wind of the moment → the fire advances → smoke is emitted from burning cells,
//! carried and gathered → the blocked mask (fire ∪ smoke) is rebuilt → the evacuee walks along
//! its route at the speed of the road it is on → the route is re-planned from where the evacuee
//! stands when it is blocked (or every step) → the outcome is decided: `escaped` (at the goal),
//! `overtaken` (fire reached the evacuee's cell) or `trapped` (no route left, or time ran out).

use std::time::Instant;

use serde::Serialize;

use crate::fire::model::{FireModel, Ignition, PaperModel, RothermelModel, Wind};
use crate::fire::paper::{PaperFire, PaperFireParams, Source};
use crate::grid::{BitGrid, Cell, Grid};
use crate::plan::time_aware::{Speeds, fastest_safe_route};
use crate::plan::{PlanError, Planner, PlannerKind, Route};
use crate::roads::RoadClass;
use crate::scenario::{FireModelKind, ReplanPolicy, Scenario, WeatherEntry};
use crate::smoke::{Emitter, Smoke, SmokeParams};

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Running,
    Escaped,
    Trapped,
    Overtaken,
}

/// Something worth a line in a log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    pub step: u64,
    pub time_s: f64,
    pub text: String,
}

/// How far ahead the paper model's circles are projected for the time-aware planner, steps.
pub const PREDICTION_STEPS: u32 = 60;

/// The fire models' view of a weather entry.
fn wind(w: WeatherEntry) -> Wind {
    Wind {
        speed_mps: w.wind_speed_mps,
        from_deg: w.wind_from_deg,
    }
}

/// The state of a run.
#[derive(Debug)]
pub struct World {
    scenario: Scenario,
    time_s: f64,
    step: u64,
    fire: Box<dyn FireModel>,
    /// When fire reached each cell, seconds; infinity where it has not.
    burn_time_s: Grid<f64>,
    burned_cells: usize,
    smoke: Option<Smoke>,
    smoke_blocked: BitGrid,
    /// Cells closed by fire: burned cells and, for models that stop at roads, their neighbours.
    /// Only grows, so it is updated from each step's ignitions.
    fire_blocked: BitGrid,
    blocked: BitGrid,
    planner: Planner,
    route: Option<Route>,
    /// Index of the evacuee's cell in `route.cells`.
    route_index: usize,
    /// Seconds already spent on the step from `route_index` to the next cell.
    step_progress_s: f64,
    evacuee: Cell,
    /// Cells the evacuee has stood on, with the time it got there.
    visited: Vec<(Cell, f64)>,
    outcome: Outcome,
    replans: u64,
    last_replan_ms: f64,
    events: Vec<Event>,
    initial_cost: Option<f64>,
}

/// The summary of a run, as `simulate --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub outcome: Outcome,
    pub steps: u64,
    pub replans: u64,
    /// Cost of the first route, planned before any fire: the paper's "without fire" f-value.
    pub route_cost_without_fire: Option<f64>,
    /// Cost of the route actually travelled (start to where the evacuee ended).
    pub route_cost: f64,
    pub route_length_m: f64,
    pub travel_time_s: f64,
    /// Smallest time between the evacuee passing a cell and fire reaching it; `None` when fire
    /// reached none of the cells it passed.
    pub min_margin_s: Option<f64>,
    pub burned_cells: usize,
    pub smoke_blocked_cells: usize,
}

impl World {
    pub fn new(scenario: Scenario) -> Result<Self, PlanError> {
        let (w, h) = (scenario.map.width(), scenario.map.height());
        let kind: PlannerKind = scenario.file.planner.kind.parse().unwrap_or_default();
        let mut planner = Planner::new(kind, scenario.file.planner.bad_road_cost)?;
        planner.prepare(&scenario.map);
        let seed = scenario.file.run.seed;
        let fire = Self::build_fire_model(&scenario);
        let smoke = scenario.file.smoke.enabled.then(|| {
            Smoke::new(
                w,
                h,
                scenario.map.cell_size_m(),
                SmokeParams {
                    block_threshold: scenario.file.smoke.threshold,
                    lifetime_s: scenario.file.smoke.lifetime_s,
                    ..SmokeParams::default()
                },
                seed ^ 0x5A0E,
            )
        });
        let start = scenario.start;
        let mut world = Self {
            time_s: 0.0,
            step: 0,
            fire,
            burn_time_s: Grid::new(w, h, f64::INFINITY),
            burned_cells: 0,
            smoke,
            smoke_blocked: BitGrid::new(w, h),
            fire_blocked: BitGrid::new(w, h),
            blocked: BitGrid::new(w, h),
            planner,
            route: None,
            route_index: 0,
            step_progress_s: 0.0,
            evacuee: start,
            visited: vec![(start, 0.0)],
            outcome: Outcome::Running,
            replans: 0,
            last_replan_ms: 0.0,
            events: Vec::new(),
            initial_cost: None,
            scenario,
        };
        world.replan("initial route");
        world.initial_cost = world.route.as_ref().map(|r| r.cost);
        Ok(world)
    }

    /// The scenario's fire model, ready at time 0.
    fn build_fire_model(scenario: &Scenario) -> Box<dyn FireModel> {
        let (w, h) = (scenario.map.width(), scenario.map.height());
        match scenario.file.fire.model {
            FireModelKind::Paper => Box::new(PaperModel::new(
                PaperFire::new(
                    w,
                    h,
                    scenario
                        .sources
                        .iter()
                        .map(|s| Source {
                            x: f64::from(s.x),
                            y: f64::from(s.y),
                            radius_cells: s.radius_cells,
                            turn_rad: 0.0,
                            starts_in_steps: (s.start_s / scenario.file.run.step_s).ceil().max(0.0)
                                as u32,
                        })
                        .collect(),
                    PaperFireParams {
                        spread_probability: scenario.file.fire.spread_probability,
                        max_turn_deg: scenario.file.fire.max_turn_deg,
                        ..PaperFireParams::default()
                    },
                    scenario.file.run.seed,
                ),
                PREDICTION_STEPS,
            )),
            FireModelKind::Rothermel => {
                let ignitions: Vec<(Cell, f64)> = scenario
                    .sources
                    .iter()
                    .map(|s| (Cell::new(s.x, s.y), s.start_s))
                    .collect();
                Box::new(RothermelModel::new(
                    scenario.fuel.clone(),
                    scenario.terrain.clone(),
                    &ignitions,
                    wind(scenario.wind_at(0.0)),
                    scenario.file.run.duration_s,
                ))
            }
        }
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    pub fn steps(&self) -> u64 {
        self.step
    }
    pub fn outcome(&self) -> Outcome {
        self.outcome
    }
    pub fn evacuee(&self) -> Cell {
        self.evacuee
    }
    pub fn route(&self) -> Option<&Route> {
        self.route.as_ref()
    }
    /// The remaining route from the evacuee on.
    pub fn route_ahead(&self) -> &[Cell] {
        self.route
            .as_ref()
            .map_or(&[], |r| &r.cells[self.route_index.min(r.cells.len())..])
    }
    pub fn blocked(&self) -> &BitGrid {
        &self.blocked
    }
    pub fn burn_time_s(&self) -> &Grid<f64> {
        &self.burn_time_s
    }
    pub fn smoke(&self) -> Option<&Smoke> {
        self.smoke.as_ref()
    }
    pub fn paper_sources(&self) -> &[Source] {
        self.fire.paper_sources()
    }
    /// The fire model driving this run.
    pub fn fire_model(&self) -> &dyn FireModel {
        self.fire.as_ref()
    }
    /// The cells the evacuee has stood on, in order.
    pub fn travelled(&self) -> Vec<Cell> {
        self.visited.iter().map(|(c, _)| *c).collect()
    }
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    pub fn last_replan_ms(&self) -> f64 {
        self.last_replan_ms
    }
    pub fn is_finished(&self) -> bool {
        self.outcome != Outcome::Running
    }

    fn log(&mut self, text: String) {
        self.events.push(Event {
            step: self.step,
            time_s: self.time_s,
            text,
        });
    }

    fn finish(&mut self, outcome: Outcome, why: &str) {
        self.outcome = outcome;
        self.log(format!("outcome: {outcome:?} ({why})").to_lowercase());
    }

    /// Predicted fire arrival per cell, seconds, as the fire model projects it from now.
    pub fn predicted_fire_arrival_s(&self) -> Grid<f64> {
        self.fire.predicted_arrival_s(
            &self.burn_time_s,
            self.time_s,
            self.scenario.file.run.step_s,
            wind(self.scenario.wind_at(self.time_s)),
        )
    }

    /// The time-aware planner's route from the evacuee, as a [`Route`].
    fn plan_time_aware(&mut self) -> Result<Route, PlanError> {
        let predicted = self.predicted_fire_arrival_s();
        let speeds = Speeds {
            good_mps: self.scenario.file.evacuee.speed_good_mps,
            bad_mps: self.scenario.file.evacuee.speed_bad_mps,
        };
        let margin = self.scenario.file.planner.safety_margin_s;
        let timed = fastest_safe_route(
            &self.scenario.map,
            Some(&self.blocked),
            &predicted,
            speeds,
            margin,
            self.evacuee,
            self.time_s,
            self.scenario.goal,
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
                    self.scenario.goal,
                )
            }
        }
    }

    /// Plans from the evacuee's cell; ends the run as trapped when no route is left.
    fn replan(&mut self, why: &str) {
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
                self.scenario.goal,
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

    /// Moves the goal (a road cell) and re-plans from where the evacuee is now.
    pub fn set_goal(&mut self, goal: Cell) {
        self.scenario.goal = goal;
        if !self.is_finished() {
            self.replan("goal moved");
        }
    }

    /// What-if wind from now on: the schedule's later entries give way to this one, and the
    /// fire, smoke and time-aware prediction follow it from the next step.
    pub fn set_wind(&mut self, wind_speed_mps: f64, wind_from_deg: f64) {
        let now = self.time_s;
        let weather = &mut self.scenario.file.weather;
        weather.retain(|w| w.time_s < now);
        weather.push(WeatherEntry {
            time_s: now,
            wind_speed_mps,
            wind_from_deg,
        });
        self.log(format!(
            "wind set to {wind_speed_mps:.1} m/s from {wind_from_deg:.0}°"
        ));
        if self.planner.kind() == PlannerKind::TimeAware && !self.is_finished() {
            self.replan("wind changed");
        }
    }

    /// Advances one step. Does nothing once the run has ended.
    pub fn step(&mut self) {
        if self.is_finished() {
            return;
        }
        let dt = self.scenario.file.run.step_s;
        self.step += 1;
        self.time_s += dt;
        let wind = self.scenario.wind_at(self.time_s);
        let caught = self.advance_fire(wind);
        self.advance_smoke(wind, &caught);
        self.rebuild_blocked(&caught);
        self.walk(dt);
        if self.is_finished() {
            return;
        }
        if self.blocked.get(self.evacuee) && self.burn_time_s[self.evacuee] <= self.time_s {
            self.finish(Outcome::Overtaken, "fire reached the evacuee");
            return;
        }
        let ahead_blocked = self
            .route_ahead()
            .iter()
            .skip(1)
            .any(|c| self.blocked.get(*c));
        match (ahead_blocked, self.scenario.file.planner.replan) {
            (true, _) => {
                self.log("route blocked by fire or smoke".into());
                self.replan("route blocked");
            }
            (false, ReplanPolicy::EveryStep) => self.replan("every step"),
            _ => {}
        }
        if !self.is_finished() && self.time_s >= self.scenario.file.run.duration_s {
            self.finish(Outcome::Trapped, "the run's duration ended before the goal");
        }
    }

    /// Advances the fire to the current time; returns the cells that caught fire.
    fn advance_fire(&mut self, wind_now: WeatherEntry) -> Vec<Ignition> {
        let now = self.time_s;
        let caught = self.fire.advance(
            now,
            self.scenario.file.run.step_s,
            wind(wind_now),
            &self.burn_time_s,
        );
        for c in &caught {
            self.burn_time_s[c.cell] = now;
        }
        self.burned_cells += caught.len();
        caught
    }

    fn advance_smoke(&mut self, wind: WeatherEntry, caught: &[Ignition]) {
        let Some(smoke) = &mut self.smoke else { return };
        let rate = self.scenario.file.smoke.particles_per_burning_cell;
        // Smoke comes from the fire front, more where the fire is more intense (Rothermel) or the
        // source larger (paper).
        let emitters: Vec<Emitter> = caught
            .iter()
            .map(|c| Emitter {
                cell: c.cell,
                particles: rate * c.smoke_weight * self.scenario.file.run.step_s,
            })
            .collect();
        let heading = (wind.wind_from_deg + 180.0).to_radians();
        let (east, south) = (
            wind.wind_speed_mps * heading.sin(),
            -wind.wind_speed_mps * heading.cos(),
        );
        smoke.step(self.scenario.file.run.step_s, east, south, &emitters);
        self.smoke_blocked.clone_from(smoke.blocked());
    }

    fn rebuild_blocked(&mut self, caught: &[Ignition]) {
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
        self.blocked
            .set_union(&self.fire_blocked, &self.smoke_blocked);
    }

    /// Moves the evacuee along its route for `dt_s` seconds.
    fn walk(&mut self, dt_s: f64) {
        // Taken out for the walk (and put back below) so it can be read while the evacuee moves.
        let Some(route) = self.route.take() else {
            return;
        };
        let cells = &route.cells;
        let map = &self.scenario.map;
        let mut budget = dt_s + self.step_progress_s;
        let start_time = self.time_s - dt_s;
        let mut spent = 0.0;
        while self.route_index + 1 < cells.len() {
            let (a, b) = (cells[self.route_index], cells[self.route_index + 1]);
            let length = if a.x != b.x && a.y != b.y {
                std::f64::consts::SQRT_2
            } else {
                1.0
            } * map.cell_size_m();
            let speed = match map.class(b) {
                RoadClass::Good => self.scenario.file.evacuee.speed_good_mps,
                _ => self.scenario.file.evacuee.speed_bad_mps,
            };
            let needed = length / speed;
            if budget < needed || self.blocked.get(b) {
                break;
            }
            budget -= needed;
            spent += needed;
            self.route_index += 1;
            self.evacuee = b;
            self.visited
                .push((b, start_time + spent - self.step_progress_s));
        }
        self.step_progress_s = if self.route_index + 1 < cells.len() {
            budget.min(dt_s * 10.0)
        } else {
            0.0
        };
        self.route = Some(route);
        if self.evacuee == self.scenario.goal {
            self.finish(Outcome::Escaped, "reached the goal");
        }
    }

    /// Runs until the outcome is decided.
    pub fn run(&mut self, mut on_step: impl FnMut(&World)) {
        while !self.is_finished() {
            self.step();
            on_step(self);
        }
    }

    pub fn summary(&self) -> Summary {
        let path: Vec<Cell> = self.visited.iter().map(|(c, _)| *c).collect();
        let cost = self
            .planner
            .cost_model()
            .path_cost(&self.scenario.map, &path);
        let length_cells = crate::plan::path_length_cells(&path);
        let travel_time_s = self.visited.last().map_or(0.0, |(_, t)| *t);
        let min_margin_s = self
            .visited
            .iter()
            .filter_map(|(c, t)| {
                let burn = self.burn_time_s[*c];
                burn.is_finite().then_some(burn - t)
            })
            .min_by(f64::total_cmp);
        Summary {
            outcome: self.outcome,
            steps: self.step,
            replans: self.replans,
            route_cost_without_fire: self.initial_cost,
            route_cost: cost,
            route_length_m: length_cells * self.scenario.map.cell_size_m(),
            travel_time_s,
            min_margin_s,
            burned_cells: self.burned_cells,
            smoke_blocked_cells: self.smoke_blocked.count_ones(),
        }
    }
}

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
    let mut rng = crate::rng::Rng::new(k.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0xC0FFEE);
    let (w, h) = (i64::from(s.map.width()), i64::from(s.map.height()));
    let shift = (w.max(h) as f64 * 0.05) as i64;
    for src in &mut s.sources {
        let x = (i64::from(src.x) + rng.int_inclusive(-shift, shift)).clamp(0, w - 1) as u32;
        let y = (i64::from(src.y) + rng.int_inclusive(-shift, shift)).clamp(0, h - 1) as u32;
        let moved = Cell::new(x, y);
        let clear = src.radius_cells + 5.0;
        if moved.distance(s.start) > clear && moved.distance(s.goal) > clear {
            (src.x, src.y) = (x, y);
        }
    }
    let turn = (rng.uniform() - 0.5) * 60.0;
    let scale = 0.7 + 0.6 * rng.uniform();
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
            scenario.file.planner.kind = planner.name().to_string();
            let mut world = World::new(scenario)?;
            world.run(|_| {});
            let summary = world.summary();
            match summary.outcome {
                Outcome::Escaped => {
                    stats.escaped += 1;
                    cost_sum += common.path_cost(&world.scenario.map, &world.travelled());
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
