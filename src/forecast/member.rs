//! One member of an ensemble: the fire and smoke run forward from the present under one drawn
//! version of what is uncertain, keeping when each cell first becomes unusable.

use rand_distr::{Distribution as _, Normal};

use super::params::ForecastParams;
use super::puffs::{Puff, Puffs};
use super::start::{ForecastStart, ticks_after};
use crate::fire::model::MemberSpec;
use crate::rng::{Rng as _, seeded};
use crate::weather::Wind;

/// The member's wind: the present wind and each later change, each with its own direction
/// error, speed factor and (for changes) shifted time.
pub(super) fn member_winds(
    changes: &[(f64, Wind)],
    params: &ForecastParams,
    seed: u64,
) -> Vec<(f64, Wind)> {
    let mut rng = seeded(seed);
    // Zero σ gives a degenerate normal, exactly its mean.
    let normal = |sigma: f64| Normal::new(0.0, sigma.max(0.0)).ok();
    let (dir, speed, shift) = (
        normal(params.wind_dir_sigma_deg),
        normal(params.wind_speed_sigma),
        normal(params.shift_time_sigma_s),
    );
    let t0 = changes.first().map_or(0.0, |c| c.0);
    let mut out: Vec<(f64, Wind)> = changes
        .iter()
        .enumerate()
        .map(|(i, &(t, w))| {
            let dt = if i == 0 {
                0.0
            } else {
                shift.map_or(0.0, |n| n.sample(&mut rng))
            };
            let turn = dir.map_or(0.0, |n| n.sample(&mut rng));
            let factor = speed.map_or(0.0, |n| n.sample(&mut rng)).exp();
            (
                (t + dt).max(t0),
                Wind {
                    speed_mps: w.speed_mps * factor,
                    from_deg: (w.from_deg + turn).rem_euclid(360.0),
                },
            )
        })
        .collect();
    // A shifted change may now come before an earlier one: the schedule stays in time order.
    out[1..].sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn wind_at(winds: &[(f64, Wind)], t: f64) -> Wind {
    winds
        .iter()
        .rev()
        .find(|(since, _)| *since <= t)
        .or(winds.first())
        .map_or(Wind::CALM, |(_, w)| *w)
}

/// Runs member `seed` from `start`; returns its unusable tick per cell (row-major).
pub(super) fn run_member(
    start: &ForecastStart<'_>,
    params: &ForecastParams,
    seed: u64,
) -> Vec<u16> {
    let (w, h) = (start.burn_time_s.width(), start.burn_time_s.height());
    let n = w as usize * h as usize;
    let mut ticks = vec![u16::MAX; n];
    for word_i in 0..n.div_ceil(64) {
        let mut word = start.unusable_now.word(word_i);
        while word != 0 {
            ticks[word_i * 64 + word.trailing_zeros() as usize] = 0;
            word &= word - 1;
        }
    }
    let mut rng = seeded(seed);
    let winds = member_winds(
        &start.weather.changes_from(start.now_s),
        params,
        rng.random(),
    );
    let ros_factor =
        Normal::new(0.0, params.ros_sigma.max(0.0)).map_or(1.0, |n| n.sample(&mut rng).exp());
    let end_s = start.now_s + params.horizon_s;
    let mut fire = start.fire.forecast_member(&MemberSpec {
        seed: rng.random(),
        ros_factor,
        random_fire: params.random_fire,
        horizon_end_s: end_s,
    });
    // Kept up to date only for a model that reads it.
    let mut burn = fire.reads_burn_times().then(|| start.burn_time_s.clone());
    let mut smoke = start.smoke.as_ref().map(|s| {
        let puffs = s
            .particles
            .iter()
            .map(|p| Puff {
                x_m: p.x_m,
                y_m: p.y_m,
                age_s: p.age_s,
                particles: 1.0,
            })
            .collect();
        {
            let max_wind = winds.iter().map(|(_, w)| w.speed_mps).fold(0.0, f64::max);
            Puffs::new(
                w,
                h,
                start.cell_size_m,
                s.threshold,
                s.lifetime_s,
                start.step_s,
                max_wind,
                puffs,
            )
        }
    });
    let reach: i64 = if start.fire.blocks_neighbours() { 1 } else { 0 };
    let dt = start.step_s;
    let mut k = 1u64;
    loop {
        let t = start.now_s + k as f64 * dt;
        if t > end_s + 1e-9 {
            break;
        }
        let tick = ticks_after(t - start.now_s);
        let wind = wind_at(&winds, t);
        let caught = fire.advance(t, dt, wind, burn.as_ref().unwrap_or(start.burn_time_s));
        for c in &caught {
            if let Some(b) = &mut burn {
                b[c.cell] = t;
            }
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (x, y) = (i64::from(c.cell.x) + dx, i64::from(c.cell.y) + dy);
                    if x >= 0 && y >= 0 && x < i64::from(w) && y < i64::from(h) {
                        let i = y as usize * w as usize + x as usize;
                        ticks[i] = ticks[i].min(tick);
                    }
                }
            }
        }
        if let (Some(puffs), Some(s)) = (&mut smoke, &start.smoke) {
            let emitters: Vec<_> = caught
                .iter()
                .map(|c| (c.cell, s.particles_per_burning_cell * c.smoke_weight * dt))
                .collect();
            puffs.step(dt, wind.east_south_mps(), &emitters, |i| {
                ticks[i] = ticks[i].min(tick);
            });
        }
        k += 1;
    }
    ticks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn member_winds_keep_the_schedule_without_errors_and_spread_with_them() {
        let changes = [
            (
                0.0,
                Wind {
                    speed_mps: 2.0,
                    from_deg: 250.0,
                },
            ),
            (
                900.0,
                Wind {
                    speed_mps: 3.0,
                    from_deg: 300.0,
                },
            ),
        ];
        let exact = ForecastParams {
            wind_dir_sigma_deg: 0.0,
            wind_speed_sigma: 0.0,
            shift_time_sigma_s: 0.0,
            ..ForecastParams::default()
        };
        assert_eq!(member_winds(&changes, &exact, 7), changes.to_vec());
        let p = ForecastParams::default();
        let dirs: Vec<f64> = (0..400)
            .map(|s| member_winds(&changes, &p, s)[0].1.from_deg)
            .collect();
        let mean = dirs.iter().sum::<f64>() / 400.0;
        let sd = (dirs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / 399.0).sqrt();
        assert!((mean - 250.0).abs() < 3.0, "{mean}");
        assert!((sd - 20.0).abs() < 2.5, "{sd}");
        for s in 0..50 {
            let w = member_winds(&changes, &p, s);
            assert_eq!(w[0].0, 0.0, "the present wind starts now");
            assert!(w[1].0 >= 0.0);
        }
    }
}
