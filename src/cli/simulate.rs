//! `emberpath simulate`: a headless run of a scenario.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;

#[cfg(not(feature = "app"))]
use super::without_app::{Recorder, Sink};
#[cfg(feature = "app")]
use emberpath::record::{Recorder, Sink};
use emberpath::scenario::MAX_WIND_MPS;
use emberpath::scenario::Scenario;
use emberpath::sim::World;

/// Simulate a scenario headless (fire, smoke, evacuee, re-planning).
///
/// Run a scenario headless: fire and smoke spread, the evacuee follows its route and re-plans
/// when fire or smoke blocks it. Prints a summary (or JSON with --json). Without --scenario it
/// runs the embedded default scene.
///
/// Wind directions are where the wind blows FROM, in degrees clockwise from north (270 = from
/// the west); speeds are in m/s.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); default: the embedded default scene.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// What-if: the wind speed in m/s for the whole run (replaces the schedule's speeds).
    #[arg(long, allow_hyphen_values = true)]
    wind_speed_mps: Option<f64>,
    /// What-if: the direction the wind blows from, degrees clockwise from north, 0–360.
    #[arg(long, allow_hyphen_values = true)]
    wind_from_deg: Option<f64>,
    /// Seed of the fire and smoke randomness (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Record the run to a Rerun file (.rrd); it is complete on every exit: Ctrl-C, SIGTERM or
    /// SIGHUP finish it (a second signal removes it instead).
    #[arg(long, group = "sink")]
    rrd: Option<PathBuf>,
    /// Stream the run to a newly started Rerun viewer.
    #[arg(long, group = "sink")]
    spawn: bool,
    /// Stream the run to a Rerun viewer at this gRPC URL (e.g. rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, group = "sink")]
    connect: Option<String>,
    /// With --connect: how long to wait for the viewer to answer before failing, seconds.
    #[arg(long, default_value_t = 10.0, requires = "connect", value_parser = parse_wait)]
    connect_wait: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Write the route travelled as a GeoJSON LineString (WGS84) with its cost, length, travel
    /// time, planner and outcome; needs a georeferenced map (e.g. `map.kind = "osm"`).
    #[arg(long)]
    route_geojson: Option<PathBuf>,
    /// Write the burned area as GeoJSON MultiPolygons, one every --perimeter-every-s.
    #[arg(long)]
    fire_geojson: Option<PathBuf>,
    /// Draw the end of the run as a PNG: the map in the paper's colours, burned ground dark red,
    /// cells still burning orange (with the Rothermel model: torching orange-red, crowning deep
    /// red, lit by a spot fire magenta), smoke-blocked cells grey, the route travelled red,
    /// start blue, goal yellow.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the fire's arrival (burn time, seconds since the start) as a single-band Float32
    /// GeoTIFF in the map's UTM zone; unburned cells hold the no-data value −9999.
    #[arg(long)]
    burn_time_tif: Option<PathBuf>,
    /// Write the peak smoke concentration of the run (particles per cell, the highest any step
    /// saw) as a Float32 GeoTIFF in the map's UTM zone.
    #[arg(long)]
    smoke_max_tif: Option<PathBuf>,
    /// Seconds between two fire perimeters in --fire-geojson.
    #[arg(long, default_value_t = 600.0, value_parser = super::parse_positive)]
    perimeter_every_s: f64,
}

/// A wait of 0 to 3600 seconds.
fn parse_wait(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| (0.0..=3600.0).contains(v))
        .ok_or_else(|| format!("expected seconds from 0 to 3600, got {text:?}"))
}

pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    #[cfg(not(feature = "app"))]
    if args.rrd.is_some() || args.spawn || args.connect.is_some() {
        return Err(super::without_app::missing(
            "a Rerun recording (--rrd, --spawn, --connect)",
        ));
    }
    super::check_outputs([
        ("--rrd", args.rrd.as_deref()),
        ("--out", args.out.as_deref()),
        ("--route-geojson", args.route_geojson.as_deref()),
        ("--fire-geojson", args.fire_geojson.as_deref()),
        ("--burn-time-tif", args.burn_time_tif.as_deref()),
        ("--smoke-max-tif", args.smoke_max_tif.as_deref()),
    ])?;
    if let Some(d) = args.wind_from_deg
        && !(0.0..=360.0).contains(&d)
    {
        bail!(
            "--wind-from-deg {d}: must be between 0 and 360 degrees (the direction the wind blows from)"
        );
    }
    if let Some(v) = args.wind_speed_mps
        && !(v.is_finite() && (0.0..=MAX_WIND_MPS).contains(&v))
    {
        bail!("--wind-speed-mps {v}: must be a speed from 0 to {MAX_WIND_MPS} m/s");
    }
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => Scenario::default_scene().context("building the embedded default scene")?,
    };
    for w in &mut scenario.file.weather {
        if let Some(v) = args.wind_speed_mps {
            w.wind_speed_mps = v;
        }
        if let Some(d) = args.wind_from_deg {
            w.wind_from_deg = d;
        }
    }
    if let Some(seed) = args.seed {
        scenario.file.run.seed = seed;
    }
    if args.fire_geojson.is_some() {
        // Checked before the run: each snapshot is a polygon set of the whole burned area.
        let count = (scenario.file.run.duration_s / args.perimeter_every_s).ceil() + 1.0;
        emberpath::limits::current()
            .snapshots(count.min(u64::MAX as f64) as u64)
            .with_context(|| {
                format!(
                    "--perimeter-every-s {} over a {} s run",
                    args.perimeter_every_s, scenario.file.run.duration_s
                )
            })?;
    }
    if (args.route_geojson.is_some() || args.fire_geojson.is_some()) && scenario.georef.is_none() {
        bail!(
            "{}: GeoJSON export needs a georeferenced map (map.kind = \"osm\", or a mask with a .geo.json beside it)",
            scenario.name
        );
    }
    if (args.burn_time_tif.is_some() || args.smoke_max_tif.is_some()) && scenario.georef.is_none() {
        bail!(
            "{}: a GeoTIFF for GIS needs a georeferenced map (map.kind = \"osm\", or a mask with a .geo.json beside it)",
            scenario.name
        );
    }
    if args.smoke_max_tif.is_some() && !scenario.file.smoke.enabled {
        bail!(
            "--smoke-max-tif: smoke is off in {} (smoke.enabled = false)",
            scenario.name
        );
    }
    for (snapped_from, to) in &scenario.snapped {
        if snapped_from != to {
            eprintln!("snapped {snapped_from} to the nearest road cell {to}");
        }
    }
    let total_steps = (scenario.file.run.duration_s / scenario.file.run.step_s).ceil() as u64;
    let name = scenario.name.clone();
    let mut world = World::new(scenario).context("planning the first route")?;
    let sink = match (&args.rrd, args.spawn, &args.connect) {
        (Some(p), _, _) => Some(Sink::File(p.clone())),
        (_, true, _) => Some(Sink::Spawn { viewer: None }),
        (_, _, Some(url)) => Some(Sink::Connect {
            url: url.clone(),
            wait: std::time::Duration::from_secs_f64(args.connect_wait),
        }),
        _ => None,
    };
    // From here a first signal (INT, TERM or HUP) stops the run and finishes the recording.
    let finishing = super::signals::Finishing::start();
    let interrupted = super::signals::interrupted;
    // Open the recording before the run, so a path that cannot be written fails at once.
    let mut recorder = sink
        .as_ref()
        .map(|s| Recorder::open(s, &world))
        .transpose()?;
    let bar = indicatif::ProgressBar::new(total_steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {msg} [{bar:40}] step {pos}/{len} ({eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(name.clone());
    let mut record_error = None;
    // The peak smoke concentration per cell, kept only when asked for.
    let mut smoke_max: Option<Vec<f32>> = args.smoke_max_tif.as_ref().map(|_| {
        let m = &world.scenario().map;
        vec![0.0; m.width() as usize * m.height() as usize]
    });
    while !world.is_finished() && !interrupted() {
        world.step();
        bar.set_position(world.steps());
        if let (Some(peak), Some(smoke)) = (&mut smoke_max, world.smoke()) {
            for (p, &c) in peak.iter_mut().zip(smoke.concentration().as_slice()) {
                *p = p.max(c);
            }
        }
        if let Some(r) = &mut recorder
            && let Err(e) = r.log_step(&world)
        {
            record_error = Some(e);
            break;
        }
    }
    bar.finish_and_clear();
    if let Some(r) = recorder {
        let path = r.path().map(|p| p.display().to_string());
        r.finish().context("finishing the recording")?;
        if let Some(p) = path {
            eprintln!("recorded {p}");
        }
    }
    if let Some(e) = record_error {
        return Err(e).context("recording the run");
    }
    drop(finishing);
    if interrupted() {
        eprintln!(
            "interrupted at step {}: the recording holds the run so far",
            world.steps()
        );
        return Ok(ExitCode::from(130));
    }
    let summary = world.summary();
    export_geojson(&args, &world, &summary)?;
    export_geotiffs(&args, &world, smoke_max.as_deref())?;
    // Several groups of people: each runs on its own (no congestion), after the first.
    let groups: Vec<(emberpath::Cell, u32, emberpath::sim::Summary)> = {
        let s = world.scenario();
        let mut out = vec![(s.people[0].0, s.people[0].1, summary.clone())];
        for (k, &(start, people)) in s.people.iter().enumerate().skip(1) {
            let mut w = World::new(s.for_group(k))
                .with_context(|| format!("planning the first route of evacuees[{}]", k - 1))?;
            w.run(|_| {});
            out.push((start, people, w.summary()));
        }
        out
    };
    if let Some(out) = &args.out {
        let image = draw_end(&world);
        emberpath::roads::mask::write_png(&image, out)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    let count = |o: emberpath::sim::Outcome| -> u32 {
        groups
            .iter()
            .filter(|g| g.2.outcome == o)
            .map(|g| g.1)
            .sum()
    };
    if args.json && groups.len() > 1 {
        let list: Vec<serde_json::Value> = groups
            .iter()
            .map(|(start, people, s)| {
                serde_json::json!({"start": [start.x, start.y], "people": people, "summary": s})
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "people": groups.iter().map(|g| g.1).sum::<u32>(),
                "escaped": count(emberpath::sim::Outcome::Escaped),
                "overtaken": count(emberpath::sim::Outcome::Overtaken),
                "trapped": count(emberpath::sim::Outcome::Trapped),
                "groups": list,
            })
        );
    } else if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("scenario      {name}");
        let exits: Vec<String> = world.exits().iter().map(|c| c.to_string()).collect();
        println!(
            "planner       {} from {} to {} {}",
            world.scenario().file.planner.kind,
            world.start(),
            if exits.len() == 1 { "exit" } else { "exits" },
            exits.join(", ")
        );
        println!("outcome       {:?}", summary.outcome);
        if groups.len() > 1 {
            let total: u32 = groups.iter().map(|g| g.1).sum();
            println!(
                "people        {total}: {} escaped, {} overtaken, {} trapped (no congestion model)",
                count(emberpath::sim::Outcome::Escaped),
                count(emberpath::sim::Outcome::Overtaken),
                count(emberpath::sim::Outcome::Trapped)
            );
            for (start, people, s) in &groups {
                println!(
                    "  from {start}: {people} {}, {} after {:.0} s",
                    if *people == 1 { "person" } else { "people" },
                    s.outcome.name(),
                    s.travel_time_s
                );
            }
        }
        if let Some(p) = summary.p_safe_at_departure {
            println!(
                "P(safe)       {:.0} % at departure (members in which the first route keeps the margin)",
                p * 100.0
            );
        }
        println!(
            "steps         {} ({} re-plans)",
            summary.steps, summary.replans
        );
        println!(
            "route         cost {:.1}, {:.0} m, {:.0} s",
            summary.route_cost, summary.route_length_m, summary.travel_time_s
        );
        if let Some(c) = summary.route_cost_without_fire {
            println!("without fire  cost {c:.1} (the first plan)");
        }
        match summary.min_margin_s {
            Some(m) => println!(
                "safety margin {m:.0} s (smallest time between passing a cell and fire reaching it)"
            ),
            None => println!("safety margin fire reached none of the cells passed"),
        }
        println!(
            "burned        {} cells; smoke blocks {} cells",
            summary.burned_cells, summary.smoke_blocked_cells
        );
        for e in world
            .events()
            .iter()
            .rev()
            .take(3)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
        {
            println!("  step {:>4}  {}", e.step, e.text);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The end of the run as a picture (see `--out`).
fn draw_end(world: &World) -> image::RgbImage {
    use emberpath::sim::FireState;
    use emberpath::style;
    let smoke = world.smoke().map(|s| s.blocked());
    // Burning cells by how they burn, where the model tells (as the app's "how it burns").
    let model = world.fire_model();
    let map = &world.scenario().map;
    emberpath::roads::mask::draw_route_over(
        map,
        |c| match world.fire_state(c) {
            FireState::Burning => {
                let (spot_fire, fire_type) =
                    model.how_it_burns(c.y as usize * map.width() as usize + c.x as usize);
                Some(style::burning_rgb(spot_fire, fire_type))
            }
            FireState::Burned => Some(style::BURNED_RGB),
            FireState::Unburned => smoke.is_some_and(|b| b.get(c)).then_some(style::SMOKE_RGB),
        },
        &world.travelled(),
        world.start(),
        world.goal(),
    )
}

/// The route travelled and the fire's perimeters as GeoJSON, when asked for.
fn export_geojson(
    args: &SimulateArgs,
    world: &World,
    summary: &emberpath::sim::Summary,
) -> anyhow::Result<()> {
    use emberpath::geo::geojson;
    let Some(georef) = &world.scenario().georef else {
        return Ok(());
    };
    let write = |path: &PathBuf, value: ::geojson::FeatureCollection| -> anyhow::Result<()> {
        let text = serde_json::to_string(&value)?;
        emberpath::io::write_atomically(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    };
    if let Some(path) = &args.route_geojson {
        let feature = geojson::route_feature(
            georef,
            &world.travelled(),
            serde_json::json!({
                "planner": world.scenario().file.planner.kind,
                "outcome": summary.outcome,
                "cost": summary.route_cost,
                "length_m": summary.route_length_m,
                "travel_time_s": summary.travel_time_s,
                "min_margin_s": summary.min_margin_s,
            }),
        );
        write(path, geojson::feature_collection(vec![feature]))?;
    }
    if let Some(path) = &args.fire_geojson {
        let end = world.time_s();
        let mut times = Vec::new();
        let mut t = args.perimeter_every_s;
        while t < end {
            times.push(t);
            t += args.perimeter_every_s;
        }
        times.push(end);
        let features = geojson::fire_perimeters(georef, world.burn_time_s(), &times);
        write(path, geojson::feature_collection(features))?;
    }
    Ok(())
}

/// The no-data value of the burn-time GeoTIFF (unburned cells).
const BURN_TIME_NODATA: f32 = -9999.0;

/// `--burn-time-tif` and `--smoke-max-tif` (their maps were checked for a georeference).
fn export_geotiffs(
    args: &SimulateArgs,
    world: &World,
    smoke_max: Option<&[f32]>,
) -> anyhow::Result<()> {
    let map = &world.scenario().map;
    let georef = world.scenario().georef.as_ref();
    let (w, h) = (map.width(), map.height());
    if let Some(path) = &args.burn_time_tif {
        let values: Vec<f32> = world
            .burn_time_s()
            .as_slice()
            .iter()
            .map(|&t| {
                if t.is_finite() {
                    t as f32
                } else {
                    BURN_TIME_NODATA
                }
            })
            .collect();
        emberpath::geo::geotiff::write_f32(path, w, h, &values, georef, Some(BURN_TIME_NODATA))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let (Some(path), Some(peak)) = (&args.smoke_max_tif, smoke_max) {
        emberpath::geo::geotiff::write_f32(path, w, h, peak, georef, None)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
