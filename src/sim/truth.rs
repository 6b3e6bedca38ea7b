//! The run's true future for the `clairvoyant` bound ([`Truth`]): a copy of the World stepped on
//! without the evacuee.

use super::World;
use crate::forecast::truth::Truth;
use crate::grid::BitGrid;

impl World {
    /// This run's future from now to the end of its duration: a copy stepped without the
    /// evacuee (same fire and smoke streams, so the same fire and smoke).
    pub fn future_truth(&self) -> Truth {
        let mut w = self.clone();
        let n = self.blocked.width() as usize * self.blocked.height() as usize;
        let mut fire_closed_s = vec![f64::INFINITY; n];
        for (i, t) in fire_closed_s.iter_mut().enumerate() {
            if self.fire_blocked.get_index(i) {
                *t = f64::NEG_INFINITY;
            }
        }
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let duration = self.scenario.file.run.duration_s;
        let mut before = self.fire_blocked.clone();
        while w.time_s < duration - 1e-9 {
            w.step_environment();
            let t = w.time_s;
            let k = u32::try_from(w.step).unwrap_or(u32::MAX);
            for_each_new_bit(&before, &w.fire_blocked, |i| {
                if fire_closed_s[i] == f64::INFINITY {
                    fire_closed_s[i] = t;
                }
            });
            before.clone_from(&w.fire_blocked);
            if let Some(smoke) = w.smoke.as_ref().filter(|_| self.smoke_blocks()) {
                for_each_bit(smoke.blocked(), |i| pairs.push((i as u32, k)));
            }
        }
        Truth::new(self.scenario.file.run.step_s, fire_closed_s, pairs)
    }
}

fn for_each_bit(bits: &BitGrid, mut f: impl FnMut(usize)) {
    let words = (bits.width() as usize * bits.height() as usize).div_ceil(64);
    for w in 0..words {
        let mut word = bits.word(w);
        while word != 0 {
            f(w * 64 + word.trailing_zeros() as usize);
            word &= word - 1;
        }
    }
}

fn for_each_new_bit(old: &BitGrid, new: &BitGrid, mut f: impl FnMut(usize)) {
    let words = (new.width() as usize * new.height() as usize).div_ceil(64);
    for w in 0..words {
        let mut word = new.word(w) & !old.word(w);
        while word != 0 {
            f(w * 64 + word.trailing_zeros() as usize);
            word &= word - 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::plan::PlannerKind;
    use crate::scenario::Scenario;
    use crate::sim::World;

    /// The truth a clairvoyant run plans on is the run's own future: at every step, exactly the
    /// cells the run has closed are the ones the truth says are not usable then.
    #[test]
    fn the_truth_is_the_runs_own_future() {
        let mut s = Scenario::default_scene().expect("default scene");
        s.file.planner.kind = PlannerKind::Clairvoyant;
        let mut world = World::new(s).expect("first route");
        let truth = world
            .truth()
            .expect("a clairvoyant run has its truth")
            .clone();
        let n = world.blocked().width() as usize * world.blocked().height() as usize;
        let mut checked = 0;
        while !world.is_finished() && world.steps() < 40 {
            world.step();
            let t = world.time_s();
            // The evacuee's own cell is cleared only while it plans.
            for i in 0..n {
                let blocked = world.blocked().get_index(i);
                assert_eq!(
                    !truth.usable(i, t),
                    blocked,
                    "cell {i} at step {} (t = {t} s)",
                    world.steps()
                );
                checked += usize::from(blocked);
            }
        }
        assert!(checked > 1000, "only {checked} closed cell-steps seen");
    }
}
