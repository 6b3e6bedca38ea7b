//! `emberpath departure`: the latest safe departure from every road cell, as a picture and a
//! GeoTIFF.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;

use emberpath::scenario::Scenario;
use emberpath::sim::World;

/// Map the latest safe departure: minutes left to leave each road cell.
///
/// Runs the scenario to --at-s, makes the ensemble forecast of fire and smoke there, and for
/// every road cell finds the latest time one can leave it and still reach an exit passing every
/// cell at least the scenario's safety margin before the forecast's --quantile of its unusable
/// times (one reverse search from the exits). The PNG colours road cells by minutes left
/// (legend at the bottom: dark red none, red under 5, orange 5–15, yellow 15–30, light green
/// 30–60, green more than 60 or not threatened within the forecast's horizon), over the ground
/// burned so far. --geotiff writes
/// the minutes as 32-bit floats (no-data −9999 off road), georeferenced when the map is.
#[derive(Debug, Args)]
pub struct DepartureArgs {
    /// Scenario file (TOML); default: the embedded default scene.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Simulated time at which to make the map, seconds.
    #[arg(long, default_value_t = 0.0)]
    at_s: f64,
    /// Quantile of the members' unusable times to keep the margin against, in (0, 1): 0.1
    /// means a departure that stays safe in 90 % of the members.
    #[arg(long, default_value_t = 0.1)]
    quantile: f64,
    /// The picture (PNG).
    #[arg(long)]
    out: PathBuf,
    /// The minutes left as a GeoTIFF too.
    #[arg(long)]
    geotiff: Option<PathBuf>,
}

/// The GeoTIFF's no-data value, off road (a cell with no safe departure has negative minutes:
/// minus the forecast's horizon).
const NODATA: f32 = -9999.0;

pub fn run(args: DepartureArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([
        ("--out", Some(args.out.as_path())),
        ("--geotiff", args.geotiff.as_deref()),
    ])?;
    if !(args.quantile > 0.0 && args.quantile < 1.0) {
        bail!(
            "--quantile {}: must be strictly between 0 and 1 (0.1: safe in 90 % of the members)",
            args.quantile
        );
    }
    if !(args.at_s.is_finite() && args.at_s >= 0.0) {
        bail!("--at-s {}: must be a time of 0 s or more", args.at_s);
    }
    let scenario = match &args.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::default_scene().context("building the embedded default scene")?,
    };
    if args.at_s > scenario.file.run.duration_s {
        bail!(
            "--at-s {}: after the end of the run ({} s)",
            args.at_s,
            scenario.file.run.duration_s
        );
    }
    let margin = scenario.file.planner.safety_margin_s;
    let world = World::new(scenario).context("starting the run")?;
    let world = world.environment_at(args.at_s);
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(format!(
        "forecast at {:.0} s: {} members over {:.0} s",
        world.time_s(),
        world.scenario().file.forecast.members,
        world.scenario().file.forecast.horizon_s
    ));
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let outlook = world.run_forecast().context("making the forecast")?;
    bar.finish_and_clear();
    let map = &world.scenario().map;
    let classes = map.classes().as_slice();
    let e = &outlook.ensemble;
    let latest = world
        .latest_departure_under(e, args.quantile)
        .context("searching back from the exits")?;
    let now = world.time_s();
    let minutes: Vec<f32> = latest
        .as_slice()
        .iter()
        .zip(classes)
        .map(|(&l, c)| {
            if !c.is_road() {
                NODATA
            } else if l == f64::NEG_INFINITY {
                // No way out keeps the margin: as if the time to leave had passed long ago.
                -(e.horizon_s() / 60.0) as f32
            } else if l.is_infinite() {
                f32::INFINITY
            } else {
                ((l - now) / 60.0) as f32
            }
        })
        .collect();
    let burned: Vec<bool> = map
        .classes()
        .iter_cells()
        .map(|(c, _)| world.fire_state(c) != emberpath::sim::FireState::Unburned)
        .collect();
    let image = draw(map.width(), map.height(), &minutes, &burned, world.exits());
    emberpath::roads::mask::write_png(&image, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(path) = &args.geotiff {
        // Infinity (never threatened within the horizon) as the horizon: GIS tools handle
        // finite values better.
        let finite: Vec<f32> = minutes
            .iter()
            .map(|&m| {
                if m.is_infinite() {
                    (e.horizon_s() / 60.0) as f32
                } else {
                    m
                }
            })
            .collect();
        emberpath::geo::geotiff::write_f32(
            path,
            map.width(),
            map.height(),
            &finite,
            world.scenario().georef.as_ref(),
            Some(NODATA),
        )
        .with_context(|| format!("writing {}", path.display()))?;
    }
    let road: Vec<f32> = minutes.iter().copied().filter(|&m| m != NODATA).collect();
    let none = road.iter().filter(|&&m| m < 0.0).count();
    let under = |b: f32| road.iter().filter(|&&m| (0.0..b).contains(&m)).count();
    println!(
        "latest safe departure at {now:.0} s (quantile {}, margin {margin:.0} s, exits: {}): {} road cells; no safe departure from {none}, under 5 min left {}, under 15 min {}",
        args.quantile,
        world.exits().len(),
        road.len(),
        under(5.0),
        under(15.0),
    );
    println!("wrote {}", args.out.display());
    if let Some(p) = &args.geotiff {
        println!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn colour_of(minutes: f32) -> [u8; 3] {
    emberpath::style::departure_rgb(minutes)
}

/// The map coloured by minutes left (ground burned so far dark red-brown), exits as white
/// squares, and a legend strip below.
fn draw(
    width: u32,
    height: u32,
    minutes: &[f32],
    burned: &[bool],
    exits: &[emberpath::Cell],
) -> image::RgbImage {
    let legend_h = 28u32;
    let w = width.max(6 * 40);
    let mut img = image::RgbImage::from_pixel(w, height + legend_h, image::Rgb([24, 24, 28]));
    for y in 0..height {
        for x in 0..width {
            let i = (y * width + x) as usize;
            let m = minutes[i];
            if m != NODATA {
                img.put_pixel(x, y, image::Rgb(colour_of(m)));
            } else if burned[i] {
                img.put_pixel(x, y, image::Rgb(emberpath::style::BURNED_RGB));
            }
        }
    }
    for e in exits {
        for dy in -3i64..=3 {
            for dx in -3i64..=3 {
                let (x, y) = (i64::from(e.x) + dx, i64::from(e.y) + dy);
                if x >= 0 && y >= 0 && x < i64::from(width) && y < i64::from(height) {
                    let edge = dx.abs() == 3 || dy.abs() == 3;
                    let c = if edge { [0, 0, 0] } else { [255, 255, 255] };
                    img.put_pixel(x as u32, y as u32, image::Rgb(c));
                }
            }
        }
    }
    // Legend: a swatch per class with its lower bound in minutes ("-" for none, "60+").
    let labels = ["-", "0", "5", "15", "30", "60+"];
    let box_w = w / 6;
    for (k, ((_, colour), label)) in emberpath::style::DEPARTURE_CLASSES
        .iter()
        .zip(labels)
        .enumerate()
    {
        let x0 = k as u32 * box_w;
        for y in height + 2..height + 12 {
            for x in x0 + 2..x0 + box_w - 2 {
                img.put_pixel(x, y, image::Rgb(*colour));
            }
        }
        draw_text(&mut img, x0 + 4, height + 15, label);
    }
    img
}

/// Draws `text` (digits, `+`, `-`) in a 3×5 pixel font scaled 2×, white.
fn draw_text(img: &mut image::RgbImage, x0: u32, y0: u32, text: &str) {
    const GLYPHS: [(char, [u8; 5]); 12] = [
        ('0', [0b111, 0b101, 0b101, 0b101, 0b111]),
        ('1', [0b010, 0b110, 0b010, 0b010, 0b111]),
        ('2', [0b111, 0b001, 0b111, 0b100, 0b111]),
        ('3', [0b111, 0b001, 0b111, 0b001, 0b111]),
        ('4', [0b101, 0b101, 0b111, 0b001, 0b001]),
        ('5', [0b111, 0b100, 0b111, 0b001, 0b111]),
        ('6', [0b111, 0b100, 0b111, 0b101, 0b111]),
        ('7', [0b111, 0b001, 0b010, 0b010, 0b010]),
        ('8', [0b111, 0b101, 0b111, 0b101, 0b111]),
        ('9', [0b111, 0b101, 0b111, 0b001, 0b111]),
        ('+', [0b000, 0b010, 0b111, 0b010, 0b000]),
        ('-', [0b000, 0b000, 0b111, 0b000, 0b000]),
    ];
    let mut x = x0;
    for ch in text.chars() {
        if let Some((_, rows)) = GLYPHS.iter().find(|(c, _)| *c == ch) {
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..3u32 {
                    if bits >> (2 - col) & 1 == 1 {
                        for (sx, sy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let (px, py) = (x + col * 2 + sx, y0 + r as u32 * 2 + sy);
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, image::Rgb([255, 255, 255]));
                            }
                        }
                    }
                }
            }
        }
        x += 8;
    }
}
