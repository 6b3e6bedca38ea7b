//! Every number of a scenario file, checked before anything is built from it: finite, in its
//! stated range, times ordered. Each refusal names the field (`weather[2].time_s`), which
//! [`super::locate`] turns into a line and column.

use super::file::{FireModelKind, MapSource, ScenarioFile};
use super::generate;
use crate::fire::model::MemoryPerCell;
use crate::fire::paper::PAPER_MEMORY;
use crate::fire::surface::ROTHERMEL_MEMORY;

/// A refused field and why.
pub(super) type Refusal = (String, String);

/// The largest cell, metres: beyond it a "map" is a continent per cell.
const MAX_CELL_SIZE_M: f64 = 100_000.0;
/// The strongest wind taken, m/s (a strong hurricane); the fire models' fits end well before.
pub const MAX_WIND_MPS: f64 = 60.0;
/// The longest run, seconds (a year; the budget's steps bound it too).
const MAX_DURATION_S: f64 = 365.0 * 86_400.0;
/// The longest time a field may name (a start, a weather change), seconds (a year).
const MAX_TIME_S: f64 = 365.0 * 86_400.0;
/// The fastest evacuee, m/s (360 km/h).
const MAX_SPEED_MPS: f64 = 100.0;

/// `value` is finite and within `lo..=hi` (`lo_open`: strictly above `lo`).
fn in_range(
    field: &str,
    value: f64,
    lo: f64,
    lo_open: bool,
    hi: f64,
    unit: &str,
) -> Result<(), Refusal> {
    let above = if lo_open { value > lo } else { value >= lo };
    if value.is_finite() && above && value <= hi {
        return Ok(());
    }
    let open = if lo_open {
        format!(" (it must be above {lo})")
    } else {
        String::new()
    };
    Err((
        field.to_string(),
        format!("{value} is outside {lo}–{hi}{unit}{open}"),
    ))
}

/// Checks every number in `file`; the map's own content is checked by its reader.
pub(super) fn check(file: &ScenarioFile) -> Result<(), Refusal> {
    check_map(&file.map)?;
    check_fire(file)?;
    check_weather(file)?;
    check_smoke(file)?;
    let e = &file.evacuee;
    in_range(
        "evacuee.speed_good_mps",
        e.speed_good_mps,
        0.0,
        true,
        MAX_SPEED_MPS,
        " m/s",
    )?;
    in_range(
        "evacuee.speed_bad_mps",
        e.speed_bad_mps,
        0.0,
        true,
        MAX_SPEED_MPS,
        " m/s",
    )?;
    let lonlats = [
        ("evacuee.start_lonlat".to_string(), e.start_lonlat),
        ("evacuee.goal_lonlat".to_string(), e.goal_lonlat),
    ]
    .into_iter()
    .chain(
        e.exits
            .iter()
            .enumerate()
            .map(|(i, x)| (format!("evacuee.exits[{i}].lonlat"), x.lonlat)),
    )
    .chain(
        file.evacuees
            .iter()
            .enumerate()
            .map(|(i, g)| (format!("evacuees[{i}].start_lonlat"), g.start_lonlat)),
    );
    for (field, given) in lonlats {
        if let Some([lon, lat]) = given {
            in_range(&field, lon, -180.0, false, 180.0, "° of longitude")?;
            in_range(&field, lat, -90.0, false, 90.0, "° of latitude")?;
        }
    }
    let p = &file.planner;
    in_range(
        "planner.bad_road_cost",
        p.bad_road_cost,
        0.0,
        true,
        1.0e6,
        "",
    )?;
    in_range(
        "planner.safety_margin_s",
        p.safety_margin_s,
        0.0,
        false,
        MAX_DURATION_S,
        " s",
    )?;
    let r = &file.run;
    in_range("run.step_s", r.step_s, 0.0, true, 3600.0, " s")?;
    in_range(
        "run.duration_s",
        r.duration_s,
        0.0,
        true,
        MAX_DURATION_S,
        " s",
    )?;
    let steps = (r.duration_s / r.step_s).ceil();
    crate::limits::current()
        .steps(steps as u64)
        .map_err(|e| ("run.step_s".to_string(), e.to_string()))?;
    Ok(())
}

fn check_map(map: &MapSource) -> Result<(), Refusal> {
    match map {
        MapSource::Generated { size, .. } => {
            let range = generate::MIN_SIZE..=generate::MAX_SIZE;
            if !range.contains(size) {
                return Err((
                    "map.size".into(),
                    format!(
                        "{size} is outside {}–{}: the generated scene's cells a side",
                        range.start(),
                        range.end()
                    ),
                ));
            }
            crate::limits::current()
                .grid_cells(u64::from(*size), u64::from(*size))
                .map_err(|e| ("map.size".to_string(), e.to_string()))?;
        }
        MapSource::File { cell_size_m, .. } | MapSource::Osm { cell_size_m, .. } => {
            in_range(
                "map.cell_size_m",
                *cell_size_m,
                0.0,
                true,
                MAX_CELL_SIZE_M,
                " m",
            )?;
        }
    }
    Ok(())
}

/// The `[spotting]` section's numbers.
fn check_spotting(p: &crate::fire::firebrands::SpotParams) -> Result<(), Refusal> {
    for (field, value, lo, lo_open, hi, unit) in [
        (
            "firebrands_per_gj",
            p.firebrands_per_gj,
            0.0,
            false,
            1000.0,
            " per GJ",
        ),
        ("mean_jump_m", p.mean_jump_m, 0.0, true, 10_000.0, " m"),
        (
            "intensity_exponent",
            p.intensity_exponent,
            0.0,
            false,
            3.0,
            "",
        ),
        ("wind_exponent", p.wind_exponent, 0.0, false, 3.0, ""),
        (
            "jump_variance_to_mean_m",
            p.jump_variance_to_mean_m,
            0.0,
            false,
            100_000.0,
            " m",
        ),
        (
            "crosswind_sd_fraction",
            p.crosswind_sd_fraction,
            0.0,
            false,
            5.0,
            "",
        ),
        ("temperature_c", p.temperature_c, -50.0, false, 60.0, " °C"),
        (
            "ignition_delay_s",
            p.ignition_delay_s,
            0.0,
            false,
            86_400.0,
            " s",
        ),
    ] {
        in_range(&format!("spotting.{field}"), value, lo, lo_open, hi, unit)?;
    }
    Ok(())
}

fn check_fire(file: &ScenarioFile) -> Result<(), Refusal> {
    let f = &file.fire;
    in_range("fire.max_turn_deg", f.max_turn_deg, 0.0, false, 180.0, "°")?;
    in_range(
        "fire.spread_probability",
        f.spread_probability,
        0.0,
        false,
        1.0,
        "",
    )?;
    if crate::fire::fuel_models::by_number(f.fuel_model).is_none() {
        return Err((
            "fire.fuel_model".into(),
            format!(
                "{}: not a fuel model (1–13, or Scott & Burgan's 101–109, 121–124, 141–149, 161–165, 181–189, 201–204)",
                f.fuel_model
            ),
        ));
    }
    in_range(
        "fire.foliar_moisture_pct",
        f.foliar_moisture_pct,
        30.0,
        false,
        300.0,
        " %",
    )?;
    if let Some(m) = f.moisture_pct {
        for (k, (name, lo, hi)) in [
            ("1-h", 1.0, 100.0),
            ("10-h", 1.0, 100.0),
            ("100-h", 1.0, 100.0),
            ("live herbaceous", 30.0, 300.0),
            ("live woody", 30.0, 300.0),
        ]
        .into_iter()
        .enumerate()
        {
            in_range(
                &format!("fire.moisture_pct[{k}]"),
                m[k],
                lo,
                false,
                hi,
                &format!(" % ({name})"),
            )?;
        }
    }
    check_spotting(&file.spotting)?;
    for (i, s) in f.sources.iter().enumerate() {
        // Any finite time: one after the run's end is a source that never ignites.
        in_range(
            &format!("fire.sources[{i}].start_s"),
            s.start_s,
            0.0,
            false,
            1.0e15,
            " s",
        )?;
        in_range(
            &format!("fire.sources[{i}].radius_cells"),
            s.radius_cells,
            0.0,
            true,
            f64::from(generate::MAX_SIZE) * 100.0,
            " cells",
        )?;
    }
    Ok(())
}

fn check_weather(file: &ScenarioFile) -> Result<(), Refusal> {
    if file.weather.is_empty() {
        return Err(("weather".into(), "at least one entry is needed".into()));
    }
    let mut last: Option<f64> = None;
    for (i, w) in file.weather.iter().enumerate() {
        let field = |name: &str| format!("weather[{i}].{name}");
        in_range(&field("time_s"), w.time_s, 0.0, false, MAX_TIME_S, " s")?;
        if let Some(before) = last
            && w.time_s <= before
        {
            return Err((
                field("time_s"),
                format!(
                    "{} is not after the entry before it ({before} s): entries go in time order",
                    w.time_s
                ),
            ));
        }
        last = Some(w.time_s);
        in_range(
            &field("wind_speed_mps"),
            w.wind_speed_mps,
            0.0,
            false,
            MAX_WIND_MPS,
            " m/s",
        )?;
        in_range(
            &field("wind_from_deg"),
            w.wind_from_deg,
            0.0,
            false,
            360.0,
            "°",
        )?;
    }
    Ok(())
}

fn check_smoke(file: &ScenarioFile) -> Result<(), Refusal> {
    let s = &file.smoke;
    in_range(
        "smoke.threshold",
        f64::from(s.threshold),
        0.0,
        false,
        1.0e6,
        " particles per cell",
    )?;
    in_range("smoke.lifetime_s", s.lifetime_s, 0.0, true, 86_400.0, " s")?;
    in_range(
        "smoke.particles_per_burning_cell",
        s.particles_per_burning_cell,
        0.0,
        false,
        100.0,
        " particles per second",
    )?;
    in_range(
        "smoke.optical_density_per_particle_per_m",
        s.optical_density_per_particle_per_m,
        0.0,
        false,
        100.0,
        " per m",
    )?;
    Ok(())
}

/// What the budget charges a fire model per cell ([`crate::fire::model::MemoryPerCell`]; each
/// model's constant says how it was measured).
fn memory_per_cell(model: FireModelKind) -> MemoryPerCell {
    match model {
        FireModelKind::Paper => PAPER_MEMORY,
        FireModelKind::Rothermel => ROTHERMEL_MEMORY,
    }
}

/// The memory a World of this file on `map` takes, bytes: the World, the forecast ensemble's
/// times a robust planner would hold (any run of `compare` may use one), and one member running
/// (the ensemble runs as many at once as the budget leaves room for, at least one).
pub(super) fn world_bytes(file: &ScenarioFile, map: &crate::roads::RoadMap) -> u64 {
    let cells = u64::from(map.width()) * u64::from(map.height());
    let ensemble = file.forecast.bytes_for(cells as usize);
    let memory = memory_per_cell(file.fire.model);
    cells
        .saturating_mul(memory.world.saturating_add(memory.member))
        .saturating_add(ensemble)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(extra: &str) -> ScenarioFile {
        toml::from_str(&format!("[map]\nkind = \"generated\"\n{extra}")).expect("parses")
    }

    #[test]
    fn nonsense_numbers_are_refused_by_field() {
        for (toml, field) in [
            (
                "[fire]\nspread_probability = 7.5",
                "fire.spread_probability",
            ),
            ("[fire]\nmax_turn_deg = nan", "fire.max_turn_deg"),
            (
                "[fire]\nfoliar_moisture_pct = 5",
                "fire.foliar_moisture_pct",
            ),
            ("[spotting]\nmean_jump_m = 0", "spotting.mean_jump_m"),
            (
                "[spotting]\nfirebrands_per_gj = -1",
                "spotting.firebrands_per_gj",
            ),
            ("[spotting]\ntemperature_c = inf", "spotting.temperature_c"),
            ("[smoke]\nthreshold = -1.0", "smoke.threshold"),
            (
                "[smoke]\nparticles_per_burning_cell = 1e12",
                "smoke.particles_per_burning_cell",
            ),
            ("[evacuee]\nspeed_good_mps = 0.0", "evacuee.speed_good_mps"),
            ("[evacuee]\nspeed_bad_mps = inf", "evacuee.speed_bad_mps"),
            (
                "[[weather]]\ntime_s = nan\nwind_speed_mps = 1.0\nwind_from_deg = 0.0",
                "weather[0].time_s",
            ),
            (
                "[[weather]]\ntime_s = 0.0\nwind_speed_mps = 1e308\nwind_from_deg = 0.0",
                "weather[0].wind_speed_mps",
            ),
            (
                "[[weather]]\ntime_s = 60.0\nwind_speed_mps = 1.0\nwind_from_deg = 0.0\n[[weather]]\ntime_s = 30.0\nwind_speed_mps = 1.0\nwind_from_deg = 0.0",
                "weather[1].time_s",
            ),
            ("[run]\nstep_s = 1e-300", "run.step_s"),
            (
                "[planner]\nsafety_margin_s = -5.0",
                "planner.safety_margin_s",
            ),
            (
                "[evacuee]\nstart_lonlat = [409.0, 10.0]",
                "evacuee.start_lonlat",
            ),
        ] {
            let (got, message) = check(&parsed(toml)).expect_err(toml);
            assert_eq!(got, field, "{toml}: {message}");
        }
        let sized = |size: u32| -> ScenarioFile {
            toml::from_str(&format!("[map]\nkind = \"generated\"\nsize = {size}")).expect("parses")
        };
        assert_eq!(check(&sized(60_000)).expect_err("too big").0, "map.size");
        assert_eq!(
            check(&sized(4_000_000_000)).expect_err("too big").0,
            "map.size"
        );
        assert!(check(&parsed("")).is_ok());
    }
}
