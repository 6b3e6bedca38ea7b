//! The firebrands of one arrival-time search, drawn on a thread beside it.
//!
//! Drawing where a burning cell's firebrands land (a seeded generator per cell, a Poisson
//! count, a lognormal flight each) costs as much as the search's own work where crowns burn.
//! It need not be done at once: every spot fire waits at least the ignition delay after its
//! cell caught fire, so the search hands lofted cells over in batches and goes on taking cells
//! out until the next one it would take is due that late; only then does it wait for the spot
//! fires and queue them. Each cell's draws are its own, so the spot fires are those the search
//! would light drawing them itself, and no spot fire comes after a later cell was taken out.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::Scope;

use crate::fire::firebrands::{EmberSampler, JumpsByClass, Lofted};

/// Lofted cells per batch handed over (each 56 bytes).
const BATCH: usize = 256;
/// Below this least delay (s) batching gains nothing: the cells are drawn in turn, here.
const MIN_USEFUL_DELAY_S: f64 = 1.0;
/// Slack (s) on the due time, for the rounding of times into heap keys.
const SLACK_S: f64 = 1e-3;

/// Spot fires drawn, per batch: (cell index, ignition time s), and firebrands that landed.
type Drawn = (Vec<(u32, f64)>, usize);

struct Worker {
    jobs: Sender<Vec<Lofted>>,
    drawn: Receiver<Drawn>,
    in_flight: usize,
}

/// Lofted cells whose spot fires are not yet queued.
pub(crate) struct EmberQueue {
    sampler: EmberSampler,
    batch: Vec<Lofted>,
    /// When the oldest cell handed over and not yet drawn back caught fire, s (∞: none).
    oldest_s: f64,
    /// When the oldest cell of `batch` caught fire, s (∞: none).
    batch_oldest_s: f64,
    worker: Option<Worker>,
    /// Firebrands that landed on the map and lit, so far.
    landed: usize,
    /// The classes' jumps, for the cells drawn here.
    jumps: JumpsByClass,
    scratch: Vec<(f64, f64, f64)>,
}

impl EmberQueue {
    pub(crate) fn new(sampler: EmberSampler) -> Self {
        Self {
            sampler,
            batch: Vec::with_capacity(BATCH),
            oldest_s: f64::INFINITY,
            batch_oldest_s: f64::INFINITY,
            worker: None,
            landed: 0,
            jumps: JumpsByClass::default(),
            scratch: Vec::new(),
        }
    }

    fn beside(&self) -> bool {
        self.sampler.min_delay_s() >= MIN_USEFUL_DELAY_S
    }

    /// Hands over a burning cell's firebrands (cells come in order of the time they caught
    /// fire), starting the thread beside on the first batch.
    pub(crate) fn push<'scope>(&mut self, scope: &'scope Scope<'scope, '_>, job: Lofted) {
        self.oldest_s = self.oldest_s.min(job.t_s);
        self.batch_oldest_s = self.batch_oldest_s.min(job.t_s);
        self.batch.push(job);
        if self.batch.len() >= BATCH && self.beside() {
            self.hand_over(scope);
        }
    }

    /// Hands a batch not yet full over to the thread beside once half the least delay has
    /// passed since its oldest cell caught fire (`next_s`: as for [`Self::due`]), so that its
    /// spot fires are drawn by the time they are due instead of while the search waits. The
    /// draws are the same whichever batch a cell goes in.
    pub(crate) fn hand_over_early<'scope>(
        &mut self,
        scope: &'scope Scope<'scope, '_>,
        next_s: Option<f64>,
    ) {
        if !self.batch.is_empty()
            && self.beside()
            && next_s.is_none_or(|t| t >= self.batch_oldest_s + 0.5 * self.sampler.min_delay_s())
        {
            self.hand_over(scope);
        }
    }

    fn hand_over<'scope>(&mut self, scope: &'scope Scope<'scope, '_>) {
        let jobs = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        let worker = self
            .worker
            .get_or_insert_with(|| spawn(scope, self.sampler));
        if let Err(back) = worker.jobs.send(jobs) {
            // The thread is gone (it panicked, which the scope reports): draw them here.
            self.batch = back.0;
        } else {
            worker.in_flight += 1;
            self.batch_oldest_s = f64::INFINITY;
        }
    }

    pub(crate) fn due(&self, next_s: Option<f64>) -> bool {
        self.due_from(self.oldest_s, next_s)
    }

    /// Whether a cell that caught fire at `oldest_s` may light spot fires due before (or at)
    /// `next_s` (as [`Self::due`], for cells not yet handed over).
    pub(crate) fn due_from(&self, oldest_s: f64, next_s: Option<f64>) -> bool {
        oldest_s.is_finite()
            && next_s.is_none_or(|t| t >= oldest_s + self.sampler.min_delay_s() - SLACK_S)
    }

    /// Every spot fire of the cells handed over, onto `out` (cleared first).
    pub(crate) fn drain(&mut self, out: &mut Vec<(u32, f64)>) {
        out.clear();
        if let Some(worker) = &mut self.worker {
            // The part batch goes beside too, last (so the spot fires come in the same order),
            // so that only that thread keeps the classes' jumps.
            if !self.batch.is_empty() {
                let jobs = std::mem::take(&mut self.batch);
                match worker.jobs.send(jobs) {
                    Ok(()) => worker.in_flight += 1,
                    Err(back) => self.batch = back.0,
                }
            }
            while worker.in_flight > 0 {
                let Ok((spots, landed)) = worker.drawn.recv() else {
                    break;
                };
                worker.in_flight -= 1;
                out.extend_from_slice(&spots);
                self.landed += landed;
            }
        }
        for job in self.batch.drain(..) {
            self.landed += self
                .sampler
                .land(&job, &mut self.jumps, &mut self.scratch, out);
        }
        self.oldest_s = f64::INFINITY;
        self.batch_oldest_s = f64::INFINITY;
    }

    /// Firebrands that landed on the map and lit (whether or not the fire had got there first).
    pub(crate) fn landed(&self) -> usize {
        self.landed
    }
}

fn spawn<'scope>(scope: &'scope Scope<'scope, '_>, sampler: EmberSampler) -> Worker {
    let (jobs, job_rx) = channel::<Vec<Lofted>>();
    let (drawn_tx, drawn) = channel::<Drawn>();
    scope.spawn(move || {
        let mut scratch = Vec::new();
        let mut jumps = JumpsByClass::default();
        for batch in job_rx {
            let mut spots = Vec::new();
            let landed = batch
                .iter()
                .map(|job| sampler.land(job, &mut jumps, &mut scratch, &mut spots))
                .sum();
            if drawn_tx.send((spots, landed)).is_err() {
                break;
            }
        }
    });
    Worker {
        jobs,
        drawn,
        in_flight: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fire::firebrands::{Firebrands, Lofting, SpotParams};

    fn sampler(ignition_delay_s: f64) -> EmberSampler {
        EmberSampler {
            brands: Firebrands {
                params: SpotParams {
                    ignition_delay_s,
                    ..SpotParams::default()
                },
                wind_heading_rad: 1.0,
                wind20_mps: 8.0,
                fine_moisture: 0.04,
                cell_area_m2: 900.0,
                seed: 11,
            },
            width: 200,
            height: 200,
            cell_size_m: 30.0,
            not_before_s: 50.0,
        }
    }

    fn jobs() -> Vec<Lofted> {
        (0..3 * BATCH as u32 + 17)
            .map(|k| Lofted {
                cell: 20_100 + k * 7,
                t_s: f64::from(k),
                class: k % 5,
                lofting: Lofting {
                    fireline_kw_per_m: 5_000.0 + 3_000.0 * f64::from(k % 5),
                    heat_per_area_kj_per_m2: 40_000.0,
                    flame_length_m: 8.0 + f64::from(k % 5),
                    cover_height_m: 15.0,
                },
            })
            .collect()
    }

    /// Handed over in batches to the thread beside, the cells light the spot fires they light
    /// drawn in turn here, in the same order, with the same count of firebrands landed; and
    /// the spot fires are due no sooner than the ignition delay after the oldest cell.
    #[test]
    fn the_thread_beside_draws_what_drawing_in_turn_draws() {
        let s = sampler(120.0);
        let (mut jumps, mut scratch, mut expected) =
            (JumpsByClass::default(), Vec::new(), Vec::new());
        let landed: usize = jobs()
            .iter()
            .map(|j| s.land(j, &mut jumps, &mut scratch, &mut expected))
            .sum();
        assert!(landed > 100 && expected.len() == landed, "{landed}");
        // Every cell caught fire at 0 s or later, and each spot fire waits 120 s.
        assert!(expected.iter().all(|&(_, t)| t >= 120.0));
        let mut got = Vec::new();
        let q_landed = std::thread::scope(|scope| {
            let mut q = EmberQueue::new(s);
            assert!(!q.due(Some(0.0)), "nothing handed over");
            for job in jobs() {
                q.push(scope, job);
            }
            assert!(q.worker.is_some(), "full batches go to the thread beside");
            assert!(
                !q.due(Some(100.0)),
                "the oldest cell's spot fires wait 120 s"
            );
            assert!(q.due(Some(120.0)) && q.due(None));
            q.drain(&mut got);
            assert!(!q.due(None));
            q.landed()
        });
        assert_eq!(q_landed, landed);
        assert_eq!(got, expected);
    }

    /// A batch not yet full goes beside once half the delay has passed since its oldest cell,
    /// not before; the spot fires are the same as when every cell is drawn in turn.
    #[test]
    fn a_part_batch_goes_beside_early_with_the_same_draws() {
        let s = sampler(120.0);
        let (mut jumps, mut scratch, mut expected) =
            (JumpsByClass::default(), Vec::new(), Vec::new());
        for j in jobs().iter().take(BATCH / 2) {
            s.land(j, &mut jumps, &mut scratch, &mut expected);
        }
        let mut got = Vec::new();
        std::thread::scope(|scope| {
            let mut q = EmberQueue::new(s);
            for job in jobs().into_iter().take(BATCH / 2) {
                q.push(scope, job);
            }
            // The oldest cell caught fire at 0 s: half the 120 s delay is 60 s.
            q.hand_over_early(scope, Some(59.0));
            assert!(q.worker.is_none() && q.batch.len() == BATCH / 2);
            q.hand_over_early(scope, Some(60.0));
            assert!(q.batch.is_empty(), "handed over");
            assert_eq!(q.worker.as_ref().map(|w| w.in_flight), Some(1));
            assert!(!q.due(Some(100.0)), "still not due");
            q.drain(&mut got);
        });
        assert!(!expected.is_empty());
        assert_eq!(got, expected);
    }

    /// Without an ignition delay nothing is gained by waiting: the cells are drawn here, and
    /// their spot fires are due at once.
    #[test]
    fn without_a_delay_the_cells_are_drawn_in_turn() {
        std::thread::scope(|scope| {
            let mut q = EmberQueue::new(sampler(0.0));
            for job in jobs() {
                q.push(scope, job);
            }
            assert!(q.worker.is_none());
            assert!(q.due(Some(0.0)));
            let mut got = Vec::new();
            q.drain(&mut got);
            assert!(!got.is_empty());
        });
    }
}
