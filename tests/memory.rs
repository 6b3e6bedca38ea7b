//! The memory budget's charges for the Rothermel model (`ROTHERMEL_MEMORY`, bytes per cell, which
//! the World's budget and the forecast's waves read) checked against what the model really
//! holds: the peak resident memory while the worst case the charges were measured on spreads,
//! once as a run's model and once as a forecast member. Each case runs in a process of its own
//! (this binary started again for it), so that neither the other case's memory nor what the
//! allocator kept from it is counted.

use std::process::Command;

use emberpath::fire::firebrands::SpotParams;
use emberpath::fire::landscape::{CanopyCell, CanopyLayers, Landscape};
use emberpath::fire::rothermel::Moisture;
use emberpath::fire::surface::{ROTHERMEL_MEMORY, RothermelModel};
use emberpath::forecast::{Ensemble, ForecastParams, ForecastStart, NEVER};
use emberpath::grid::{BitGrid, Cell, Grid};
use emberpath::terrain::Heightfield;
use emberpath::weather::{Weather, WeatherEntry, Wind};

/// The map's side, cells.
const SIDE: u32 = 1024;
/// Three days ahead: the fire and its firebrands reach the whole map.
const HORIZON_S: f64 = 3.0 * 86_400.0;
/// The environment variable that makes this binary run one case and print its figures.
const CASE: &str = "EMBERPATH_MEMORY_CASE";

/// The process's `VmHWM` (peak resident) or `VmRSS` (resident now), bytes; `None` off Linux.
fn resident_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix(key))?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// The worst case the charges were measured on: timber under a canopy of its own in every cell
/// on rough terrain (a fire class for nearly every cell), dry fuels, a 9 m/s wind.
fn worst_case() -> (Landscape, Heightfield) {
    let n = SIDE;
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let fuel = Grid::new(n, n, 165u8); // TU5
    let mut canopy = CanopyLayers::open(n, n);
    let mut elevation = Grid::new(n, n, 0f32);
    for y in 0..n {
        for x in 0..n {
            let c = Cell::new(x, y);
            let r = random();
            canopy.set(
                c,
                CanopyCell {
                    cover_pct: 40 + (r % 50) as u8,
                    height_dm: 150 + ((r >> 8) % 100) as u16,
                    base_height_dm: 20 + ((r >> 16) % 40) as u16,
                    bulk_density_cg_per_m3: 5 + ((r >> 24) % 20) as u16,
                },
            );
            elevation[c] = ((r >> 32) % 1000) as f32 / 100.0 + x as f32 * 0.3;
        }
    }
    let mut landscape = Landscape::surface(fuel).with_canopy(Some(canopy));
    landscape.moisture = Moisture {
        one_hour: 0.03,
        ten_hour: 0.03,
        hundred_hour: 0.03,
        live_herb: 0.30,
        live_woody: 0.60,
    };
    (landscape, Heightfield::new(elevation, 30.0))
}

const WIND: Wind = Wind {
    speed_mps: 9.0,
    from_deg: 250.0,
};

fn ignition() -> Cell {
    Cell::new(SIDE / 4, SIDE / 2)
}

/// A run's model made on the worst case, spreading three days: the model, its classes and its
/// first update at once. Prints its peak above the inputs, bytes a cell.
fn world_case() {
    let (landscape, terrain) = worst_case();
    let before = resident_bytes("VmHWM:").unwrap_or(0);
    let model = RothermelModel::on(
        landscape,
        terrain,
        &[(ignition(), 0.0)],
        WIND,
        HORIZON_S,
        Some((SpotParams::default(), 1)),
    );
    let peak = resident_bytes("VmHWM:").unwrap_or(before);
    let s = model.last_update();
    let cells = f64::from(SIDE) * f64::from(SIDE);
    println!(
        "peak {:.1} reached {:.3} classes {:.3} firebrands {}",
        peak.saturating_sub(before) as f64 / cells,
        s.reached as f64 / cells,
        s.classes as f64 / cells,
        s.firebrands_landed
    );
}

/// One forecast member over the worst case, three days ahead, from a run's model that has
/// spread only a minute (its own update small): the member's copy of the model, its update,
/// its copy of the burn times and its row of times (charged apart from the member: counted
/// here all the same). Prints its peak above what was there before it, bytes a cell.
fn member_case() {
    let (landscape, terrain) = worst_case();
    let n = SIDE;
    let model = RothermelModel::on(
        landscape,
        terrain,
        &[(ignition(), 0.0)],
        WIND,
        60.0,
        Some((SpotParams::default(), 1)),
    );
    let mut burn = Grid::new(n, n, f64::INFINITY);
    burn[ignition()] = 0.0;
    let unusable = BitGrid::new(n, n);
    let weather = Weather::new(vec![WeatherEntry {
        time_s: 0.0,
        wind_speed_mps: WIND.speed_mps,
        wind_from_deg: WIND.from_deg,
    }]);
    let params = ForecastParams {
        members: 1,
        horizon_s: HORIZON_S,
        ..ForecastParams::default()
    };
    let start = ForecastStart {
        now_s: 0.0,
        step_s: 3600.0,
        cell_size_m: 30.0,
        fire: &model,
        burn_time_s: &burn,
        unusable_now: &unusable,
        weather: &weather,
        smoke: None,
        run_seed: 1,
        step: 0,
    };
    // The peak from here on: Linux resets VmHWM to the present resident memory on a 5.
    if std::fs::write("/proc/self/clear_refs", "5").is_err() {
        println!("skipped: /proc/self/clear_refs cannot be written");
        return;
    }
    let before = resident_bytes("VmRSS:").unwrap_or(0);
    let forecast = match Ensemble::run(&start, &params) {
        Ok(f) => f,
        Err(e) => panic!("the member's forecast: {e}"),
    };
    let peak = resident_bytes("VmHWM:").unwrap_or(before);
    let cells = f64::from(n) * f64::from(n);
    let reached = forecast
        .member_ticks(0)
        .iter()
        .filter(|&&t| t != NEVER)
        .count();
    println!(
        "peak {:.1} reached {:.3}",
        peak.saturating_sub(before) as f64 / cells,
        reached as f64 / cells
    );
}

/// Runs `case` in a process of its own and reads back the figures it printed after `name`.
fn run_case(case: &str) -> Option<Vec<f64>> {
    let exe = std::env::current_exe().ok()?;
    let out = Command::new(exe)
        .args(["--exact", "charges_hold_for_the_worst_case", "--nocapture"])
        .args(["--test-threads", "1"])
        .env(CASE, case)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "the {case} case failed:\n{text}");
    // The harness prints the test's name on the line the case's figures start.
    let after = |tag: &str| text.lines().find_map(|l| l.find(tag).map(|k| &l[k..]));
    if let Some(line) = after("skipped:") {
        println!("{case}: {line}");
        return None;
    }
    let Some(line) = after("peak ") else {
        panic!("the {case} case printed no figures:\n{text}");
    };
    Some(
        line.split_whitespace()
            .filter_map(|w| w.parse::<f64>().ok())
            .collect(),
    )
}

/// At its peak, each case stays within its charge (the World's charge adds the rest of a World
/// beside the model; a member's is the member alone) and above half of it, so a charge is
/// neither exceeded nor many times too large; and each is the worst case (the map reached
/// nearly whole, a class for most cells).
#[test]
fn charges_hold_for_the_worst_case() {
    if resident_bytes("VmHWM:").is_none() {
        println!("skipped: no /proc/self/status here to read the peak resident memory from");
        return;
    }
    match std::env::var(CASE).as_deref() {
        Ok("world") => return world_case(),
        Ok("member") => return member_case(),
        _ => {}
    }
    if let Some(world) = run_case("world") {
        let [peak, reached, classes, firebrands] = world[..] else {
            panic!("the world case printed {world:?}");
        };
        println!(
            "{SIDE}² as a run's model: {:.0} % reached, {:.0} % of the cells a class of their own, {firebrands} firebrands lit; peak {peak:.0} bytes a cell above the inputs (charge {})",
            100.0 * reached,
            100.0 * classes,
            ROTHERMEL_MEMORY.world
        );
        assert!(reached > 0.9 && classes > 0.5, "not the worst case");
        let charge = ROTHERMEL_MEMORY.world as f64;
        assert!(
            peak <= charge && peak > 0.5 * charge,
            "{peak:.0} bytes a cell against the World's charge of {charge}"
        );
    }
    if let Some(member) = run_case("member") {
        let [peak, reached] = member[..] else {
            panic!("the member case printed {member:?}");
        };
        println!(
            "{SIDE}² as a forecast member: {:.0} % reached; peak {peak:.0} bytes a cell (charge {})",
            100.0 * reached,
            ROTHERMEL_MEMORY.member
        );
        assert!(reached > 0.9, "not the worst case");
        let charge = ROTHERMEL_MEMORY.member as f64;
        assert!(
            peak <= charge && peak > 0.5 * charge,
            "{peak:.0} bytes a cell against a member's charge of {charge}"
        );
    }
}
