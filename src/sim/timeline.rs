//! A run's timeline, for going back and forth in it: whole copies of the World (keyframes) every
//! `every_steps` steps, a small [`Frame`] per step, and the [`Mark`]s worth jumping to (a road
//! closed, a re-plan, the outcome).
//!
//! Going to a step copies the nearest keyframe at or before it and steps the copy on. A World's
//! step depends on its state alone (seeded random streams, no clock), so the state reached is
//! the state a fresh run has at that step (tested). A change made during the run (a what-if
//! wind, a new goal or exits) is not in the keyframes before it: [`Timeline::rebase`] drops what
//! came after and keeps the changed World as a keyframe that is never thinned away.
//!
//! A robust run's forecasts are remembered by the step they were made at (weakly: memory stays
//! the keyframes' and the live World's), and a replayed step is offered the one its run made
//! there ([`Timeline::step_on`]), so scrubbing makes no forecast again while one is held.
//!
//! Memory is held under a budget by thinning: when the keyframes pass it, every other one goes
//! and the interval doubles (so scrubbing steps on at most `every_steps - 1` steps).

use std::sync::{Arc, Weak};

use super::{Event, EventKind, Outcome, World};
use crate::forecast::Outlook;
use crate::grid::Cell;
use crate::smoke::Smoke;

/// The timeline's memory budget by default, bytes (the default scene's target).
pub const DEFAULT_BUDGET_BYTES: usize = 200_000_000;
/// The most a large map's timeline may take, bytes.
pub const MAX_BUDGET_BYTES: usize = 1_000_000_000;
/// A map whose World holds more than the default budget over this many is a large map.
const KEYFRAMES_IN_DEFAULT: usize = 8;
/// Keyframes a large map's budget is sized for (up to [`MAX_BUDGET_BYTES`]).
const KEYFRAMES_FOR_LARGE_MAPS: usize = 24;

/// The budget for a run of `world`'s size: [`DEFAULT_BUDGET_BYTES`] where it holds
/// [`KEYFRAMES_IN_DEFAULT`] keyframes (the default 1024² scene's World starts at 13 MB); a
/// larger map gets room for [`KEYFRAMES_FOR_LARGE_MAPS`], up to [`MAX_BUDGET_BYTES`] (the
/// 6.4-million-cell Andorra map's World starts at about 35 MB). A `robust` run gets room for
/// the forecasts it makes besides, up to the same cap: each takes a second or more to make
/// again (the default scene's 32 members: 85 MB, 0.7 s), a replayed step a few milliseconds.
pub fn budget_for(world: &World) -> usize {
    let bytes = world.heap_bytes();
    let keyframes = if KEYFRAMES_IN_DEFAULT * bytes <= DEFAULT_BUDGET_BYTES {
        DEFAULT_BUDGET_BYTES
    } else {
        (KEYFRAMES_FOR_LARGE_MAPS * bytes).min(MAX_BUDGET_BYTES)
    };
    let Some(o) = world.shared_forecast() else {
        return keyframes;
    };
    let file = &world.scenario.file;
    // One when the run starts and one every `every_s` of its duration.
    let made = (file.run.duration_s / file.forecast.every_s)
        .ceil()
        .min(1e6) as usize
        + 1;
    keyframes
        .saturating_add(made.saturating_mul(o.heap_bytes()))
        .min(MAX_BUDGET_BYTES)
}

/// The first keyframe interval, steps (thinning doubles it as the run grows).
const FIRST_INTERVAL_STEPS: u64 = 2;

impl World {
    /// Bytes a copy of the World holds on the heap of its own (what copies share, the scenario,
    /// the forecast, the truth and the landmarks, is not counted: see
    /// [`World::shared_forecast`]).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let route = self
            .route
            .as_ref()
            .map_or(0, |r| size_of_val(r.cells.as_slice()));
        let events: usize = self
            .events
            .iter()
            .map(|e| std::mem::size_of::<Event>() + e.text.len())
            .sum();
        self.burn_time_s.heap_bytes()
            + self.fire_blocked.heap_bytes()
            + self.blocked.heap_bytes()
            + self.fire.heap_bytes()
            + self.smoke.as_ref().map_or(0, Smoke::heap_bytes)
            + route
            + size_of_val(self.visited.as_slice())
            + self
                .first_route
                .as_ref()
                .map_or(0, |c| size_of_val(c.as_slice()))
            + events
    }

    /// The forecast this World routes on, shared with its copies.
    pub fn shared_forecast(&self) -> Option<&Arc<crate::forecast::Outlook>> {
        self.outlook.as_ref()
    }
}

/// What the timeline keeps of every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub step: u64,
    pub time_s: f64,
    pub evacuee: Cell,
    pub outcome: Outcome,
    pub burned_cells: usize,
    pub replans: u64,
    pub p_safe: Option<f64>,
}

impl Frame {
    fn of(world: &World) -> Self {
        Self {
            step: world.steps(),
            time_s: world.time_s(),
            evacuee: world.evacuee(),
            outcome: world.outcome(),
            burned_cells: world.burned_cells,
            replans: world.replans,
            p_safe: world.p_safe(),
        }
    }
}

/// An event worth a mark on the time slider.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    pub step: u64,
    pub time_s: f64,
    pub kind: EventKind,
    pub text: String,
}

#[derive(Clone, Debug)]
struct Keyframe {
    world: World,
    /// A changed World ([`Timeline::rebase`]): the steps after it cannot be replayed from an
    /// earlier keyframe, so thinning keeps it.
    pinned: bool,
}

/// Keyframes, frames and marks of one run.
#[derive(Clone, Debug)]
pub struct Timeline {
    every_steps: u64,
    budget_bytes: usize,
    /// Sorted by step, one per step at most; the first is at step 0 or a rebase.
    keyframes: Vec<Keyframe>,
    /// One per step from the first keyframe's step to the furthest step reached.
    frames: Vec<Frame>,
    marks: Vec<Mark>,
    /// Events of the furthest World already turned into marks.
    events_seen: usize,
    /// The forecasts made on this timeline, by the step they were made at (ascending); held
    /// while a keyframe or the live World holds them.
    forecasts: Vec<(u64, Weak<Outlook>)>,
}

impl Timeline {
    /// A timeline starting at `world` (normally at step 0), kept within `budget_bytes`.
    pub fn new(world: &World, budget_bytes: usize) -> Self {
        let mut t = Self {
            every_steps: FIRST_INTERVAL_STEPS,
            budget_bytes,
            keyframes: Vec::new(),
            frames: Vec::new(),
            marks: Vec::new(),
            events_seen: 0,
            forecasts: Vec::new(),
        };
        t.rebase(world);
        t
    }

    /// Steps between the keyframes now.
    pub fn every_steps(&self) -> u64 {
        self.every_steps
    }

    /// The first step the timeline holds.
    pub fn first_step(&self) -> u64 {
        self.frames.first().map_or(0, |f| f.step)
    }

    /// The furthest step reached.
    pub fn last_step(&self) -> u64 {
        self.frames.last().map_or(0, |f| f.step)
    }

    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame of `step`, if the timeline holds it.
    pub fn frame(&self, step: u64) -> Option<&Frame> {
        let first = self.first_step();
        step.checked_sub(first)
            .and_then(|k| self.frames.get(usize::try_from(k).ok()?))
    }

    /// Road closures, re-plans and the outcome, oldest first.
    pub fn marks(&self) -> &[Mark] {
        &self.marks
    }

    /// How many keyframes are kept.
    pub fn keyframes(&self) -> usize {
        self.keyframes.len()
    }

    /// Bytes the timeline holds: its keyframes' own and each forecast they share, once.
    pub fn heap_bytes(&self) -> usize {
        let mut forecasts: Vec<*const crate::forecast::Outlook> = Vec::new();
        let mut bytes = std::mem::size_of_val(self.frames.as_slice());
        for k in &self.keyframes {
            bytes += k.world.heap_bytes();
            if let Some(o) = k.world.shared_forecast() {
                let p = Arc::as_ptr(o);
                if !forecasts.contains(&p) {
                    forecasts.push(p);
                    bytes += o.heap_bytes();
                }
            }
        }
        bytes
            + self
                .marks
                .iter()
                .map(|m| std::mem::size_of::<Mark>() + m.text.len())
                .sum::<usize>()
    }

    /// Takes in `world` after a step. Only a step past the furthest one adds to the timeline;
    /// a replayed step (after going back) is already there, the same.
    pub fn record(&mut self, world: &World) {
        if world.steps() != self.last_step() + 1 {
            // A replayed step is the run's own state: a forecast it had to make again there
            // (the one made first was let go with its keyframes) serves the next seeks.
            if (self.first_step()..=self.last_step()).contains(&world.steps()) {
                self.note_forecast(world);
            }
            return;
        }
        self.frames.push(Frame::of(world));
        self.take_marks(world);
        self.note_forecast(world);
        if world.steps().is_multiple_of(self.every_steps) || world.is_finished() {
            self.keyframes.push(Keyframe {
                world: world.clone(),
                pinned: false,
            });
            self.thin();
        }
    }

    /// `world` was changed at its step (a what-if wind, a new goal): what the timeline held
    /// after that step is dropped, and the changed World is kept as a keyframe.
    pub fn rebase(&mut self, world: &World) {
        let step = world.steps();
        if self.frames.is_empty() || step < self.first_step() {
            self.keyframes.clear();
            self.frames.clear();
        }
        self.keyframes.retain(|k| k.world.steps() < step);
        // Those made at the step or after were made before the change.
        self.forecasts.retain(|(s, _)| *s < step);
        self.note_forecast(world);
        let keep = self
            .frames
            .iter()
            .position(|f| f.step >= step)
            .unwrap_or(self.frames.len());
        self.frames.truncate(keep);
        self.frames.push(Frame::of(world));
        self.marks.retain(|m| m.step < step);
        self.events_seen = world.events().iter().take_while(|e| e.step < step).count();
        self.take_marks(world);
        self.keyframes.push(Keyframe {
            world: world.clone(),
            pinned: true,
        });
        self.thin();
    }

    /// The World at `step` (clamped to the steps held): the nearest keyframe at or before it,
    /// stepped on.
    pub fn world_at(&self, step: u64) -> Option<World> {
        let step = step.clamp(self.first_step(), self.last_step());
        let k = self
            .keyframes
            .partition_point(|k| k.world.steps() <= step)
            .checked_sub(1)?;
        let mut world = self.keyframes[k].world.clone();
        while world.steps() < step && !world.is_finished() {
            self.step_on(&mut world);
        }
        Some(world)
    }

    /// Steps `world` (a World of this timeline) one step, with the forecast its run made at
    /// that step if the timeline holds it.
    pub fn step_on(&self, world: &mut World) {
        world.offer_forecast(self.forecast_made_at(world.steps() + 1));
        world.step();
        world.offer_forecast(None);
    }

    /// The forecast made at `step`, if one was and it is still held.
    pub fn forecast_made_at(&self, step: u64) -> Option<Arc<Outlook>> {
        let k = self
            .forecasts
            .binary_search_by_key(&step, |(s, _)| *s)
            .ok()?;
        self.forecasts[k].1.upgrade()
    }

    /// Remembers the forecast `world` made at its present step, if it made one.
    fn note_forecast(&mut self, world: &World) {
        let Some(o) = world.shared_forecast() else {
            return;
        };
        if o.ensemble.t0_s() != world.time_s() || self.forecast_made_at(world.steps()).is_some() {
            return;
        }
        self.forecasts.retain(|(_, w)| w.strong_count() > 0);
        let step = world.steps();
        let at = self.forecasts.partition_point(|(s, _)| *s < step);
        self.forecasts.insert(at, (step, Arc::downgrade(o)));
    }

    fn take_marks(&mut self, world: &World) {
        let events = world.events();
        for e in events.iter().skip(self.events_seen) {
            if e.kind != EventKind::Other {
                self.marks.push(Mark {
                    step: e.step,
                    time_s: e.time_s,
                    kind: e.kind,
                    text: e.text.clone(),
                });
            }
        }
        self.events_seen = events.len();
    }

    /// Drops every other keyframe (keeping the first, the last and the pinned) while the
    /// timeline is over its budget.
    fn thin(&mut self) {
        while self.heap_bytes() > self.budget_bytes && self.keyframes.len() > 2 {
            self.every_steps *= 2;
            let every = self.every_steps;
            let last = self.keyframes.len() - 1;
            let before = self.keyframes.len();
            let mut k = 0;
            self.keyframes.retain(|kf| {
                let keep =
                    k == 0 || k == last || kf.pinned || kf.world.steps().is_multiple_of(every);
                k += 1;
                keep
            });
            if self.keyframes.len() == before && every > 1 << 20 {
                break; // only pinned keyframes are left: nothing more can go
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn assert_same_state(a: &World, b: &World, what: &str) {
        assert_eq!(a.steps(), b.steps(), "{what}: step");
        assert_eq!(a.time_s(), b.time_s(), "{what}: time");
        assert_eq!(a.burn_time_s(), b.burn_time_s(), "{what}: fire");
        assert_eq!(a.blocked(), b.blocked(), "{what}: closed cells");
        assert_eq!(a.evacuee(), b.evacuee(), "{what}: evacuee");
        assert_eq!(a.route_ahead(), b.route_ahead(), "{what}: route");
        assert_eq!(a.travelled(), b.travelled(), "{what}: path");
        assert_eq!(a.outcome(), b.outcome(), "{what}: outcome");
        assert_eq!(a.events().len(), b.events().len(), "{what}: events");
        assert_eq!(
            a.smoke().map(|s| s.particles().to_vec()),
            b.smoke().map(|s| s.particles().to_vec()),
            "{what}: smoke"
        );
        assert_eq!(a.summary(), b.summary(), "{what}: summary");
    }

    /// Scrubbing back and forth reaches the state of a fresh run at each step, under a budget
    /// small enough to force thinning.
    #[test]
    fn scrubbing_reaches_the_state_of_a_fresh_run() {
        let s = Scenario::default_scene().expect("default scene");
        let mut world = World::new(s.clone()).expect("world");
        let budget = 3 * world.heap_bytes() + (8 << 20);
        let mut timeline = Timeline::new(&world, budget);
        let mut fresh: Vec<World> = vec![world.clone()];
        for _ in 0..40 {
            world.step();
            timeline.record(&world);
            fresh.push(world.clone());
            if world.is_finished() {
                break;
            }
        }
        assert!(timeline.every_steps() > FIRST_INTERVAL_STEPS, "thinned");
        assert!(timeline.heap_bytes() <= budget, "{}", timeline.heap_bytes());
        for step in [37u64, 3, 0, 22, 23, 1, 40] {
            let want = &fresh[step.min(fresh.len() as u64 - 1) as usize];
            let got = timeline.world_at(step).expect("a keyframe");
            assert_same_state(&got, want, &format!("step {step}"));
            let f = timeline.frame(got.steps()).expect("frame");
            assert_eq!((f.evacuee, f.step), (want.evacuee(), want.steps()));
        }
        // Marks: the first re-plan at least, each at the step its event was logged.
        assert!(!timeline.marks().is_empty());
        for m in timeline.marks() {
            assert!(
                fresh[m.step as usize]
                    .events()
                    .iter()
                    .any(|e| e.text == m.text)
            );
        }
    }

    /// The default scene under the robust planner with 4 members, a forecast every third step
    /// (keyframes start every second: replays cross forecast steps).
    fn robust_scene() -> Scenario {
        let mut s = Scenario::default_scene().expect("default scene");
        s.file.planner.kind = crate::plan::PlannerKind::Robust;
        s.file.forecast.members = 4;
        s.file.forecast.every_s = 3.0 * s.file.run.step_s;
        s
    }

    /// A robust run replayed from its keyframes takes the very forecasts its run made (none is
    /// made again) and reaches the same states; after a change, the forecasts the run made
    /// before it at later steps are not taken.
    #[test]
    fn scrubbing_a_robust_run_makes_no_forecast_again() {
        let mut s = robust_scene();
        let mut world = World::new(s.clone()).expect("world");
        // Room for the forecasts besides the keyframes (none on the default planner).
        let budget = budget_for(&world);
        assert!(
            budget > DEFAULT_BUDGET_BYTES && budget <= MAX_BUDGET_BYTES,
            "{budget}"
        );
        s.file.planner.kind = crate::plan::PlannerKind::Optimal;
        let optimal = World::new(s).expect("world");
        assert_eq!(budget_for(&optimal), DEFAULT_BUDGET_BYTES);
        let mut timeline = Timeline::new(&world, budget);
        let mut fresh: Vec<World> = vec![world.clone()];
        for _ in 0..13 {
            timeline.step_on(&mut world);
            timeline.record(&world);
            fresh.push(world.clone());
        }
        // Steps 3 and 9, replayed from the keyframes at 2 and 8, each cross a forecast step.
        assert!(!world.is_finished(), "the run lasts the test");
        assert_eq!(timeline.every_steps(), FIRST_INTERVAL_STEPS);
        let same_forecast = |a: &World, b: &World| match (a.shared_forecast(), b.shared_forecast())
        {
            (Some(x), Some(y)) => Arc::ptr_eq(x, y),
            _ => false,
        };
        for step in [9u64, 13, 3, 7, 6, 0] {
            let want = &fresh[step as usize];
            let got = timeline.world_at(step).expect("a keyframe");
            assert_same_state(&got, want, &format!("step {step}"));
            assert!(same_forecast(&got, want), "step {step}: the run's forecast");
        }
        // Every forecast the run made is held (by a keyframe or the live World).
        let made: Vec<u64> = (0..=13)
            .filter(|&k| timeline.forecast_made_at(k).is_some())
            .collect();
        assert_eq!(made, [0, 3, 6, 9, 12]);

        // A new wind at step 9 (and with it a new forecast there): from then on the run's own,
        // its forecast at step 12 too, not the one made there before the change.
        let mut changed = timeline.world_at(9).expect("step 9");
        changed.set_wind(crate::weather::Wind {
            speed_mps: 7.0,
            from_deg: 90.0,
        });
        timeline.rebase(&changed);
        let mut own = vec![changed.clone()];
        for _ in 0..3 {
            let mut next = own[own.len() - 1].clone();
            timeline.step_on(&mut next);
            timeline.record(&next);
            own.push(next);
        }
        let at_12 = &own[3];
        assert_eq!(at_12.steps(), 12);
        assert_eq!(
            at_12.outlook().map(|o| o.ensemble.t0_s()),
            Some(at_12.time_s())
        );
        assert!(
            !same_forecast(at_12, &fresh[12]),
            "made anew after the change"
        );
        let got = timeline.world_at(12).expect("step 12");
        assert_same_state(&got, at_12, "after the change");
        assert!(same_forecast(&got, at_12));
        // Before it, the run as it was.
        let got = timeline.world_at(8).expect("step 8");
        assert_same_state(&got, &fresh[8], "before the change");
        assert!(same_forecast(&got, &fresh[8]));
    }

    /// A forecast a replay had to make again (the run's own was let go with its keyframes) is
    /// kept for the next seeks once the replayed World is recorded, as the worker does.
    #[test]
    fn a_forecast_made_again_in_a_replay_serves_the_next_seek() {
        let mut world = World::new(robust_scene()).expect("world");
        let forecast = world.shared_forecast().map_or(0, |o| o.heap_bytes());
        // Room for about two keyframes with their forecasts: thinning lets the others go.
        let mut timeline = Timeline::new(&world, 2 * (world.heap_bytes() + forecast));
        for _ in 0..13 {
            timeline.step_on(&mut world);
            timeline.record(&world);
        }
        let step = [3u64, 6, 9]
            .into_iter()
            .find(|&k| timeline.forecast_made_at(k).is_none())
            .expect("a forecast let go");
        let replayed = timeline.world_at(step).expect("a keyframe");
        let made = replayed.shared_forecast().expect("a forecast").clone();
        assert_eq!(made.ensemble.t0_s(), replayed.time_s(), "made at the step");
        timeline.record(&replayed);
        let kept = timeline.forecast_made_at(step).expect("kept");
        assert!(Arc::ptr_eq(&kept, &made));
        let again = timeline.world_at(step).expect("a keyframe");
        assert!(
            again
                .shared_forecast()
                .is_some_and(|o| Arc::ptr_eq(o, &made))
        );
    }

    /// A what-if wind at step 10 is in every state after it, and scrubbing before it gives
    /// the run without it.
    #[test]
    fn a_change_during_the_run_is_kept_by_a_rebase() {
        let s = Scenario::default_scene().expect("default scene");
        let mut world = World::new(s).expect("world");
        let mut timeline = Timeline::new(&world, DEFAULT_BUDGET_BYTES);
        for _ in 0..12 {
            world.step();
            timeline.record(&world);
        }
        let before = timeline.world_at(5).expect("step 5");
        // Back to step 10, and a new wind there.
        let mut changed = timeline.world_at(10).expect("step 10");
        changed.set_wind(crate::weather::Wind {
            speed_mps: 6.0,
            from_deg: 90.0,
        });
        timeline.rebase(&changed);
        assert_eq!(timeline.last_step(), 10);
        let mut own = changed.clone();
        for _ in 0..6 {
            own.step();
            timeline.record(&own);
        }
        assert_same_state(
            &timeline.world_at(16).expect("16"),
            &own,
            "after the change",
        );
        assert_eq!(timeline.world_at(16).expect("16").wind(), own.wind());
        assert_same_state(
            &timeline.world_at(5).expect("5"),
            &before,
            "before the change",
        );
    }
}
