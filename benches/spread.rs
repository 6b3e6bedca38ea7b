//! Rothermel arrival-map update benchmark: the default 1024² scene (its timber under canopy, so
//! crown fire takes part) with spotting on, a 1 h horizon, recomputed from the fire burning at
//! 10 min after a wind change, for 12 winds; the median against the 100 ms target. Beside it,
//! the way it was done before: every cell's spread computed first (crown fire included), then
//! the same search. `cargo bench --bench spread`; `EMBERPATH_BENCH_DRY=1` for dry fuels, in which
//! the timber torches and crowns and the firebrands light spot fires.

use std::path::Path;
use std::time::Instant;

use emberpath::fire::behavior::cell_fire;
use emberpath::fire::firebrands::SpotParams;
use emberpath::fire::fuel_models;
use emberpath::fire::landscape::Landscape;
use emberpath::fire::spread::{CellSpread, Stencil, arrival_times};
use emberpath::fire::surface::RothermelModel;
use emberpath::grid::{Cell, Grid};
use emberpath::scenario::{DEFAULT_TOML, Scenario};
use emberpath::sim::{RothermelInputs, rothermel_inputs};
use emberpath::units::FT_PER_MIN_PER_MPS;
use emberpath::weather::Wind;

const NOW_S: f64 = 600.0;
const HORIZON_S: f64 = 3600.0;
/// A later wind change, when the burned area is large: an update's sources are every cell
/// burning by then.
const LATER_S: f64 = 2400.0;

fn main() {
    let dry = std::env::var_os("EMBERPATH_BENCH_DRY").is_some();
    let text = DEFAULT_TOML.replace("model = \"paper\"", "model = \"rothermel\"");
    let scenario =
        Scenario::from_toml(&text, Path::new("default.toml (rothermel)")).expect("scenario");
    let mut landscape =
        Landscape::surface(scenario.fuel.clone()).with_canopy(scenario.canopy.clone());
    if dry {
        // ELMFIRE's case 01 fuels: dead 3 %, live herbaceous 30 %, woody 60 %.
        landscape.moisture = emberpath::fire::rothermel::Moisture {
            one_hour: 0.03,
            ten_hour: 0.03,
            hundred_hour: 0.03,
            live_herb: 0.30,
            live_woody: 0.60,
        };
    }
    let ignitions: Vec<(Cell, f64)> = scenario
        .sources
        .iter()
        .map(|s| (Cell::new(s.x, s.y), 0.0))
        .collect();
    let first = Wind {
        speed_mps: 6.0,
        from_deg: 250.0,
    };
    let mut model = RothermelModel::on(
        landscape.clone(),
        scenario.terrain.clone(),
        &ignitions,
        first,
        NOW_S + HORIZON_S,
        Some((SpotParams::default(), 1)),
    );
    let crown_cells = scenario.canopy.as_ref().map_or(0, |c| c.crown_cells());
    println!(
        "default 1024² scene, Rothermel with crown fire ({crown_cells} cells under crowns) and spotting, {} fuel moisture; update at {NOW_S} s, horizon {HORIZON_S} s",
        if dry {
            "dry (3/3/3/30/60 %, EMBERPATH_BENCH_DRY)"
        } else {
            "the reference (6/7/8/60/90 %)"
        }
    );
    // What-if winds an analyst would try: 2–8 m/s from the south-west round to the north.
    let winds: Vec<Wind> = (0..12)
        .map(|k| Wind {
            speed_mps: 2.0 + f64::from(k % 4) * 2.0,
            from_deg: 200.0 + f64::from(k) * 13.0,
        })
        .collect();
    // The scene's own wind change: 2 m/s from 250° until 900 s, then 3 m/s from 300°.
    {
        let own = |speed_mps, from_deg| Wind {
            speed_mps,
            from_deg,
        };
        let mut scene = RothermelModel::on(
            landscape.clone(),
            scenario.terrain.clone(),
            &ignitions,
            own(2.0, 250.0),
            900.0 + HORIZON_S,
            Some((SpotParams::default(), 1)),
        );
        let mut ms = Vec::new();
        for _ in 0..5 {
            scene.respread(0.0, own(2.0, 250.0));
            let t = Instant::now();
            scene.respread(900.0, own(3.0, 300.0));
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        ms.sort_by(f64::total_cmp);
        let s = scene.last_update();
        println!(
            "the scene's own wind change at 900 s (2 → 3 m/s, 250° → 300°), 1 h ahead: median {:.1} ms of 5 (target ≤ 100 ms), {} cells reached, {} fire classes, {} firebrands lit",
            ms[ms.len() / 2],
            s.reached,
            s.classes,
            s.firebrands_landed
        );
    }
    if dry {
        shipped_dry_scenario();
        without_spotting(&landscape, &scenario, &ignitions, first);
    }
    let mut lazy_ms = Vec::new();
    for &wind in &winds {
        let t = Instant::now();
        model.respread(NOW_S, wind);
        lazy_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let s = model.last_update();
        println!(
            "  wind {:.0} m/s from {:.0}°: {:.1} ms, {} cells reached, {} fire classes, {} firebrands lit, {} crowning",
            wind.speed_mps,
            wind.from_deg,
            lazy_ms.last().copied().unwrap_or(0.0),
            s.reached,
            s.classes,
            s.firebrands_landed,
            model
                .fire_types()
                .iter_cells()
                .filter(|(_, t)| **t == 4)
                .count()
        );
        // Back to the first wind's fire, so that each update starts from the same perimeter.
        model.respread(0.0, first);
    }
    let (later_burning, mut later_ms) = {
        let mut late = RothermelModel::on(
            landscape.clone(),
            scenario.terrain.clone(),
            &ignitions,
            first,
            LATER_S + HORIZON_S,
            Some((SpotParams::default(), 1)),
        );
        let burning = (late.arrival_s().iter_cells())
            .filter(|(_, t)| **t <= LATER_S)
            .count();
        let mut ms = Vec::new();
        for &wind in &winds {
            let t = Instant::now();
            late.respread(LATER_S, wind);
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            late.respread(0.0, first);
        }
        (burning, ms)
    };
    let burning: Vec<(Cell, f64)> = {
        let mut m = RothermelModel::on(
            landscape.clone(),
            scenario.terrain.clone(),
            &ignitions,
            first,
            NOW_S + HORIZON_S,
            None,
        );
        m.respread(0.0, first);
        m.arrival_s()
            .iter_cells()
            .filter(|(_, t)| **t <= NOW_S)
            .map(|(c, t)| (c, *t))
            .collect()
    };
    let mut eager_ms = Vec::new();
    for &wind in winds.iter().take(4) {
        let t = Instant::now();
        let spread = every_cell(&landscape, &scenario.terrain, wind);
        arrival_times(
            &spread,
            scenario.terrain.cell_size_m(),
            &burning,
            Stencil::THIRTY_TWO,
            NOW_S + HORIZON_S,
        );
        eager_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "what-if winds: update median {:.1} ms (max {:.1}) — every cell computed first, no spotting: median {:.1} ms",
        median(&mut lazy_ms),
        lazy_ms.last().copied().unwrap_or(0.0),
        median(&mut eager_ms)
    );
    println!(
        "later what-if winds (at {LATER_S} s, {later_burning} cells burning, 1 h ahead): update median {:.1} ms (max {:.1})",
        median(&mut later_ms),
        later_ms.last().copied().unwrap_or(0.0)
    );
}

/// The shipped what-if on the default scene, `assets/scenarios/dry_crown_fire.toml` (4/5/6/40/70 %
/// moisture, its own spotting parameters), at its own wind change (1200 s: 5 → 7 m/s, 250° →
/// 280°), 1 h ahead: the model built as a run builds it.
fn shipped_dry_scenario() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/dry_crown_fire.toml");
    let scenario = Scenario::load(&path).expect("the shipped dry scenario");
    // The model built as a run builds it (its firebrands' seed included).
    let RothermelInputs {
        landscape,
        ignitions,
        spotting,
    } = rothermel_inputs(&scenario);
    let weather = &scenario.file.weather;
    let wind_at = |k: usize| weather[k].wind();
    let change_s = weather[1].time_s;
    let mut model = RothermelModel::on(
        landscape,
        scenario.terrain.clone(),
        &ignitions,
        wind_at(0),
        change_s + HORIZON_S,
        Some(spotting),
    );
    let mut ms = Vec::new();
    for _ in 0..5 {
        model.respread(0.0, wind_at(0));
        let t = Instant::now();
        model.respread(change_s, wind_at(1));
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    let s = model.last_update();
    let crowning = (model.fire_types().iter_cells())
        .filter(|(_, t)| **t == 4)
        .count();
    println!(
        "the shipped dry_crown_fire.toml at its own wind change ({change_s} s: {} → {} m/s), 1 h ahead: median {:.1} ms of 5 (target ≤ 100 ms), {} cells reached, {} fire classes, {} firebrands lit, {} spot fires, {crowning} crowning",
        weather[0].wind_speed_mps,
        weather[1].wind_speed_mps,
        ms[ms.len() / 2],
        s.reached,
        s.classes,
        s.firebrands_landed,
        model.spot_fires().len()
    );
}

/// A dry what-if with spotting off: what the firebrands add to an update.
fn without_spotting(
    landscape: &Landscape,
    scenario: &Scenario,
    ignitions: &[(Cell, f64)],
    first: Wind,
) {
    let wind = Wind {
        speed_mps: 6.0,
        from_deg: 278.0,
    };
    let mut model = RothermelModel::on(
        landscape.clone(),
        scenario.terrain.clone(),
        ignitions,
        first,
        NOW_S + HORIZON_S,
        None,
    );
    let mut ms = Vec::new();
    for _ in 0..5 {
        model.respread(0.0, first);
        let t = Instant::now();
        model.respread(NOW_S, wind);
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    println!(
        "  wind 6 m/s from 278° without spotting: median {:.1} ms of 5, {} cells reached (the firebrands' spot fires carry the dry fire: see the same wind below)",
        ms[ms.len() / 2],
        model.last_update().reached
    );
}

/// The former way: every cell's spread under `wind` before the search.
fn every_cell(
    landscape: &Landscape,
    terrain: &emberpath::terrain::Heightfield,
    wind: Wind,
) -> Grid<CellSpread> {
    let (w, h) = (landscape.fuel.width(), landscape.fuel.height());
    let heading = wind.heading_rad();
    let mut spread = Grid::new(w, h, CellSpread::default());
    for (c, &f) in landscape.fuel.iter_cells() {
        let Some(fuel) = fuel_models::by_number(f) else {
            continue;
        };
        let upslope = terrain.upslope_heading_rad(c);
        let fire = cell_fire(
            fuel,
            landscape.canopy_at(c),
            &landscape.moisture,
            landscape.foliar_moisture,
            wind.speed_mps * FT_PER_MIN_PER_MPS,
            heading - upslope,
            terrain.slope_fraction(c),
        );
        spread[c] = CellSpread {
            head_ros_mps: fire.head_ros_mps,
            head_heading_rad: upslope + fire.head_from_upslope_rad,
            eccentricity: fire.eccentricity(),
        };
    }
    spread
}
