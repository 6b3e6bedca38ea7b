//! The firebrands of one arrival-time search, drawn on a thread beside it.
//!
//! Drawing where a burning cell's firebrands land (a seeded generator per cell, a Poisson
//! count, a lognormal flight each) costs as much as the search's own work where crowns burn.
//! It need not be done at once: every spot fire waits at least the ignition delay after its
//! cell caught fire, so the search hands lofted cells over in batches and goes on taking cells
//! out until the next one it would take is due that late; only then does it wait for the spot
//! fires and queue them. It then takes only the batches that may be due, not those handed over
//! since (waiting for the batch just handed over cost a dry update 4–8 ms); and the batches due
//! that the thread beside has not started are drawn on the search's thread (the thread beside
//! shares a core with the classes' thread, [`super::ahead`], and may be waiting for it). Each
//! cell's draws are its own, so the spot fires are those the search would light drawing them
//! itself, and no spot fire comes after a later cell was taken out.

use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::Scope;

use crate::fire::firebrands::{ClassLoftings, EmberSampler, JumpsByClass, Lofted, Lofting};

/// Lofted cells per batch handed over (each 16 bytes).
const BATCH: usize = 256;
/// Below this least delay (s) batching gains nothing: the cells are drawn in turn, here.
const MIN_USEFUL_DELAY_S: f64 = 1.0;
/// Lofted cells whose loftings are looked up together before their firebrands are drawn.
const GATHER: usize = 64;
/// Slack (s) on the due time, for the rounding of times into heap keys.
const SLACK_S: f64 = 1e-3;

/// Spot fires drawn, per batch: (cell index, ignition time s), and firebrands that landed.
type Drawn = (Vec<(u32, f64)>, usize);

/// The batches handed over that the thread beside has not yet taken, numbered in the order
/// they were handed over; the classes' loftings sent since it last took one (by landscape
/// class: every class of a batch's cells was sent with or before it, and a batch drawn on the
/// search's thread leaves them here); and whether the search is done.
#[derive(Default)]
struct Pending {
    batches: VecDeque<(u64, Vec<Lofted>)>,
    loftings: Vec<(u32, Lofting)>,
    closed: bool,
    /// The thread beside waits for a batch: only then is it woken (a wake is a system call,
    /// made at each hand-over before: hundreds an update).
    waiting: bool,
}

#[derive(Default)]
struct Shared {
    pending: Mutex<Pending>,
    /// Rung when a batch is handed over while the thread beside waits, or the search is done.
    ready: Condvar,
}

fn lock(shared: &Shared) -> MutexGuard<'_, Pending> {
    // A panic beside is reported by the scope; what it left here is still whole.
    shared
        .pending
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
}

struct Worker {
    shared: Arc<Shared>,
    /// Batches drawn beside, with their numbers.
    drawn: Receiver<(u64, Drawn)>,
    /// The batches handed over whose spot fires are not yet taken, in order, each with when
    /// its oldest cell caught fire (s; the batches' cells come in order of that time).
    handed: VecDeque<(u64, f64)>,
    /// Batches drawn (beside or here) whose spot fires are not yet due.
    ready: Vec<(u64, Drawn)>,
    /// The next batch's number.
    next: u64,
}

impl Worker {
    fn new(shared: Arc<Shared>, drawn: Receiver<(u64, Drawn)>) -> Self {
        Worker {
            shared,
            drawn,
            handed: VecDeque::new(),
            ready: Vec::new(),
            next: 0,
        }
    }

    fn hand(&mut self, jobs: Vec<Lofted>, oldest_s: f64, loftings: &mut Vec<(u32, Lofting)>) {
        let waiting = {
            let mut pending = lock(&self.shared);
            pending.batches.push_back((self.next, jobs));
            pending.loftings.append(loftings);
            pending.waiting
        };
        if waiting {
            self.shared.ready.notify_one();
        }
        self.handed.push_back((self.next, oldest_s));
        self.next += 1;
    }
}

/// The thread beside stops when the search's side goes.
impl Drop for Worker {
    fn drop(&mut self) {
        lock(&self.shared).closed = true;
        self.shared.ready.notify_all();
    }
}

/// Lofted cells whose spot fires are not yet queued.
pub(crate) struct EmberQueue {
    sampler: EmberSampler,
    batch: Vec<Lofted>,
    /// When the oldest cell of `batch` caught fire, s (∞: none).
    batch_oldest_s: f64,
    worker: Option<Worker>,
    /// Firebrands that landed on the map and lit, so far.
    landed: usize,
    /// The classes' jumps, for the cells drawn here in turn (without a thread beside).
    jumps: JumpsByClass,
    /// The last few classes' jumps, for the batches drawn here that the thread beside had not
    /// started (that thread keeps every class's).
    recent_jumps: JumpsByClass,
    /// Classes' loftings not yet sent to the thread beside (by landscape class).
    unsent_loftings: Vec<(u32, Lofting)>,
    scratch: Vec<(f64, f64, f64)>,
}

impl EmberQueue {
    pub(crate) fn new(sampler: EmberSampler) -> Self {
        Self {
            sampler,
            batch: Vec::with_capacity(BATCH),
            batch_oldest_s: f64::INFINITY,
            worker: None,
            landed: 0,
            jumps: JumpsByClass::default(),
            recent_jumps: JumpsByClass::recent(),
            unsent_loftings: Vec::new(),
            scratch: Vec::new(),
        }
    }

    fn beside(&self) -> bool {
        self.sampler.min_delay_s() >= MIN_USEFUL_DELAY_S
    }

    /// The loftings of classes kept since last given (landscape class, lofting), taken from
    /// `new`: they go to the thread beside with the next batch. Every class of a cell pushed
    /// must have been given first. Drawing here needs none of them (the caller's tables serve).
    pub(crate) fn add_loftings(&mut self, new: &mut Vec<(u32, Lofting)>) {
        if self.beside() {
            self.unsent_loftings.append(new);
        } else {
            new.clear();
        }
    }

    /// Hands over a burning cell's firebrands (cells come in order of the time they caught
    /// fire), starting the thread beside on the first batch.
    pub(crate) fn push<'scope>(&mut self, scope: &'scope Scope<'scope, '_>, job: Lofted) {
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
        worker.hand(jobs, self.batch_oldest_s, &mut self.unsent_loftings);
        self.batch_oldest_s = f64::INFINITY;
    }

    /// Whether spot fires of the cells handed over may be due before (or at) `next_s`, the
    /// time of the next cell the search would take out (`None`: none).
    pub(crate) fn due(&self, next_s: Option<f64>) -> bool {
        let handed = (self.worker.as_ref()).and_then(|w| w.handed.front().map(|&(_, t)| t));
        self.due_from(handed.unwrap_or(self.batch_oldest_s), next_s)
    }

    /// Whether a cell that caught fire at `oldest_s` may light spot fires due before (or at)
    /// `next_s` (as [`Self::due`], for cells not yet handed over).
    pub(crate) fn due_from(&self, oldest_s: f64, next_s: Option<f64>) -> bool {
        oldest_s.is_finite()
            && next_s.is_none_or(|t| t >= oldest_s + self.sampler.min_delay_s() - SLACK_S)
    }

    /// The spot fires of the batches that may be due before (or at) `next_s` (as for
    /// [`Self::due`]; `None`: all), onto `out` (cleared first), in the order the cells were
    /// handed over. The batches handed over since are left to be drawn meanwhile: taking them
    /// too had the search wait for the batch just handed over. The batches due that the thread
    /// beside has not started are drawn here: it may be waiting for its core (the classes'
    /// thread shares it), and the search would wait with it. `lofting_of` gives a landscape
    /// class's number and lofting for the cells drawn here (the caller's tables).
    pub(crate) fn drain(
        &mut self,
        next_s: Option<f64>,
        out: &mut Vec<(u32, f64)>,
        lofting_of: &impl Fn(u32) -> Option<(u32, Lofting)>,
    ) {
        out.clear();
        let min_delay_s = self.sampler.min_delay_s();
        let due_from = |oldest_s: f64| {
            oldest_s.is_finite() && next_s.is_none_or(|t| t >= oldest_s + min_delay_s - SLACK_S)
        };
        if let Some(worker) = &mut self.worker {
            let due = (worker.handed.iter())
                .take_while(|&&(_, oldest_s)| due_from(oldest_s))
                .count();
            if let Some(&(last, _)) = due.checked_sub(1).and_then(|k| worker.handed.get(k)) {
                let waiting: Vec<(u64, Vec<Lofted>)> = {
                    let mut pending = lock(&worker.shared);
                    let k = (pending.batches.iter())
                        .take_while(|&&(number, _)| number <= last)
                        .count();
                    pending.batches.drain(..k).collect()
                };
                for (number, batch) in waiting {
                    let jumps = &mut self.recent_jumps;
                    let drawn = draw(&self.sampler, &batch, lofting_of, jumps, &mut self.scratch);
                    worker.ready.push((number, drawn));
                }
                while worker.ready.iter().filter(|&&(n, _)| n <= last).count() < due {
                    // An error: the thread is gone (it panicked, which the scope reports).
                    let Ok(batch) = worker.drawn.recv() else {
                        break;
                    };
                    worker.ready.push(batch);
                }
                worker.ready.sort_unstable_by_key(|&(number, _)| number);
                let taken = worker.ready.partition_point(|&(n, _)| n <= last);
                for (_, (spots, landed)) in worker.ready.drain(..taken) {
                    out.extend_from_slice(&spots);
                    self.landed += landed;
                }
                worker.handed.drain(..due);
            }
        }
        // The part batch, once due (the batches before it are then due too); beside a thread
        // that keeps every class's jumps, with the few kept here.
        if due_from(self.batch_oldest_s) {
            let jumps = match self.worker {
                Some(_) => &mut self.recent_jumps,
                None => &mut self.jumps,
            };
            let terms = self.sampler.brands.terms();
            for job in self.batch.drain(..) {
                if let Some(lofting) = lofting_of(job.class) {
                    self.landed += (self.sampler).land(
                        &terms,
                        &job,
                        lofting,
                        None,
                        jumps,
                        &mut self.scratch,
                        out,
                    );
                }
            }
            self.batch_oldest_s = f64::INFINITY;
        }
    }

    /// Firebrands that landed on the map and lit (whether or not the fire had got there first).
    pub(crate) fn landed(&self) -> usize {
        self.landed
    }
}

/// The spot fires a batch of lofted cells lights, in the cells' order, and the firebrands that
/// landed (on either thread).
fn draw(
    sampler: &EmberSampler,
    batch: &[Lofted],
    lofting_of: &impl Fn(u32) -> Option<(u32, Lofting)>,
    jumps: &mut JumpsByClass,
    scratch: &mut Vec<(f64, f64, f64)>,
) -> Drawn {
    // A few spot fires a cell (grown as needed).
    let mut spots = Vec::with_capacity(4 * batch.len());
    let terms = sampler.brands.terms();
    let mut landed = 0;
    for chunk in batch.chunks(GATHER) {
        // The cells' loftings first, in a loop of look-ups alone: a class's lies anywhere in
        // the tables, and looked up between one cell's draws and the next's, each look-up was a
        // cache miss the thread waited on (a third of its time outside the draws). Their
        // classes' jumps too, where kept.
        let mut loftings = [None; GATHER];
        let mut kept = [None; GATHER];
        for ((lofting, kept), job) in loftings.iter_mut().zip(&mut kept).zip(chunk) {
            *lofting = lofting_of(job.class);
            *kept = lofting.and_then(|(number, _)| jumps.kept(number));
        }
        for ((job, lofting), kept) in chunk.iter().zip(loftings).zip(kept) {
            if let Some(lofting) = lofting {
                landed += sampler.land(&terms, job, lofting, kept, jumps, scratch, &mut spots);
            }
        }
    }
    (spots, landed)
}

fn spawn<'scope>(scope: &'scope Scope<'scope, '_>, sampler: EmberSampler) -> Worker {
    let shared = Arc::new(Shared::default());
    let (drawn_tx, drawn) = channel::<(u64, Drawn)>();
    let beside = Arc::clone(&shared);
    scope.spawn(move || {
        let mut scratch = Vec::new();
        let mut jumps = JumpsByClass::default();
        let mut loftings = ClassLoftings::default();
        let mut learned = Vec::new();
        loop {
            let (number, batch) = {
                let mut pending = lock(&beside);
                loop {
                    // Done: what is left would be drawn for no one.
                    if pending.closed {
                        return;
                    }
                    if let Some(next) = pending.batches.pop_front() {
                        // Swapped with an empty buffer, so that the lock is held for no copy.
                        std::mem::swap(&mut learned, &mut pending.loftings);
                        break next;
                    }
                    pending.waiting = true;
                    pending = (beside.ready.wait(pending)).unwrap_or_else(PoisonError::into_inner);
                    pending.waiting = false;
                }
            };
            loftings.learn(&learned);
            learned.clear();
            let drawn = draw(
                &sampler,
                &batch,
                &|k| loftings.of(k),
                &mut jumps,
                &mut scratch,
            );
            if drawn_tx.send((number, drawn)).is_err() {
                return;
            }
        }
    });
    Worker::new(shared, drawn)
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

    /// Landscape classes 10, 12, … 18 loft; the odd ones between do not.
    fn jobs() -> Vec<Lofted> {
        (0..3 * BATCH as u32 + 17)
            .map(|k| Lofted {
                cell: 20_100 + k * 7,
                t_s: f64::from(k),
                class: 10 + k % 9,
            })
            .collect()
    }

    /// The classes' loftings, as the search's tables hold them: numbered 0–4 (in the order
    /// kept, the reverse of their classes').
    fn lofting_of(k: u32) -> Option<(u32, Lofting)> {
        (k.is_multiple_of(2) && (10..=18).contains(&k)).then(|| {
            let n = (18 - k) / 2;
            let lofting = Lofting {
                fireline_kw_per_m: 5_000.0 + 3_000.0 * f64::from(n),
                heat_per_area_kj_per_m2: 40_000.0,
                flame_length_m: 8.0 + f64::from(n),
                cover_height_m: 15.0,
            };
            (n, lofting)
        })
    }

    /// The loftings as the search sends them beside, in the order kept.
    fn loftings() -> Vec<(u32, Lofting)> {
        (10..=18u32)
            .rev()
            .filter_map(|k| Some((k, lofting_of(k)?.1)))
            .collect()
    }

    /// A queue that has been given the classes' loftings.
    fn queue(s: EmberSampler) -> EmberQueue {
        let mut q = EmberQueue::new(s);
        q.add_loftings(&mut loftings());
        q
    }

    /// The spot fires `cells` light drawn in turn here, and the firebrands that landed.
    fn drawn_in_turn(s: &EmberSampler, cells: &[Lofted]) -> Drawn {
        draw(
            s,
            cells,
            &lofting_of,
            &mut JumpsByClass::default(),
            &mut Vec::new(),
        )
    }

    /// The thread beside learns the loftings sent with the batches: its table numbers the
    /// classes as the search's does, and knows no class that does not loft.
    #[test]
    fn loftings_sent_beside_are_the_searchs() {
        let mut learned = ClassLoftings::default();
        learned.learn(&loftings());
        learned.learn(&loftings()[1..2]);
        for k in 0..30 {
            assert_eq!(learned.of(k), lofting_of(k), "class {k}");
        }
    }

    /// Handed over in batches to the thread beside, the cells light the spot fires they light
    /// drawn in turn here, in the same order, with the same count of firebrands landed; and
    /// the spot fires are due no sooner than the ignition delay after the oldest cell.
    #[test]
    fn the_thread_beside_draws_what_drawing_in_turn_draws() {
        let s = sampler(120.0);
        let (expected, landed) = drawn_in_turn(&s, &jobs());
        assert!(landed > 100 && expected.len() == landed, "{landed}");
        // Every cell caught fire at 0 s or later, and each spot fire waits 120 s.
        assert!(expected.iter().all(|&(_, t)| t >= 120.0));
        let mut got = Vec::new();
        let q_landed = std::thread::scope(|scope| {
            let mut q = queue(s);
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
            q.drain(None, &mut got, &lofting_of);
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
        let (expected, _) = drawn_in_turn(&s, &jobs()[..BATCH / 2]);
        let mut got = Vec::new();
        std::thread::scope(|scope| {
            let mut q = queue(s);
            for job in jobs().into_iter().take(BATCH / 2) {
                q.push(scope, job);
            }
            // The oldest cell caught fire at 0 s: half the 120 s delay is 60 s.
            q.hand_over_early(scope, Some(59.0));
            assert!(q.worker.is_none() && q.batch.len() == BATCH / 2);
            q.hand_over_early(scope, Some(60.0));
            assert!(q.batch.is_empty(), "handed over");
            assert_eq!(q.worker.as_ref().map(|w| w.handed.len()), Some(1));
            assert!(!q.due(Some(100.0)), "still not due");
            q.drain(None, &mut got, &lofting_of);
        });
        assert!(!expected.is_empty());
        assert_eq!(got, expected);
    }

    /// Only the batches whose spot fires may be due are taken, in order; together the parts
    /// are what drawing every cell in turn gives.
    #[test]
    fn only_the_batches_due_are_taken() {
        let s = sampler(120.0);
        // Drawn in turn, the spot fires of each full batch of cells and of the rest.
        let parts: Vec<Vec<(u32, f64)>> = (jobs().chunks(BATCH))
            .map(|cells| drawn_in_turn(&s, cells).0)
            .collect();
        assert_eq!(parts.len(), 4);
        std::thread::scope(|scope| {
            let mut q = queue(s);
            for job in jobs() {
                q.push(scope, job);
            }
            // The cells caught fire at 0, 1, 2, … s; the batches' oldest at 0, 256 and 512 s,
            // the part batch's at 768 s; each spot fire waits 120 s.
            let mut got = Vec::new();
            assert!(q.due(Some(120.0)));
            q.drain(Some(130.0), &mut got, &lofting_of);
            assert_eq!(got, parts[0], "the first batch alone");
            assert!(!q.due(Some(375.0)) && q.due(Some(376.0)));
            q.drain(Some(375.0), &mut got, &lofting_of);
            assert!(got.is_empty(), "nothing due yet");
            q.drain(Some(700.0), &mut got, &lofting_of);
            assert_eq!(got, [&parts[1][..], &parts[2][..]].concat());
            assert!(!q.due(Some(887.0)) && q.due(Some(888.0)), "the part batch");
            q.drain(None, &mut got, &lofting_of);
            assert_eq!(got, parts[3]);
            assert!(!q.due(None));
        });
    }

    /// Batches the thread beside has not started when their spot fires are due are drawn
    /// here, and the spot fires come in the order the cells were handed over, as drawn in turn.
    #[test]
    fn batches_not_started_beside_are_drawn_here() {
        let s = sampler(120.0);
        let (expected, landed) = drawn_in_turn(&s, &jobs());
        let mut got = Vec::new();
        std::thread::scope(|scope| {
            let mut q = queue(s);
            // A thread beside that never takes a batch (as one held off its core), and never
            // sends one back: waiting on it would end at once with nothing.
            let (_, drawn) = channel();
            q.worker = Some(Worker::new(Arc::new(Shared::default()), drawn));
            for job in jobs() {
                q.push(scope, job);
            }
            let waiting = q.worker.as_ref().map(|w| lock(&w.shared).batches.len());
            assert_eq!(waiting, Some(3), "three full batches handed over");
            q.drain(None, &mut got, &lofting_of);
            assert_eq!(q.worker.as_ref().map(|w| w.handed.len()), Some(0));
            assert_eq!(q.landed(), landed);
        });
        assert!(!expected.is_empty());
        assert_eq!(got, expected);
    }

    /// Without an ignition delay nothing is gained by waiting: the cells are drawn here, and
    /// their spot fires are due at once.
    #[test]
    fn without_a_delay_the_cells_are_drawn_in_turn() {
        std::thread::scope(|scope| {
            let mut q = queue(sampler(0.0));
            for job in jobs() {
                q.push(scope, job);
            }
            assert!(q.worker.is_none());
            assert!(q.due(Some(0.0)));
            let mut got = Vec::new();
            q.drain(None, &mut got, &lofting_of);
            assert!(!got.is_empty());
        });
    }
}
