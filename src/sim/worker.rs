//! A [`World`] stepping on a thread of its own, driven by commands, publishing snapshots.
//!
//! The app sends [`Command`]s (play, step, set the wind, move the goal, start over) and draws
//! the latest [`Snapshot`]; it never waits on a step. The worker keeps one snapshot slot: a
//! snapshot not yet taken is replaced by the next (its samples carried over), so a slow viewer
//! never piles up copies of the world, and a slow step never holds up a frame.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::World;
use super::timeline::{Mark, Timeline, budget_for};
use crate::grid::Cell;
use crate::scenario::Scenario;
use crate::weather::Wind;

/// What the worker is asked to do.
#[derive(Debug)]
pub enum Command {
    /// Step at `steps_per_s` until paused or the run ends.
    Play {
        steps_per_s: f32,
    },
    Pause,
    /// One step now.
    Step,
    SetWind(Wind),
    SetGoal(Cell),
    /// Route to any of these from now on (never empty; the first is the goal).
    SetExits(Vec<Cell>),
    /// Go back (or forward, up to the furthest step reached) to this step: the run's state
    /// there, replayed from the timeline; playing pauses.
    Seek(u64),
    /// Start over from t = 0 on `scenario` (with a what-if wind from the start, if given).
    Restart {
        scenario: Arc<Scenario>,
        wind: Option<Wind>,
    },
}

/// One point of the metrics plot, taken after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSample {
    pub time_s: f64,
    pub route_cost: f64,
    pub travel_time_ahead_s: f64,
}

/// What the worker publishes after each change.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub world: Arc<World>,
    /// Counts restarts: a snapshot of an older run is one the viewer may drop.
    pub run: u64,
    /// Wall time of the last step, ms.
    pub last_step_ms: Option<f64>,
    /// Samples of the steps since the previous snapshot that was taken, oldest first.
    pub samples: Vec<StepSample>,
    /// Set when a restart failed (the run before it goes on).
    pub error: Option<String>,
    /// What the time slider shows.
    pub timeline: TimelineInfo,
}

/// The run's timeline as the time slider shows it.
#[derive(Clone, Debug, Default)]
pub struct TimelineInfo {
    /// The steps one can go to.
    pub first_step: u64,
    pub last_step: u64,
    /// Steps between keyframes (the most a seek steps on, plus one).
    pub every_steps: u64,
    /// The keyframes' memory, bytes.
    pub heap_bytes: usize,
    /// Road closures, re-plans and the outcome.
    pub marks: Vec<Mark>,
    /// Wall time of the last seek, ms.
    pub last_seek_ms: Option<f64>,
}

/// Settings for tests and benchmarks of what the viewer does while a step is slow.
#[derive(Clone, Copy, Debug, Default)]
pub struct WorkerOptions {
    /// Added to every step's wall time (a stand-in for a huge map's step).
    pub extra_step_delay: Duration,
    /// Threads the World's parallel work (forecast members, robust searches) may use; `None`:
    /// [`default_threads`].
    pub threads: Option<usize>,
}

/// Threads the worker's World uses by default: one fewer than the machine has, at least one,
/// so that a forecast leaves a core to the UI thread (and, on a software GPU, to the
/// rasteriser) instead of slowing every frame.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .saturating_sub(1)
        .max(1)
}

/// The handle the viewer keeps.
pub struct Worker {
    commands: Sender<Command>,
    slot: Arc<Mutex<Option<Snapshot>>>,
    /// Commands sent and not yet carried out and published.
    pending: Arc<AtomicUsize>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the worker on `world`.
    pub fn spawn(world: World, options: WorkerOptions) -> std::io::Result<Self> {
        let (tx, rx) = mpsc::channel();
        let slot = Arc::new(Mutex::new(None));
        let pending = Arc::new(AtomicUsize::new(0));
        let state = Loop {
            timeline: Timeline::new(&world, budget_for(&world)),
            last_seek_ms: None,
            world,
            run: 0,
            commands: rx,
            slot: Arc::clone(&slot),
            pending: Arc::clone(&pending),
            playing: None,
            options,
            last_step_ms: None,
            pending_samples: Vec::new(),
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads.unwrap_or_else(default_threads))
            .thread_name(|i| format!("emberpath world {i}"))
            .build()
            .map_err(std::io::Error::other)?;
        // The loop runs on the pool, so that the World's rayon work stays on its threads.
        let thread = std::thread::Builder::new()
            .name("emberpath world".into())
            .spawn(move || pool.install(move || state.run()))?;
        Ok(Self {
            commands: tx,
            slot,
            pending,
            thread: Some(thread),
        })
    }

    /// Sends a command; false when the worker has stopped.
    pub fn send(&self, command: Command) -> bool {
        self.pending.fetch_add(1, Ordering::SeqCst);
        let sent = self.commands.send(command).is_ok();
        if !sent {
            self.pending.fetch_sub(1, Ordering::SeqCst);
        }
        sent
    }

    /// The newest snapshot since the last call, if any; never waits for the worker.
    pub fn take_latest(&self) -> Option<Snapshot> {
        match self.slot.try_lock() {
            Ok(mut slot) => slot.take(),
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner().take(),
            // The worker is swapping a snapshot in: take it next frame.
            Err(std::sync::TryLockError::WouldBlock) => None,
        }
    }

    /// The newest snapshot since the last take, waiting for the slot if the worker holds it
    /// (for [`Worker::wait_idle`]'s callers; the viewer uses [`Worker::take_latest`]).
    pub fn take_latest_waiting(&self) -> Option<Snapshot> {
        self.slot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }

    /// Whether a command is still being carried out (a step in progress, a restart).
    pub fn is_busy(&self) -> bool {
        self.pending.load(Ordering::SeqCst) > 0
    }

    /// Waits until every command sent so far is carried out (tests, scripted screenshots).
    pub fn wait_idle(&self, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        while self.is_busy() {
            if Instant::now() > until {
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        true
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the channel ends the loop after the step in progress.
        let (tx, _) = mpsc::channel();
        drop(std::mem::replace(&mut self.commands, tx));
        if let Some(t) = self.thread.take() {
            t.join().ok();
        }
    }
}

/// The worker's side.
struct Loop {
    world: World,
    timeline: Timeline,
    last_seek_ms: Option<f64>,
    run: u64,
    commands: Receiver<Command>,
    slot: Arc<Mutex<Option<Snapshot>>>,
    pending: Arc<AtomicUsize>,
    /// Steps per second while playing.
    playing: Option<f32>,
    options: WorkerOptions,
    last_step_ms: Option<f64>,
    pending_samples: Vec<StepSample>,
}

impl Loop {
    fn run(mut self) {
        let mut next_step = Instant::now();
        loop {
            let command = match self.playing {
                Some(_) if !self.world.is_finished() => {
                    match self
                        .commands
                        .recv_timeout(next_step.saturating_duration_since(Instant::now()))
                    {
                        Ok(c) => Some(c),
                        Err(RecvTimeoutError::Timeout) => None,
                        Err(RecvTimeoutError::Disconnected) => return,
                    }
                }
                _ => match self.commands.recv() {
                    Ok(c) => Some(c),
                    Err(_) => return,
                },
            };
            match command {
                Some(c) => {
                    let error = self.apply(c, &mut next_step);
                    self.publish(error);
                    self.pending.fetch_sub(1, Ordering::SeqCst);
                }
                None => {
                    if let Some(rate) = self.playing {
                        next_step = Instant::now() + Duration::from_secs_f32(1.0 / rate.max(0.1));
                    }
                    self.step();
                    self.publish(None);
                }
            }
        }
    }

    fn apply(&mut self, command: Command, next_step: &mut Instant) -> Option<String> {
        match command {
            Command::Play { steps_per_s } => {
                if self.playing.is_none() {
                    *next_step = Instant::now();
                }
                self.playing = Some(steps_per_s);
            }
            Command::Pause => self.playing = None,
            Command::Step => self.step(),
            Command::SetWind(wind) => {
                self.world.set_wind(wind);
                self.timeline.rebase(&self.world);
            }
            Command::SetGoal(goal) => {
                self.world.set_goal(goal);
                self.timeline.rebase(&self.world);
            }
            Command::SetExits(exits) => {
                self.world.set_exits(exits);
                self.timeline.rebase(&self.world);
            }
            Command::Seek(step) => {
                let timer = Instant::now();
                if let Some(world) = self.timeline.world_at(step) {
                    self.world = world;
                }
                self.playing = None;
                self.last_seek_ms = Some(timer.elapsed().as_secs_f64() * 1e3);
            }
            Command::Restart { scenario, wind } => match World::new(scenario) {
                Ok(mut world) => {
                    if let Some(w) = wind {
                        world.set_wind(w);
                    }
                    self.timeline = Timeline::new(&world, budget_for(&world));
                    self.last_seek_ms = None;
                    self.world = world;
                    self.run += 1;
                    self.last_step_ms = None;
                    self.pending_samples.clear();
                }
                Err(e) => return Some(format!("cannot start: {e}")),
            },
        }
        None
    }

    fn step(&mut self) {
        if self.world.is_finished() {
            return;
        }
        let timer = Instant::now();
        self.timeline.step_on(&mut self.world);
        self.timeline.record(&self.world);
        if !self.options.extra_step_delay.is_zero() {
            std::thread::sleep(self.options.extra_step_delay);
        }
        self.last_step_ms = Some(timer.elapsed().as_secs_f64() * 1e3);
        if let Some(r) = self.world.route() {
            self.pending_samples.push(StepSample {
                time_s: self.world.time_s(),
                route_cost: r.cost,
                travel_time_ahead_s: self.world.travel_time_ahead_s(),
            });
        }
    }

    /// Puts a copy of the world in the slot (the copy is made before the lock is taken).
    fn publish(&mut self, error: Option<String>) {
        let world = Arc::new(self.world.clone());
        let mut slot = self.slot.lock().unwrap_or_else(PoisonError::into_inner);
        let mut samples = match slot.take() {
            // Not taken yet: its samples still belong to the viewer.
            Some(old) if old.run == self.run => old.samples,
            _ => Vec::new(),
        };
        samples.append(&mut self.pending_samples);
        *slot = Some(Snapshot {
            world,
            run: self.run,
            last_step_ms: self.last_step_ms,
            samples,
            error,
            timeline: TimelineInfo {
                first_step: self.timeline.first_step(),
                last_step: self.timeline.last_step(),
                every_steps: self.timeline.every_steps(),
                heap_bytes: self.timeline.heap_bytes(),
                marks: self.timeline.marks().to_vec(),
                last_seek_ms: self.last_seek_ms,
            },
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        let text = r#"
            [map]
            kind = "generated"
            size = 128
            [run]
            step_s = 30.0
            duration_s = 600.0
        "#;
        let s = Scenario::from_toml(text, std::path::Path::new("worker.toml")).expect("scenario");
        World::new(s).expect("world")
    }

    /// A robust World on a worker limited to one thread steps as the same World stepped here:
    /// the forecast inside does not depend on the threads it gets.
    #[test]
    fn a_one_thread_worker_steps_a_robust_world_as_it_steps_here() {
        let mut s = world().scenario().clone();
        s.file.planner.kind = crate::PlannerKind::Robust;
        s.file.forecast.members = 4;
        s.file.forecast.every_s = 60.0;
        let mut own = World::new(s.clone()).expect("world");
        let options = WorkerOptions {
            threads: Some(1),
            ..WorkerOptions::default()
        };
        let worker = Worker::spawn(World::new(s).expect("world"), options).expect("spawn");
        for _ in 0..4 {
            worker.send(Command::Step);
            own.step();
        }
        assert!(worker.wait_idle(Duration::from_secs(60)));
        let snap = worker.take_latest().expect("a snapshot");
        assert_eq!(snap.world.steps(), 4);
        assert_eq!(snap.world.route_ahead(), own.route_ahead());
        assert_eq!(snap.world.p_safe(), own.p_safe());
        assert!(own.p_safe().is_some(), "a robust run rates its route");
        assert!(default_threads() >= 1);
    }

    #[test]
    fn steps_and_commands_arrive_as_snapshots() {
        let worker = Worker::spawn(world(), WorkerOptions::default()).expect("spawn");
        assert!(worker.send(Command::Step));
        assert!(worker.send(Command::Step));
        assert!(worker.wait_idle(Duration::from_secs(20)));
        let snap = worker.take_latest().expect("a snapshot");
        assert_eq!(snap.world.steps(), 2);
        assert_eq!(
            snap.samples.len(),
            2,
            "both steps' samples, though one snapshot"
        );
        assert!(worker.take_latest().is_none(), "taken");
        let wind = Wind {
            speed_mps: 7.0,
            from_deg: 90.0,
        };
        worker.send(Command::SetWind(wind));
        worker.wait_idle(Duration::from_secs(20));
        let snap = worker.take_latest().expect("a snapshot");
        assert_eq!(snap.world.wind(), wind);
        // The same steps on a World of our own give the same state.
        let mut own = world();
        own.step();
        own.step();
        own.set_wind(wind);
        assert_eq!(own.burn_time_s(), snap.world.burn_time_s());
        assert_eq!(own.evacuee(), snap.world.evacuee());
    }

    /// Going back to a step shows the run's state there, and stepping on from it goes the way
    /// the run went.
    #[test]
    fn a_seek_goes_back_to_the_run_as_it_was() {
        let worker = Worker::spawn(world(), WorkerOptions::default()).expect("spawn");
        for _ in 0..9 {
            worker.send(Command::Step);
        }
        worker.send(Command::Seek(4));
        assert!(worker.wait_idle(Duration::from_secs(60)));
        let snap = worker.take_latest().expect("a snapshot");
        assert_eq!(snap.world.steps(), 4);
        assert_eq!((snap.timeline.first_step, snap.timeline.last_step), (0, 9));
        assert!(snap.timeline.heap_bytes > 0 && snap.timeline.last_seek_ms.is_some());
        let mut own = world();
        for _ in 0..4 {
            own.step();
        }
        assert_eq!(own.burn_time_s(), snap.world.burn_time_s());
        assert_eq!(own.travelled(), snap.world.travelled());
        worker.send(Command::Step);
        own.step();
        assert!(worker.wait_idle(Duration::from_secs(60)));
        let snap = worker.take_latest().expect("a snapshot");
        assert_eq!(snap.world.steps(), 5);
        assert_eq!(own.burn_time_s(), snap.world.burn_time_s());
        assert_eq!(snap.timeline.last_step, 9, "the steps ahead are kept");
    }

    #[test]
    fn a_slow_step_does_not_hold_up_the_viewer() {
        let options = WorkerOptions {
            extra_step_delay: Duration::from_millis(800),
            ..WorkerOptions::default()
        };
        let worker = Worker::spawn(world(), options).expect("spawn");
        worker.send(Command::Step);
        // While the step runs the viewer finds nothing new and is told the worker is busy.
        std::thread::sleep(Duration::from_millis(50));
        assert!(worker.is_busy());
        assert!(worker.take_latest().is_none());
        assert!(worker.wait_idle(Duration::from_secs(20)));
        assert_eq!(worker.take_latest().expect("snapshot").world.steps(), 1);
    }

    #[test]
    fn play_paces_steps_and_pause_stops_them() {
        let worker = Worker::spawn(world(), WorkerOptions::default()).expect("spawn");
        worker.send(Command::Play { steps_per_s: 200.0 });
        let until = Instant::now() + Duration::from_secs(20);
        let mut steps = 0;
        while steps < 5 && Instant::now() < until {
            if let Some(s) = worker.take_latest() {
                steps = s.world.steps();
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(steps >= 5, "{steps}");
        worker.send(Command::Pause);
        worker.wait_idle(Duration::from_secs(20));
        let paused_at = worker.take_latest().map_or(steps, |s| s.world.steps());
        std::thread::sleep(Duration::from_millis(100));
        assert!(
            worker
                .take_latest()
                .is_none_or(|s| s.world.steps() == paused_at)
        );
    }

    #[test]
    fn a_restart_begins_a_new_run() {
        let w = world();
        let scenario = Arc::clone(w.scenario_arc());
        let worker = Worker::spawn(w, WorkerOptions::default()).expect("spawn");
        worker.send(Command::Step);
        worker.send(Command::Restart {
            scenario,
            wind: None,
        });
        worker.wait_idle(Duration::from_secs(20));
        let snap = worker.take_latest().expect("snapshot");
        assert_eq!((snap.run, snap.world.steps()), (1, 0));
        assert!(snap.samples.is_empty(), "the old run's samples are dropped");
    }
}
