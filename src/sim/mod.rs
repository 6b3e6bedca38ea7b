//! The simulation: a [`World`] steps fire, smoke and the evacuee forward in fixed steps and
//! re-plans the evacuee's route as the fire and smoke close roads.
//!
//! Each step: the wind of the moment ([`World::wind`], from the [`Weather`]) → the fire advances
//! → smoke is emitted from the cells that caught fire, carried and gathered → the blocked mask
//! (fire ∪ smoke) is updated → the evacuee walks along its route at the speed of the road it is
//! on → the route is re-planned from where the evacuee stands when it is blocked (or every step)
//! → the outcome is decided: `escaped` (at the goal), `overtaken` (fire reached the evacuee's
//! cell) or `trapped` (no route left, or time ran out).
//!
//! The scenario is shared and never changed: what changes during a run (the wind's what-if, a
//! moved goal) lives in the World. A World is `Clone`, so the app can show a snapshot while a
//! worker steps the next one ([`worker`]).

pub mod compare;
mod environment;
mod escape;
mod event;
mod fire_model;
pub mod fire_state;
mod replan;
pub mod robust;
pub mod timeline;
pub mod truth;
pub mod worker;

use std::sync::Arc;

use serde::Serialize;

use crate::fire::model::FireModel;
use crate::fire::paper::Source;
use crate::grid::{BitGrid, Cell, Grid};
use crate::plan::{PlanError, Planner, Route};
use crate::scenario::{ReplanPolicy, Scenario};
use crate::smoke::{Smoke, SmokeParams};
use crate::weather::{Weather, Wind};

pub use event::{Event, EventKind};
pub use fire_model::{RothermelInputs, rothermel_inputs};
pub use fire_state::FireState;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Running,
    Escaped,
    Trapped,
    Overtaken,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Running => "running",
            Outcome::Escaped => "escaped",
            Outcome::Trapped => "trapped",
            Outcome::Overtaken => "overtaken",
        }
    }
}

/// How far ahead the paper model's circles are projected for the time-aware planner, steps.
pub const PREDICTION_STEPS: u32 = 60;

/// Seeds of the run's random streams, apart from each other ([`crate::rng::substream`]).
const SMOKE_STREAM: u64 = 0x5A0E;

/// The state of a run.
#[derive(Clone, Debug)]
pub struct World {
    scenario: Arc<Scenario>,
    weather: Weather,
    /// The wind of the present step, computed once a step from `weather`.
    wind: Wind,
    /// Where the evacuee may leave the map; the first is the goal. Never empty.
    exits: Vec<Cell>,
    time_s: f64,
    step: u64,
    fire: Box<dyn FireModel>,
    /// When fire reached each cell, seconds; infinity where it has not.
    burn_time_s: Grid<f64>,
    burned_cells: usize,
    smoke: Option<Smoke>,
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
    /// The first route's cells, for judging it at departure.
    first_route: Option<Vec<Cell>>,
    /// The robust planner's forecast (shared with snapshots: it is large and never changes).
    outlook: Option<Arc<crate::forecast::Outlook>>,
    /// A forecast this run already made at the step being replayed, offered by the timeline
    /// for the step alone ([`timeline::Timeline::step_on`]), so that replaying makes none anew.
    offered_forecast: Option<Arc<crate::forecast::Outlook>>,
    p_safe: Option<f64>,
    p_safe_at_departure: Option<f64>,
    /// The run's true future (clairvoyant runs).
    truth: Option<Arc<crate::forecast::truth::Truth>>,
    /// Landmark bounds on travel time for the time-dependent planners' searches (shared).
    time_landmarks: Option<Arc<crate::plan::time_aware::TimeBounds>>,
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
    /// P(safe) of the first route under the forecast at departure (robust runs).
    pub p_safe_at_departure: Option<f64>,
}

impl World {
    /// A run of `scenario` at t = 0 under its own weather schedule, its first route planned.
    pub fn new(scenario: impl Into<Arc<Scenario>>) -> Result<Self, PlanError> {
        let scenario: Arc<Scenario> = scenario.into();
        let weather = Weather::new(scenario.file.weather.clone());
        Self::with_weather(scenario, weather)
    }

    /// A run of `scenario` at t = 0 under `weather` (a schedule with a what-if wind, as another
    /// run's [`World::weather`] has it: a replay of that run).
    pub fn with_weather(
        scenario: impl Into<Arc<Scenario>>,
        weather: Weather,
    ) -> Result<Self, PlanError> {
        let scenario: Arc<Scenario> = scenario.into();
        let (w, h) = (scenario.map.width(), scenario.map.height());
        let mut planner = Planner::new(
            scenario.file.planner.kind,
            scenario.file.planner.bad_road_cost,
        )?;
        planner.prepare(&scenario.map);
        let wind = weather.wind_at(0.0);
        let fire = fire_model::build_fire_model(&scenario, wind, PREDICTION_STEPS);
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
                crate::rng::substream(scenario.file.run.seed, SMOKE_STREAM),
            )
        });
        let start = scenario.start;
        // A goal moved by hand (the app's click) replaces the scenario's exits.
        let exits = if scenario.exits.first() == Some(&scenario.goal) {
            scenario.exits.clone()
        } else {
            vec![scenario.goal]
        };
        let mut world = Self {
            weather,
            wind,
            exits,
            time_s: 0.0,
            step: 0,
            fire,
            burn_time_s: Grid::new(w, h, f64::INFINITY),
            burned_cells: 0,
            smoke,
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
            first_route: None,
            outlook: None,
            offered_forecast: None,
            p_safe: None,
            p_safe_at_departure: None,
            truth: None,
            time_landmarks: None,
            scenario,
        };
        world.prepare_planner_inputs();
        world.replan("initial route");
        world.initial_cost = world.route.as_ref().map(|r| r.cost);
        world.first_route = world.route.as_ref().map(|r| r.cells.clone());
        world.p_safe_at_departure = world.p_safe;
        Ok(world)
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// The scenario, shared (for another run of it).
    pub fn scenario_arc(&self) -> &Arc<Scenario> {
        &self.scenario
    }
    pub fn weather(&self) -> &Weather {
        &self.weather
    }
    /// The wind of the present step.
    pub fn wind(&self) -> Wind {
        self.wind
    }
    pub fn start(&self) -> Cell {
        self.scenario.start
    }
    /// The first exit.
    pub fn goal(&self) -> Cell {
        self.exits[0]
    }
    /// Every exit, the goal first.
    pub fn exits(&self) -> &[Cell] {
        &self.exits
    }
    /// The first route planned, at departure.
    pub fn first_route(&self) -> Option<&[Cell]> {
        self.first_route.as_deref()
    }
    /// The run's true future, for the clairvoyant bound (clairvoyant runs).
    pub fn truth(&self) -> Option<&crate::forecast::truth::Truth> {
        self.truth.as_deref()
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
    /// Whether `cell` is unburned, burning or burned now (one rule for every view:
    /// [`fire_state::fire_state`]).
    pub fn fire_state(&self, cell: Cell) -> FireState {
        let burn = self.burn_time_s.get(cell).copied().unwrap_or(f64::INFINITY);
        fire_state::fire_state(burn, self.time_s, self.scenario.file.run.step_s)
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
        self.log_kind(EventKind::Other, text);
    }

    fn log_kind(&mut self, kind: EventKind, text: String) {
        self.events.push(Event {
            step: self.step,
            time_s: self.time_s,
            kind,
            text,
        });
    }

    fn finish(&mut self, outcome: Outcome, why: &str) {
        self.outcome = outcome;
        self.log_kind(
            EventKind::Outcome,
            format!("outcome: {} ({why})", outcome.name()),
        );
    }

    /// Time the evacuee needs for the rest of its route at the scenario's speeds, seconds.
    pub fn travel_time_ahead_s(&self) -> f64 {
        crate::plan::time_aware::travel_time_along(
            &self.scenario.map,
            self.route_ahead(),
            self.scenario.file.evacuee.speeds(),
        )
    }

    /// Predicted fire arrival per cell, seconds, as the fire model projects it from now.
    /// The landmark bounds on travel time the time-dependent searches use, once built.
    pub fn time_landmarks(&self) -> Option<&crate::plan::time_aware::TimeBounds> {
        self.time_landmarks.as_deref()
    }

    pub fn predicted_fire_arrival_s(&self) -> Grid<f64> {
        self.fire.predicted_arrival_s(
            &self.burn_time_s,
            self.time_s,
            self.scenario.file.run.step_s,
            self.wind,
        )
    }

    /// Moves the goal (a road cell) and re-plans from where the evacuee is now.
    pub fn set_goal(&mut self, goal: Cell) {
        self.exits = vec![goal];
        if !self.is_finished() {
            self.replan("goal moved");
        }
    }

    /// Routes to any of `exits` (road cells) from now on and re-plans; an empty list is
    /// ignored (a run always has an exit).
    pub fn set_exits(&mut self, exits: Vec<Cell>) {
        if exits.is_empty() {
            return;
        }
        self.exits = exits;
        self.log(format!("exits: {}", self.exits.len()));
        if !self.is_finished() {
            self.replan("exits changed");
        }
    }

    /// What-if wind from now on: the schedule gives way to it, and the fire, smoke and
    /// time-aware prediction follow it from the next step.
    pub fn set_wind(&mut self, wind: Wind) {
        self.weather.set_what_if(self.time_s, wind);
        self.wind = self.weather.wind_at(self.time_s);
        self.log(format!(
            "wind set to {:.1} m/s from {:.0}°",
            wind.speed_mps, wind.from_deg
        ));
        if self.planner.kind().needs_simulation() && !self.is_finished() {
            // The forecast and the truth were made under the old wind.
            self.outlook = None;
            self.prepare_planner_inputs();
            self.replan("wind changed");
        }
    }

    /// Advances one step. Does nothing once the run has ended.
    pub fn step(&mut self) {
        if self.is_finished() {
            return;
        }
        let dt = self.scenario.file.run.step_s;
        self.step_environment();
        let was_at = self.route_index;
        self.walk(dt);
        if self.is_finished() {
            return;
        }
        if self.blocked.get(self.evacuee) && self.burn_time_s[self.evacuee] <= self.time_s {
            self.finish(Outcome::Overtaken, "fire reached the evacuee");
            return;
        }
        let kind = self.planner.kind();
        let ahead = self.route_ahead();
        let ahead_blocked = if kind == crate::plan::PlannerKind::Clairvoyant {
            // It knows when each cell closes and reopens: only a stalled walk needs a new plan.
            self.route_index == was_at && ahead.get(1).is_some_and(|c| self.blocked.get(*c))
        } else {
            ahead.iter().skip(1).any(|c| self.blocked.get(*c))
        };
        if kind == crate::plan::PlannerKind::Robust {
            if self.forecast_due() {
                self.refresh_forecast();
                self.replan("new forecast");
            } else if ahead_blocked {
                self.log_kind(
                    EventKind::RoadClosed,
                    "route blocked by fire or smoke".into(),
                );
                self.replan("route blocked");
            } else {
                self.p_safe = self.route_ahead_p_safe();
                let floor = self.scenario.file.forecast.replan_below_p_safe;
                if self.p_safe.is_some_and(|p| p < floor) {
                    self.replan("P(safe) fell below the threshold");
                }
            }
        } else {
            match (ahead_blocked, self.scenario.file.planner.replan) {
                (true, _) => {
                    self.log_kind(
                        EventKind::RoadClosed,
                        "route blocked by fire or smoke".into(),
                    );
                    self.replan("route blocked");
                }
                (false, ReplanPolicy::EveryStep) => self.replan("every step"),
                _ => {}
            }
        }
        if !self.is_finished() && self.time_s >= self.scenario.file.run.duration_s {
            self.finish(Outcome::Trapped, "the run's duration ended before the goal");
        }
    }

    /// What the planner needs before it can plan: the forecast (robust) or the run's future
    /// (clairvoyant).
    fn prepare_planner_inputs(&mut self) {
        if self.planner.kind().needs_simulation() && self.time_landmarks.is_none() {
            self.time_landmarks = Some(Arc::new(crate::plan::time_aware::TimeBounds::build(
                &self.scenario.map,
                self.scenario.file.evacuee.speeds(),
            )));
        }
        match self.planner.kind() {
            crate::plan::PlannerKind::Robust => self.refresh_forecast(),
            crate::plan::PlannerKind::Clairvoyant => {
                self.truth = Some(Arc::new(self.future_truth()));
            }
            _ => {}
        }
    }

    /// Moves the evacuee along its route for `dt_s` seconds.
    fn walk(&mut self, dt_s: f64) {
        // Taken out for the walk (and put back below) so it can be read while the evacuee moves.
        let Some(route) = self.route.take() else {
            return;
        };
        let cells = &route.cells;
        let map = &self.scenario.map;
        let speeds = self.scenario.file.evacuee.speeds();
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
            let needed = length / (speeds.on(map.class(b)) * self.smoke_speed_factor(b));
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
        if self.exits.contains(&self.evacuee) {
            self.finish(Outcome::Escaped, "reached an exit");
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
            smoke_blocked_cells: self.smoke.as_ref().map_or(0, |s| s.blocked().count_ones()),
            p_safe_at_departure: self.p_safe_at_departure,
        }
    }
}
