//! `emberpath detect-fire`: active fire in a Sentinel-2 scene → clusters and a mask.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use image::{Rgb, RgbImage};

use emberpath::geo::sentinel::{Baseline, MIN_B12, RATIO_B12_B11, detect};
use emberpath::roads::mask;

/// Find active fire in a Sentinel-2 GeoTIFF: reflectance (DN − 1000)/10000 (processing baseline
/// 04.00 and later; --before-baseline-04 for DN/10000), fire where B12/B11 ≥ 1.4 and B12 ≥ 0.15
/// (and B12 > B8A when B8A is there), 8-connected clusters → fire sources.
#[derive(Debug, Args)]
pub struct DetectFireArgs {
    /// The GeoTIFF.
    file: PathBuf,
    /// The file's bands in order, e.g. B9,B11,B12 (default: the names in its metadata).
    #[arg(long, value_delimiter = ',')]
    bands: Vec<String>,
    /// The product predates processing baseline 04.00 (no +1000 offset in its numbers).
    #[arg(long)]
    before_baseline_04: bool,
    /// Print the detection as JSON.
    #[arg(long)]
    json: bool,
    /// Write the fire mask as a PNG (fire red on black).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: DetectFireArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([("--out", args.out.as_deref())])?;
    let baseline = if args.before_baseline_04 {
        Baseline::NoOffset
    } else {
        Baseline::Offset
    };
    let detection = detect(&args.file, &args.bands, baseline)
        .with_context(|| format!("detecting fire in {}", args.file.display()))?;
    if let Some(out) = &args.out {
        let mut img = RgbImage::new(detection.width as u32, detection.height as u32);
        for (x, y, p) in img.enumerate_pixels_mut() {
            if detection.mask.get(emberpath::Cell::new(x, y)) {
                *p = Rgb(emberpath::style::DETECTED_FIRE_RGB);
            }
        }
        mask::write_png(&img, out).with_context(|| format!("writing {}", out.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&detection)?);
    } else {
        println!(
            "{}: {}×{} px{}; rule B12/B11 ≥ {RATIO_B12_B11}, B12 ≥ {MIN_B12}",
            args.file.display(),
            detection.width,
            detection.height,
            detection
                .crs
                .as_deref()
                .map(|c| format!(", {c}"))
                .unwrap_or_default()
        );
        println!(
            "{} fire pixels in {} clusters",
            detection.fire_pixels,
            detection.clusters.len()
        );
        for c in detection.clusters.iter().take(10) {
            println!(
                "  {:>5} px at pixel ({:.1}, {:.1}), map ({:.0}, {:.0}), lon {:.5} lat {:.5}",
                c.pixels,
                c.centroid_px[0],
                c.centroid_px[1],
                c.centroid_map[0],
                c.centroid_map[1],
                c.longitude,
                c.latitude
            );
        }
        if let Some(out) = &args.out {
            println!("wrote {}", out.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
