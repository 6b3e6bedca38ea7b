//! Comparing planners: many varied runs of one scenario with each planner, counted in people.
//!
//! Run `k` of a comparison is the scenario varied by seed `k` ([`varied`]); every planner gets
//! the same runs, so their fires and smoke are the same. Runs go out in parallel (rayon) and
//! come back in order, so the table is the same for any number of threads; a run's records
//! ([`RunRecord`]) can be made in shards (`k mod n = i`) on many machines and merged
//! ([`merge`]).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Outcome, World};
use crate::grid::Cell;
use crate::plan::{PlanError, PlannerKind};
use crate::rng::{Rng as _, seeded, substream};
use crate::scenario::Scenario;

/// The random stream of compare's variations (apart from the runs' own fire and smoke).
const VARIATION_STREAM: u64 = 0xC0FFEE;

/// What one planner did in one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub planner: PlannerKind,
    /// The run's index (its variation seed).
    pub run: u64,
    /// Which group of people (`[[evacuees]]`; 0 for the scenario's own start).
    #[serde(default)]
    pub group: u32,
    pub outcome: Outcome,
    /// People in the run (one evacuee today).
    pub people: u32,
    pub travel_time_s: f64,
    /// The driven path's cost in `optimal`'s model (the scenario's bad-road cost), so that
    /// planners compare.
    pub route_cost: f64,
    /// Smallest time between the evacuee passing a cell and fire reaching it (`None`: fire
    /// reached none of its cells).
    pub min_margin_s: Option<f64>,
    /// P(safe) of the planner's first route under the ensemble forecast at departure.
    pub p_safe_at_departure: Option<f64>,
}

/// One planner's record over many runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerStats {
    pub planner: PlannerKind,
    pub people: u32,
    pub escaped: u32,
    /// 95 % Wilson score interval of the share escaped.
    pub escaped_ci95: (f64, f64),
    pub overtaken: u32,
    pub trapped: u32,
    /// Over the people who escaped.
    pub median_travel_time_s: Option<f64>,
    pub mean_travel_time_s: Option<f64>,
    pub mean_route_cost: Option<f64>,
    /// 5th percentile over the runs of the smallest margin to the fire (runs where fire reached
    /// none of the evacuee's cells count as unbounded).
    pub p5_margin_s: Option<f64>,
    pub mean_p_safe_at_departure: Option<f64>,
}

impl PlannerStats {
    pub fn escape_rate(&self) -> f64 {
        f64::from(self.escaped) / f64::from(self.people.max(1))
    }
}

/// The 95 % Wilson score interval of `k` successes in `n` trials.
pub fn wilson_95(k: u32, n: u32) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (k, n) = (f64::from(k), f64::from(n));
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The scenario as run `k` of a comparison sees it: ignitions shifted by up to 5 % of the map,
/// the wind turned by up to ±30° and scaled by 0.7–1.3, and the run's seed set to `k`.
pub fn varied(base: &Scenario, k: u64) -> Scenario {
    let mut s = base.clone();
    let mut rng = seeded(substream(k, VARIATION_STREAM));
    let (w, h) = (i64::from(s.map.width()), i64::from(s.map.height()));
    let shift = (w.max(h) as f64 * 0.05) as i64;
    for src in &mut s.sources {
        let x = (i64::from(src.x) + rng.random_range(-shift..=shift)).clamp(0, w - 1) as u32;
        let y = (i64::from(src.y) + rng.random_range(-shift..=shift)).clamp(0, h - 1) as u32;
        let moved = Cell::new(x, y);
        let clear = src.radius_cells + 5.0;
        if moved.distance(s.start) > clear && s.exits.iter().all(|e| moved.distance(*e) > clear) {
            (src.x, src.y) = (x, y);
        }
    }
    let turn = rng.random_range(-30.0..30.0);
    let scale = rng.random_range(0.7..1.3);
    for wx in &mut s.file.weather {
        wx.wind_from_deg = (wx.wind_from_deg + turn).rem_euclid(360.0);
        wx.wind_speed_mps *= scale;
    }
    s.file.run.seed = k;
    s
}

/// Which runs a comparison makes.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareOptions {
    pub runs: u32,
    pub planners: Vec<PlannerKind>,
    /// Only the runs `k` with `k mod n = i`: shard `(i, n)`.
    pub shard: Option<(u32, u32)>,
}

/// Run `k` with every planner: one record each.
fn run_one(base: &Scenario, k: u64, planners: &[PlannerKind]) -> Result<Vec<RunRecord>, PlanError> {
    let common = crate::plan::CostModel::optimal(base.file.planner.bad_road_cost);
    let scenario = std::sync::Arc::new(varied(base, k));
    let mut out = Vec::with_capacity(planners.len());
    // The forecast at departure is the same for every planner (the same fire, smoke and seeds
    // at t = 0): made once, it judges each planner's first route.
    let mut departure: Option<crate::forecast::Ensemble> = None;
    for &planner in planners {
        for (group, &(_, people)) in scenario.people.iter().enumerate() {
            let mut s = scenario.for_group(group);
            s.file.planner.kind = planner;
            let mut world = World::new(s)?;
            if departure.is_none() {
                departure = world.run_forecast().ok().map(|o| o.ensemble);
            }
            let p_safe_at_departure = match (world.first_route(), &departure) {
                (Some(cells), Some(e)) => {
                    let times = world.times_along(cells);
                    Some(e.p_safe(cells, &times, world.scenario().file.planner.safety_margin_s))
                }
                _ => None,
            };
            world.run(|_| {});
            let summary = world.summary();
            out.push(RunRecord {
                planner,
                run: k,
                group: group as u32,
                outcome: summary.outcome,
                people,
                travel_time_s: summary.travel_time_s,
                route_cost: common.path_cost(&world.scenario().map, &world.travelled()),
                min_margin_s: summary.min_margin_s,
                p_safe_at_departure,
            });
        }
    }
    Ok(out)
}

/// The records of the runs `options` asks for, every planner on each. `progress` is called
/// after each run (from any thread).
pub fn run_records(
    base: &Scenario,
    options: &CompareOptions,
    progress: impl Fn() + Sync,
) -> Result<Vec<RunRecord>, PlanError> {
    let ks: Vec<u64> = (0..u64::from(options.runs))
        .filter(|k| {
            options
                .shard
                .is_none_or(|(i, n)| k % u64::from(n) == u64::from(i))
        })
        .collect();
    let per_run: Vec<Vec<RunRecord>> = ks
        .par_iter()
        .map(|&k| {
            let r = run_one(base, k, &options.planners);
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    Ok(per_run.into_iter().flatten().collect())
}

/// The lower empirical quantile `q` of `values` (sorted here).
fn quantile(values: &mut [f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(values[((values.len() - 1) as f64 * q).floor() as usize])
}

/// Each planner's figures over `records`, in the order of `planners`.
pub fn summarize(records: &[RunRecord], planners: &[PlannerKind]) -> Vec<PlannerStats> {
    planners
        .iter()
        .map(|&planner| {
            let mine: Vec<&RunRecord> = records.iter().filter(|r| r.planner == planner).collect();
            let count = |o: Outcome| -> u32 {
                mine.iter()
                    .filter(|r| r.outcome == o)
                    .map(|r| r.people)
                    .sum()
            };
            let people: u32 = mine.iter().map(|r| r.people).sum();
            let escaped = count(Outcome::Escaped);
            let overtaken = count(Outcome::Overtaken);
            let out: Vec<&&RunRecord> = mine
                .iter()
                .filter(|r| r.outcome == Outcome::Escaped)
                .collect();
            let mut times: Vec<f64> = out.iter().map(|r| r.travel_time_s).collect();
            let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
            let costs: Vec<f64> = out.iter().map(|r| r.route_cost).collect();
            let mut margins: Vec<f64> = mine
                .iter()
                .map(|r| r.min_margin_s.unwrap_or(f64::INFINITY))
                .collect();
            let p_safe: Vec<f64> = mine.iter().filter_map(|r| r.p_safe_at_departure).collect();
            PlannerStats {
                planner,
                people,
                escaped,
                escaped_ci95: wilson_95(escaped, people),
                overtaken,
                trapped: people - escaped - overtaken,
                mean_travel_time_s: mean(&times),
                median_travel_time_s: quantile(&mut times, 0.5),
                mean_route_cost: mean(&costs),
                p5_margin_s: quantile(&mut margins, 0.05).filter(|m| m.is_finite()),
                mean_p_safe_at_departure: mean(&p_safe),
            }
        })
        .collect()
}

/// A shard's records as `compare --shard i/n --out part.json` writes them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    pub scenario: String,
    pub runs: u32,
    /// `(i, n)`: runs `k` with `k mod n = i`.
    pub shard: (u32, u32),
    pub planners: Vec<PlannerKind>,
    pub records: Vec<RunRecord>,
}

/// Why shards do not merge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("no shards given")]
    Empty,
    #[error("shard {index} is of {what} {got}, the first of {want}")]
    Mismatch {
        index: usize,
        what: &'static str,
        got: String,
        want: String,
    },
    #[error("shard {i}/{n} is given twice")]
    Duplicate { i: u32, n: u32 },
    #[error("shards missing: {missing} of {n} (each i/{n} must be given once)")]
    Missing { missing: String, n: u32 },
}

/// Merges shards into one set of records (checking that they are the shards of one comparison,
/// each once, none missing), in run order.
pub fn merge(shards: &[Shard]) -> Result<Shard, MergeError> {
    let first = shards.first().ok_or(MergeError::Empty)?;
    let n = first.shard.1;
    let mut seen = vec![false; n as usize];
    for (index, s) in shards.iter().enumerate() {
        let mismatch = |what, got: String, want: String| MergeError::Mismatch {
            index,
            what,
            got,
            want,
        };
        if s.scenario != first.scenario {
            return Err(mismatch(
                "scenario",
                s.scenario.clone(),
                first.scenario.clone(),
            ));
        }
        if s.runs != first.runs {
            return Err(mismatch("runs", s.runs.to_string(), first.runs.to_string()));
        }
        if s.shard.1 != n {
            return Err(mismatch(
                "shard count",
                s.shard.1.to_string(),
                n.to_string(),
            ));
        }
        if s.planners != first.planners {
            let names =
                |p: &[PlannerKind]| p.iter().map(|k| k.name()).collect::<Vec<_>>().join(",");
            return Err(mismatch(
                "planners",
                names(&s.planners),
                names(&first.planners),
            ));
        }
        let slot = seen
            .get_mut(s.shard.0 as usize)
            .ok_or(MergeError::Missing {
                missing: format!("(shard {} is out of range)", s.shard.0),
                n,
            })?;
        if *slot {
            return Err(MergeError::Duplicate { i: s.shard.0, n });
        }
        *slot = true;
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| !**s)
        .map(|(i, _)| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing: missing.join(", "),
            n,
        });
    }
    let mut records: Vec<RunRecord> = shards.iter().flat_map(|s| s.records.clone()).collect();
    records.sort_by_key(|r| r.run);
    // Within a run the shard kept the planners' and groups' order; the sort is stable.
    Ok(Shard {
        scenario: first.scenario.clone(),
        runs: first.runs,
        shard: (0, 1),
        planners: first.planners.clone(),
        records,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_known_values() {
        // 38 of 50: 0.760, interval 0.626–0.857 (Wilson 1927; as statsmodels' proportion_confint
        // with method="wilson" gives it).
        let (lo, hi) = wilson_95(38, 50);
        assert!(
            (lo - 0.6258).abs() < 5e-4 && (hi - 0.8570).abs() < 5e-4,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson_95(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.2775).abs() < 5e-4, "{hi}");
        assert!((wilson_95(10, 10).1 - 1.0).abs() < 1e-12);
    }

    fn record(planner: PlannerKind, run: u64, outcome: Outcome, t: f64) -> RunRecord {
        RunRecord {
            planner,
            run,
            group: 0,
            outcome,
            people: 1,
            travel_time_s: t,
            route_cost: t,
            min_margin_s: Some(t / 10.0),
            p_safe_at_departure: Some(0.5),
        }
    }

    #[test]
    fn merging_needs_every_shard_once() {
        let shard = |i: u32| Shard {
            scenario: "s".into(),
            runs: 4,
            shard: (i, 2),
            planners: vec![PlannerKind::Optimal],
            records: (0..4u64)
                .filter(|k| k % 2 == u64::from(i))
                .map(|k| record(PlannerKind::Optimal, k, Outcome::Escaped, k as f64))
                .collect(),
        };
        let merged = merge(&[shard(1), shard(0)]).expect("both shards");
        assert_eq!(
            merged.records.iter().map(|r| r.run).collect::<Vec<_>>(),
            vec![0, 1, 2, 3]
        );
        assert!(matches!(
            merge(&[shard(0)]),
            Err(MergeError::Missing { .. })
        ));
        assert!(matches!(
            merge(&[shard(0), shard(0)]),
            Err(MergeError::Duplicate { .. })
        ));
        let mut other = shard(1);
        other.runs = 5;
        assert!(matches!(
            merge(&[shard(0), other]),
            Err(MergeError::Mismatch { what: "runs", .. })
        ));
    }

    #[test]
    fn summaries_count_people_and_take_quantiles() {
        let p = PlannerKind::Robust;
        let records = vec![
            record(p, 0, Outcome::Escaped, 100.0),
            record(p, 1, Outcome::Escaped, 300.0),
            record(p, 2, Outcome::Escaped, 200.0),
            record(p, 3, Outcome::Trapped, 50.0),
            record(p, 4, Outcome::Overtaken, 10.0),
        ];
        let s = &summarize(&records, &[p])[0];
        assert_eq!((s.people, s.escaped, s.trapped, s.overtaken), (5, 3, 1, 1));
        assert_eq!(s.median_travel_time_s, Some(200.0));
        assert_eq!(s.mean_travel_time_s, Some(200.0));
        assert_eq!(s.p5_margin_s, Some(1.0));
        assert_eq!(s.mean_p_safe_at_departure, Some(0.5));
        assert_eq!(s.escaped_ci95, wilson_95(3, 5));
    }
}
