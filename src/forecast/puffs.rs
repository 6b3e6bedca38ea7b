//! Smoke as a forecast member carries it: expected particle counts instead of random
//! particles, gathered in blocks, so that a member's step costs tens of microseconds, not
//! milliseconds.
//!
//! What the particle model ([`crate::smoke`]) emits from a cell in a step is, in expectation,
//! `rate × weight × dt` particles spread along the wind over `wind × dt` (each leaves at a random
//! moment of the step): here the emitters are summed per [`BLOCK`]×[`BLOCK`]-cell block, and
//! each block's emission is three sub-puffs at 1/6, 1/2 and 5/6 of the streak from the block's
//! centre, summed per block where they land. A step's emission is one *cohort*, dropped whole after the
//! smoke's lifetime; all smoke drifts with the member's wind (uniform over the map), in whole
//! blocks (rounded, so within half a block of the particles' drift).
//! A block is unusable where its expected count per cell (its sum over `BLOCK²`) reaches the
//! scenario's threshold: the particle model's rule with the sampling noise averaged out over
//! 20 m. The random walk (σ = 1.5 m/√s, 26 m after 300 s, about one block) is left out.

use crate::grid::Cell;

/// Cells per side of the blocks smoke is gathered in.
pub const BLOCK: u32 = 2;

/// One puff: an expected number of particles at a place, metres from the map's top-left corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Puff {
    pub x_m: f32,
    pub y_m: f32,
    pub age_s: f32,
    pub particles: f32,
}

/// A cohort's stamp in the drifting frame: (frame block, particles), kept to take it out again
/// when the cohort's lifetime ends.
#[derive(Clone, Debug)]
struct Cohort {
    age_s: f32,
    stamp: Vec<(u32, f32)>,
}

/// The smoke of one forecast member.
///
/// The wind is uniform over the map, so all smoke drifts together: it is kept in a frame that
/// drifts with the wind (`drift`, metres since the start), where nothing moves. A step adds the
/// new cohort's stamp and takes out the stamps of the cohorts that expired; what lies over each
/// block of the map is read through the drift. The frame wraps around: it is wider than the map
/// by the farthest two live cohorts can drift apart, so two masses alive at once never share a
/// frame block.
#[derive(Clone, Debug)]
pub struct Puffs {
    width: u32,
    height: u32,
    blocks_x: i64,
    blocks_y: i64,
    /// The frame's size in blocks.
    frame_x: i64,
    frame_y: i64,
    cell_size_m: f64,
    threshold: f32,
    lifetime_s: f32,
    drift_m: (f64, f64),
    cohorts: Vec<Cohort>,
    frame: Vec<f32>,
    /// Frame blocks that may be at or over the threshold (a superset, pruned each step), with
    /// their coordinates: only these can make a cell unusable, and thin smoke, most of a plume,
    /// is never looked at again after it lands.
    over: Vec<(u32, u32, u32)>,
    /// Map blocks already reported unusable: a cell is reported once.
    reported: Vec<bool>,
    is_over: Vec<bool>,
    /// Scratch: a new cohort summed per frame block.
    sums: Vec<f32>,
    sum_touched: Vec<u32>,
    /// Scratch: a step's emitters summed per map block.
    emit: Vec<f32>,
    emit_touched: Vec<u32>,
    puff_scratch: Vec<(f32, f32, f32)>,
}

impl Puffs {
    /// A member's smoke on a `width` × `height` map, starting from `puffs` (the run's live
    /// particles, one puff each, grouped by age into cohorts of `step_s`). `max_wind_mps` bounds
    /// the member's wind (it sizes the frame).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        width: u32,
        height: u32,
        cell_size_m: f64,
        threshold: f32,
        lifetime_s: f64,
        step_s: f64,
        max_wind_mps: f64,
        puffs: Vec<Puff>,
    ) -> Self {
        let (bx, by) = (
            i64::from(width.div_ceil(BLOCK)),
            i64::from(height.div_ceil(BLOCK)),
        );
        let bs = cell_size_m * f64::from(BLOCK);
        // Live cohorts span at most a lifetime of drift (and a step, and rounding).
        let spread = ((lifetime_s + step_s) * max_wind_mps.max(0.0) / bs).ceil() as i64 + 4;
        let (fx, fy) = (bx + spread, by + spread);
        let n = (fx * fy) as usize;
        let mut me = Self {
            width,
            height,
            blocks_x: bx,
            blocks_y: by,
            frame_x: fx,
            frame_y: fy,
            cell_size_m,
            threshold,
            lifetime_s: lifetime_s as f32,
            drift_m: (0.0, 0.0),
            cohorts: Vec::new(),
            frame: vec![0.0; n],
            over: Vec::new(),
            reported: vec![false; (bx * by) as usize],
            is_over: vec![false; n],
            sums: vec![0.0; n],
            sum_touched: Vec::new(),
            emit: vec![0.0; (bx * by) as usize],
            emit_touched: Vec::new(),
            puff_scratch: Vec::new(),
        };
        let step = step_s.max(1e-6) as f32;
        // (age, puffs as (x, y, particles)).
        type AgeGroup = (f32, Vec<(f32, f32, f32)>);
        let mut by_age: Vec<AgeGroup> = Vec::new();
        for p in puffs {
            let age = (p.age_s / step).round() * step;
            match by_age.iter_mut().find(|(a, _)| *a == age) {
                Some((_, v)) => v.push((p.x_m, p.y_m, p.particles)),
                None => by_age.push((age, vec![(p.x_m, p.y_m, p.particles)])),
            }
        }
        for (age, v) in by_age {
            me.add_cohort(age, v.into_iter());
        }
        me
    }

    fn block_m(&self) -> f64 {
        self.cell_size_m * f64::from(BLOCK)
    }

    /// The drift in whole blocks.
    fn shift(&self) -> (i64, i64) {
        let bs = self.block_m();
        (
            (self.drift_m.0 / bs).round() as i64,
            (self.drift_m.1 / bs).round() as i64,
        )
    }

    /// The drift in whole blocks, modulo the frame's size.
    fn shift_mod(&self) -> (i64, i64) {
        let (sx, sy) = self.shift();
        (sx.rem_euclid(self.frame_x), sy.rem_euclid(self.frame_y))
    }

    /// The frame block under map block (bx, by) (0 ≤ bx < frame_x, same for y), given
    /// [`Puffs::shift_mod`].
    #[inline]
    fn frame_of_with(&self, (sx, sy): (i64, i64), bx: i64, by: i64) -> usize {
        let mut fx = bx - sx;
        if fx < 0 {
            fx += self.frame_x;
        }
        let mut fy = by - sy;
        if fy < 0 {
            fy += self.frame_y;
        }
        (fy * self.frame_x + fx) as usize
    }

    /// The frame block under map block (bx, by) now.
    fn frame_of(&self, bx: i64, by: i64) -> usize {
        self.frame_of_with(self.shift_mod(), bx, by)
    }

    /// The map block over frame block (fx, fy), given [`Puffs::shift_mod`], if it lies on the
    /// map.
    #[inline]
    fn map_of_with(&self, (sx, sy): (i64, i64), fx: i64, fy: i64) -> Option<(i64, i64)> {
        // The map block congruent to the frame block; the frame is wider than the map, so at
        // most one is on it.
        let mut bx = fx + sx;
        if bx >= self.frame_x {
            bx -= self.frame_x;
        }
        let mut by = fy + sy;
        if by >= self.frame_y {
            by -= self.frame_y;
        }
        (bx < self.blocks_x && by < self.blocks_y).then_some((bx, by))
    }

    /// Expected particles alive and their centre of mass on the map's frame, metres.
    pub fn mass_and_centre(&self) -> (f64, f64, f64) {
        let bs = self.block_m();
        let (mut m, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for (f, &v) in self.frame.iter().enumerate() {
            let v = f64::from(v);
            if v == 0.0 {
                continue;
            }
            // Unwrapped: the frame block nearest the map's middle.
            let (sx0, sy0) = self.shift();
            let (fx, fy) = (f as i64 % self.frame_x, f as i64 / self.frame_x);
            let unwrap = |fcoord: i64, shift: i64, size: i64, blocks: i64| {
                let mut b = fcoord + shift;
                while b - blocks / 2 > size / 2 {
                    b -= size;
                }
                while blocks / 2 - b > size / 2 {
                    b += size;
                }
                b
            };
            let bx = unwrap(fx, sx0, self.frame_x, self.blocks_x);
            let by = unwrap(fy, sy0, self.frame_y, self.blocks_y);
            m += v;
            sx += v * (bx as f64 + 0.5) * bs;
            sy += v * (by as f64 + 0.5) * bs;
        }
        (m, sx / m.max(1e-12), sy / m.max(1e-12))
    }

    /// Expected particles per cell of the block holding `cell`, now.
    pub fn per_cell(&self, cell: Cell) -> f32 {
        let f = self.frame_of(i64::from(cell.x / BLOCK), i64::from(cell.y / BLOCK));
        self.frame[f].max(0.0) / (BLOCK * BLOCK) as f32
    }

    /// One step of `dt_s` under the wind (east, south) in m/s: the smoke drifts and ages, the
    /// cells in `emitters` (cell, expected particles) add a cohort, and `on_unusable` hears
    /// every cell (row-major index) of a block whose count per cell reaches the threshold for
    /// the first time (a forecast keeps when a cell first becomes unusable).
    pub fn step(
        &mut self,
        dt_s: f64,
        (east_mps, south_mps): (f64, f64),
        emitters: &[(Cell, f64)],
        mut on_unusable: impl FnMut(usize),
    ) {
        let (dx, dy) = (east_mps * dt_s, south_mps * dt_s);
        self.drift_m.0 += dx;
        self.drift_m.1 += dy;
        let dt = dt_s as f32;
        for c in &mut self.cohorts {
            c.age_s += dt;
        }
        // Expired cohorts leave the frame.
        let lifetime = self.lifetime_s;
        let mut k = 0;
        while k < self.cohorts.len() {
            if self.cohorts[k].age_s >= lifetime {
                let c = self.cohorts.swap_remove(k);
                for (f, p) in c.stamp {
                    let v = &mut self.frame[f as usize];
                    *v -= p;
                    if *v < 1e-4 {
                        *v = 0.0;
                    }
                }
            } else {
                k += 1;
            }
        }
        if !emitters.is_empty() && dt / 2.0 < lifetime {
            // The emitters summed per block first (a fire front is dense), then three sub-puffs
            // along each block's streak, where they are at half a step.
            let bx_n = self.blocks_x as usize;
            for &(cell, particles) in emitters {
                let b = (cell.y / BLOCK) as usize * bx_n + (cell.x / BLOCK) as usize;
                if self.emit[b] == 0.0 {
                    self.emit_touched.push(b as u32);
                }
                self.emit[b] += particles as f32;
            }
            let bs = self.block_m() as f32;
            let (dxf, dyf) = (dx as f32, dy as f32);
            let mut puffs = std::mem::take(&mut self.puff_scratch);
            puffs.clear();
            for &b in &self.emit_touched {
                let p = std::mem::replace(&mut self.emit[b as usize], 0.0) / 3.0;
                let (cx, cy) = (
                    ((b as usize % bx_n) as f32 + 0.5) * bs,
                    ((b as usize / bx_n) as f32 + 0.5) * bs,
                );
                for share in [5.0f32 / 6.0, 0.5, 1.0 / 6.0] {
                    puffs.push((cx + dxf * share, cy + dyf * share, p));
                }
            }
            self.emit_touched.clear();
            self.add_cohort(dt / 2.0, puffs.iter().copied());
            self.puff_scratch = puffs;
        }
        let threshold = self.threshold * (BLOCK * BLOCK) as f32;
        let w = self.width as usize;
        let shift = self.shift_mod();
        let mut k = 0;
        while k < self.over.len() {
            let (f, fx, fy) = self.over[k];
            let f = f as usize;
            if self.frame[f] < threshold {
                self.is_over[f] = false;
                self.over.swap_remove(k);
                continue;
            }
            k += 1;
            let Some((bx, by)) = self.map_of_with(shift, i64::from(fx), i64::from(fy)) else {
                continue;
            };
            let b = by as usize * self.blocks_x as usize + bx as usize;
            if std::mem::replace(&mut self.reported[b], true) {
                continue;
            }
            let (x0, y0) = (bx as u32 * BLOCK, by as u32 * BLOCK);
            for y in y0..(y0 + BLOCK).min(self.height) {
                for x in x0..(x0 + BLOCK).min(self.width) {
                    on_unusable(y as usize * w + x as usize);
                }
            }
        }
    }

    /// Adds a cohort of `age_s` from puffs (x, y, particles) at their places now.
    fn add_cohort(&mut self, age_s: f32, puffs: impl Iterator<Item = (f32, f32, f32)>) {
        let inv = 1.0 / self.block_m() as f32;
        let shift = self.shift_mod();
        for (x, y, p) in puffs {
            if x < 0.0 || y < 0.0 {
                continue;
            }
            let (bx, by) = ((x * inv) as i64, (y * inv) as i64);
            if bx >= self.blocks_x || by >= self.blocks_y {
                continue;
            }
            let f = self.frame_of_with(shift, bx, by);
            if self.sums[f] == 0.0 {
                self.sum_touched.push(f as u32);
            }
            self.sums[f] += p;
        }
        let threshold = self.threshold * (BLOCK * BLOCK) as f32;
        let mut stamp = Vec::with_capacity(self.sum_touched.len());
        for &f in &self.sum_touched {
            let p = std::mem::replace(&mut self.sums[f as usize], 0.0);
            self.frame[f as usize] += p;
            // Only a stamp raises a block's count: here is where it can reach the threshold.
            if self.frame[f as usize] >= threshold && !self.is_over[f as usize] {
                self.is_over[f as usize] = true;
                let fx = f % self.frame_x as u32;
                self.over.push((f, fx, f / self.frame_x as u32));
            }
            stamp.push((f, p));
        }
        self.sum_touched.clear();
        self.cohorts.push(Cohort { age_s, stamp });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smoke::{Emitter, Smoke, SmokeParams};

    /// The puffs carry what the particle model carries: the same total and the same centre of
    /// mass (within the blocks' quantisation) after the same emissions and winds.
    #[test]
    fn puffs_carry_the_particle_models_mass_and_centre() {
        let (w, h, cs) = (300u32, 200u32, 10.0);
        let params = SmokeParams {
            lifetime_s: 400.0,
            ..SmokeParams::default()
        };
        let mut smoke = Smoke::new(w, h, cs, params, 3);
        let mut puffs = Puffs::new(w, h, cs, 1e9, 400.0, 30.0, 3.0, Vec::new());
        let emit = [(Cell::new(50, 100), 400.0), (Cell::new(60, 90), 200.0)];
        let emitters: Vec<Emitter> = emit
            .iter()
            .map(|&(cell, particles)| Emitter { cell, particles })
            .collect();
        for k in 0..8 {
            let wind = if k < 4 { (2.0, 0.5) } else { (1.0, -1.5) };
            let e: &[Emitter] = if k < 3 { &emitters } else { &[] };
            let p: &[(Cell, f64)] = if k < 3 { &emit } else { &[] };
            smoke.step(30.0, wind.0, wind.1, e);
            puffs.step(30.0, wind, p, |_| {});
        }
        let n = smoke.particles().len() as f64;
        let (mass, qx, qy) = puffs.mass_and_centre();
        assert!((mass - n).abs() / n < 0.01, "puffs {mass}, particles {n}");
        let px = smoke
            .particles()
            .iter()
            .map(|p| f64::from(p.x_m))
            .sum::<f64>()
            / n;
        let py = smoke
            .particles()
            .iter()
            .map(|p| f64::from(p.y_m))
            .sum::<f64>()
            / n;
        // Within the blocks' quantisation (20 m blocks, the drift rounded to whole blocks), after a
        // drift of (360, −120) m.
        assert!(
            (px - qx).abs() < 25.0 && (py - qy).abs() < 25.0,
            "({px}, {py}) vs ({qx}, {qy})"
        );
        assert!(qx > 700.0, "the smoke drifted east: {qx}");
    }

    #[test]
    fn a_block_is_reported_when_its_count_per_cell_reaches_the_threshold() {
        let mut puffs = Puffs::new(20, 20, 10.0, 1.0, 300.0, 10.0, 100.0, Vec::new());
        let mut seen = Vec::new();
        // No wind: the three sub-puffs land in the emitting cell's block, (4, 4)–(5, 5).
        puffs.step(10.0, (0.0, 0.0), &[(Cell::new(4, 4), 3.0)], |i| {
            seen.push(i)
        });
        assert!(
            seen.is_empty(),
            "3 particles over 4 cells is below 1 a cell: {seen:?}"
        );
        puffs.step(10.0, (0.0, 0.0), &[(Cell::new(4, 4), 3.0)], |i| {
            seen.push(i)
        });
        seen.sort_unstable();
        assert_eq!(seen, vec![4 * 20 + 4, 4 * 20 + 5, 5 * 20 + 4, 5 * 20 + 5]);
        assert!((puffs.per_cell(Cell::new(5, 5)) - 1.5).abs() < 1e-5);
        // A strong wind carries it all off the map.
        puffs.step(10.0, (100.0, 0.0), &[], |i| seen.push(i));
        assert_eq!(puffs.per_cell(Cell::new(5, 5)), 0.0);
    }
}
