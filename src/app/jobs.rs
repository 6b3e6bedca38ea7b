//! Recording a whole run (to an .rrd file, or streamed to a spawned viewer) or exporting it as
//! an animated GIF replays it from the start, which takes seconds: it runs on a thread of its
//! own, and reports its progress.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;

use crate::record::{Recorder, Sink};
use crate::sim::World;

/// A replay of the whole run into Rerun, on its own thread so the UI keeps drawing.
struct Job {
    what: &'static str,
    /// Simulated seconds replayed so far (f64 bits), for the progress bar.
    done_s: Arc<AtomicU64>,
    duration_s: f64,
    result: mpsc::Receiver<String>,
}

/// How far the running job has come.
#[derive(Clone, Copy, Debug)]
pub(super) struct JobProgress {
    pub what: &'static str,
    pub done_s: f64,
    pub duration_s: f64,
}

/// At most one job at a time.
#[derive(Default)]
pub(super) struct Jobs {
    job: Option<Job>,
}

impl Jobs {
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// Replays `world`'s run from the start as an animated GIF at `path`, every step a frame,
    /// drawn as `look` on an offscreen GPU of the job's own; the message for the status line.
    pub fn start_animation(
        &mut self,
        world: &World,
        path: std::path::PathBuf,
        look: crate::render::animation::Look,
    ) -> String {
        self.spawn("exporting", world, move |world, progress| {
            animate_into(world, &path, &look, progress)
        })
    }

    /// Replays `world`'s run (its scenario and weather, what-if included) from the start into
    /// `sink` on a thread of its own; the message for the status line.
    pub fn start(&mut self, what: &'static str, sink: Sink, world: &World) -> String {
        self.spawn(what, world, move |world, progress| {
            replay_into(world, &sink, progress)
        })
    }

    /// Runs `job` on a fresh replay of `world`'s run, on a thread of its own.
    fn spawn(
        &mut self,
        what: &'static str,
        world: &World,
        job: impl FnOnce(World, &AtomicU64) -> String + Send + 'static,
    ) -> String {
        let scenario = Arc::clone(world.scenario_arc());
        let weather = world.weather().clone();
        let duration_s = scenario.file.run.duration_s;
        let done_s = Arc::new(AtomicU64::new(0f64.to_bits()));
        let (tx, rx) = mpsc::channel();
        let progress = Arc::clone(&done_s);
        // No waking needed: the progress bar asks for frame after frame while the job runs.
        let spawned = std::thread::Builder::new()
            .name(format!("emberpath {what}"))
            .spawn(move || {
                let message = match World::with_weather(scenario, weather) {
                    Ok(world) => job(world, &progress),
                    Err(e) => format!("cannot replay the run: {e}"),
                };
                tx.send(message).ok();
            });
        match spawned {
            Ok(_) => {
                self.job = Some(Job {
                    what,
                    done_s,
                    duration_s,
                    result: rx,
                });
                format!("{what} the run…")
            }
            Err(e) => format!("could not start {what}: {e}"),
        }
    }

    /// A finished job's message.
    pub fn poll(&mut self) -> Option<String> {
        let job = self.job.as_ref()?;
        let message = match job.result.try_recv() {
            Ok(message) => message,
            Err(mpsc::TryRecvError::Empty) => return None,
            Err(mpsc::TryRecvError::Disconnected) => {
                format!("{} stopped without a result", job.what)
            }
        };
        self.job = None;
        Some(message)
    }

    pub fn progress(&self) -> Option<JobProgress> {
        self.job.as_ref().map(|job| JobProgress {
            what: job.what,
            done_s: f64::from_bits(job.done_s.load(Ordering::Relaxed)),
            duration_s: job.duration_s,
        })
    }
}

/// Steps `replay` to its end into `sink`; the message for the status line.
fn replay_into(mut replay: World, sink: &Sink, done_s: &AtomicU64) -> String {
    let mut recorder = match Recorder::open(sink, &replay) {
        Ok(r) => r,
        Err(e) => return e.to_string(),
    };
    while !replay.is_finished() {
        replay.step();
        done_s.store(replay.time_s().to_bits(), Ordering::Relaxed);
        if let Err(e) = recorder.log_step(&replay) {
            return e.to_string();
        }
    }
    let steps = replay.steps();
    match (recorder.finish(), sink) {
        (Ok(()), Sink::File(path)) => format!("recorded {steps} steps to {}", path.display()),
        (Ok(()), _) => format!("streamed {steps} steps to the Rerun viewer"),
        (Err(e), _) => e.to_string(),
    }
}

/// Steps `replay` to its end, a GIF frame a step, into `path` (under a temporary name until
/// complete); the message for the status line.
fn animate_into(
    mut replay: World,
    path: &std::path::Path,
    look: &crate::render::animation::Look,
    done_s: &AtomicU64,
) -> String {
    use crate::render::animation::{AnimationFormat, AnimationWriter, write_run};
    // The run's end is found first: the frame count goes in the file's header.
    let mut probe = replay.clone();
    while !probe.is_finished() {
        probe.step();
    }
    let steps: Vec<u64> = (replay.steps()..=probe.steps()).collect();
    drop(probe);
    let result = (|| -> Result<(), String> {
        let gpu = crate::render::offscreen::Gpu::new().map_err(|e| e.to_string())?;
        let mut renderer =
            crate::render::Renderer::new(&gpu.device, crate::render::offscreen::COLOR_FORMAT);
        let mut out = crate::io::PendingFile::create(path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let writer = AnimationWriter::new(
            out.file(),
            AnimationFormat::Gif,
            look.size_px,
            steps.len() as u32,
            10.0,
        )
        .map_err(|e| e.to_string())?;
        let step_s = replay.scenario().file.run.step_s;
        write_run(
            &gpu,
            &mut renderer,
            &mut replay,
            &steps,
            look,
            writer,
            |k| {
                done_s.store((steps[k] as f64 * step_s).to_bits(), Ordering::Relaxed);
            },
        )
        .map_err(|e| e.to_string())?;
        out.commit()
            .map_err(|e| format!("writing {}: {e}", path.display()))
    })();
    match result {
        Ok(()) => format!("exported {} frames to {}", steps.len(), path.display()),
        Err(e) => format!("export failed: {e}"),
    }
}
