//! The spread benchmark's dry what-ifs, two builds of the library side by side in one process:
//! `benches/ab/run.sh OLD_REVISION [ROUNDS]` links this checkout as `new` and the older revision
//! as `old`, each with its own model of the dry default scene. For each of the 12 what-ifs the
//! two update in turn (new then old, then old then new), each from the same state, so that both
//! see the same minute of this shared machine, whose speed swings up to 3× within an hour (runs
//! of the benchmark one after the other cannot tell a change of a few per cent). Prints, per
//! what-if and in all, the sums of the updates' wall times and of the process's CPU time over
//! them; and stops if the two builds' arrival times differ. Two copies of one build gave ratios
//! of 1.001 (wall) and 0.998 (CPU) in all over 10 rounds, single what-ifs 0.92–1.04. The older
//! revision must make and update a `RothermelModel` as this one does (`on`, `respread`).

use std::hash::{Hash, Hasher};
use std::path::Path;
use std::time::Instant;

/// The process's CPU time so far (all threads, user and system), ms; 10 ms ticks, which the
/// sums over hundreds of updates average out.
fn cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command's closing parenthesis: utime and stime are the 12th and 13th.
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |k: usize| fields.get(k).and_then(|f| f.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) * 10.0
}

/// A model of the dry default scene as the spread benchmark makes it, in build `$lib`.
macro_rules! dry_model {
    ($lib:ident) => {{
        use $lib::fire::firebrands::SpotParams;
        use $lib::fire::landscape::Landscape;
        use $lib::fire::surface::RothermelModel;
        use $lib::scenario::{DEFAULT_TOML, Scenario};
        let text = DEFAULT_TOML.replace("model = \"paper\"", "model = \"rothermel\"");
        let scenario = Scenario::from_toml(&text, Path::new("default.toml (rothermel)"))
            .map_err(|e| format!("the default scene: {e}"))?;
        let mut landscape =
            Landscape::surface(scenario.fuel.clone()).with_canopy(scenario.canopy.clone());
        landscape.moisture = $lib::fire::rothermel::Moisture {
            one_hour: 0.03,
            ten_hour: 0.03,
            hundred_hour: 0.03,
            live_herb: 0.30,
            live_woody: 0.60,
        };
        let ignitions: Vec<($lib::grid::Cell, f64)> = (scenario.sources.iter())
            .map(|s| ($lib::grid::Cell::new(s.x, s.y), 0.0))
            .collect();
        RothermelModel::on(
            landscape,
            scenario.terrain.clone(),
            &ignitions,
            $lib::weather::Wind { speed_mps: FIRST.0, from_deg: FIRST.1 },
            NOW_S + HORIZON_S,
            Some((SpotParams::default(), 1)),
        )
    }};
}

/// One update of `$model` (build `$lib`) to wind `$w` at the benchmark's time, from the first
/// wind's fire: (wall ms, CPU ms, hash of the arrival times).
macro_rules! update {
    ($lib:ident, $model:expr, $w:expr) => {{
        let (speed_mps, from_deg) = $w;
        let (c0, t0) = (cpu_ms(), Instant::now());
        $model.respread(NOW_S, $lib::weather::Wind { speed_mps, from_deg });
        let (wall, cpu) = (t0.elapsed().as_secs_f64() * 1e3, cpu_ms() - c0);
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for (_, t) in $model.arrival_s().iter_cells() {
            t.to_bits().hash(&mut h);
        }
        $model.respread(0.0, $lib::weather::Wind { speed_mps: FIRST.0, from_deg: FIRST.1 });
        (wall, cpu, h.finish())
    }};
}

const NOW_S: f64 = 600.0;
const HORIZON_S: f64 = 3600.0;
/// The wind before the change (m/s, from °).
const FIRST: (f64, f64) = (6.0, 250.0);

fn main() -> Result<(), String> {
    let rounds: usize = match std::env::args().nth(1) {
        Some(s) => s.parse().map_err(|_| format!("rounds: not a number: {s}"))?,
        None => 10,
    };
    let mut model_new = dry_model!(new);
    let mut model_old = dry_model!(old);
    // The benchmark's 12 what-ifs: 2–8 m/s from the south-west round to the north.
    let winds: Vec<(f64, f64)> = (0..12)
        .map(|k| (2.0 + f64::from(k % 4) * 2.0, 200.0 + f64::from(k) * 13.0))
        .collect();
    // Per what-if: new wall, old wall, new CPU, old CPU (ms, summed).
    let mut sums = vec![[0.0f64; 4]; winds.len()];
    for round in 0..rounds {
        for (k, &w) in winds.iter().enumerate() {
            for turn in 0..2 {
                let new_first = (round + turn) % 2 == 0;
                let (a, b) = if new_first {
                    let a = update!(new, model_new, w);
                    (a, update!(old, model_old, w))
                } else {
                    let b = update!(old, model_old, w);
                    (update!(new, model_new, w), b)
                };
                if a.2 != b.2 {
                    return Err(format!("{} m/s from {}°: the arrival times differ", w.0, w.1));
                }
                let s = &mut sums[k];
                (s[0], s[1], s[2], s[3]) = (s[0] + a.0, s[1] + b.0, s[2] + a.1, s[3] + b.1);
            }
        }
        eprintln!("round {} of {rounds} done", round + 1);
    }
    let n = (2 * rounds) as f64;
    println!("dry what-ifs, {rounds} rounds, each update twice a round (ms: means; ratios new/old)");
    for (&(speed, from), s) in winds.iter().zip(&sums) {
        println!(
            "  {speed} m/s from {from}°: new {:.1} old {:.1} wall {:.3}, CPU {:.3}",
            s[0] / n,
            s[1] / n,
            s[0] / s[1],
            s[2] / s[3]
        );
    }
    let total = |i: usize| sums.iter().map(|s| s[i]).sum::<f64>();
    println!(
        "all: wall new/old {:.3}, CPU new/old {:.3} (the same arrival times, bit for bit)",
        total(0) / total(1),
        total(2) / total(3)
    );
    Ok(())
}
