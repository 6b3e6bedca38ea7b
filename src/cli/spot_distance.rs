//! `emberpath spot-distance`: Albini's maximum spotting distance.

use std::process::ExitCode;

use anyhow::bail;
use clap::{Args, ValueEnum};
use serde_json::json;

use emberpath::fire::spot::{Location, Source, Species, Terrain, spotting};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SourceArg {
    TorchingTrees,
    BurningPile,
    SurfaceFire,
}

/// Maximum spotting distance from torching trees, a burning pile or a surface fire.
///
/// Albini's firebrand models as behave codes them: the firebrand's height from its source, then
/// the distance the 20-ft wind carries it over cover of a given height (halved with
/// --open-canopy), on flat ground and over ridge-to-valley terrain.
#[derive(Debug, Args)]
pub struct SpotDistanceArgs {
    #[arg(long, value_enum)]
    source: SourceArg,
    /// 20-ft wind speed, mph.
    #[arg(long, allow_hyphen_values = true)]
    wind20_mph: f64,
    /// Height of the cover downwind, ft.
    #[arg(long, allow_hyphen_values = true)]
    cover_height_ft: f64,
    /// The canopy downwind is open (behave halves the cover height).
    #[arg(long)]
    open_canopy: bool,
    /// Where the spot fire lands: ridge-top, midslope-windward, midslope-leeward, valley-bottom.
    #[arg(long, default_value = "ridge-top")]
    location: String,
    /// Horizontal distance from ridge to valley, mi (0: flat).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    ridge_to_valley_mi: f64,
    /// Elevation difference from ridge to valley, ft (0: flat).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    ridge_to_valley_ft: f64,
    /// Torching trees: species in kebab case (engelmann-spruce, douglas-fir, …).
    #[arg(long)]
    species: Option<String>,
    /// Torching trees: diameter at breast height, in.
    #[arg(long, allow_hyphen_values = true)]
    dbh_in: Option<f64>,
    /// Torching trees: tree height, ft.
    #[arg(long, allow_hyphen_values = true)]
    tree_height_ft: Option<f64>,
    /// Torching trees: how many torch together.
    #[arg(long, allow_hyphen_values = true)]
    trees: Option<f64>,
    /// Burning pile: flame height, ft.
    #[arg(long, allow_hyphen_values = true)]
    flame_height_ft: Option<f64>,
    /// Surface fire: flame length, ft.
    #[arg(long, allow_hyphen_values = true)]
    flame_length_ft: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn within(flag: &str, value: Option<f64>, lo: f64, hi: f64, source: &str) -> anyhow::Result<f64> {
    let Some(v) = value else {
        bail!("{flag}: needed for --source {source}");
    };
    if !(v.is_finite() && v >= lo && v <= hi) {
        bail!("{flag} {v}: must be from {lo} to {hi}");
    }
    Ok(v)
}

pub fn run(args: SpotDistanceArgs) -> anyhow::Result<ExitCode> {
    within("--wind20-mph", Some(args.wind20_mph), 0.0, 134.2, "")?;
    within(
        "--cover-height-ft",
        Some(args.cover_height_ft),
        0.0,
        400.0,
        "",
    )?;
    within(
        "--ridge-to-valley-mi",
        Some(args.ridge_to_valley_mi),
        0.0,
        100.0,
        "",
    )?;
    within(
        "--ridge-to-valley-ft",
        Some(args.ridge_to_valley_ft),
        0.0,
        30_000.0,
        "",
    )?;
    let Some(location) = Location::parse(&args.location) else {
        bail!(
            "--location {}: choose ridge-top, midslope-windward, midslope-leeward or valley-bottom",
            args.location
        );
    };
    let source = match args.source {
        SourceArg::TorchingTrees => {
            let name = args.species.as_deref().unwrap_or("");
            let Some(species) = Species::parse(name) else {
                let names: Vec<&str> = Species::ALL.iter().map(|s| s.name()).collect();
                bail!(
                    "--species {name:?}: give one of {} for --source torching-trees",
                    names.join(", ")
                );
            };
            let s = "torching-trees";
            Source::TorchingTrees {
                species,
                dbh_in: within("--dbh-in", args.dbh_in, 0.1, 400.0, s)?,
                tree_height_ft: within("--tree-height-ft", args.tree_height_ft, 0.1, 400.0, s)?,
                trees: within("--trees", args.trees, 1.0, 1000.0, s)?,
            }
        }
        SourceArg::BurningPile => Source::BurningPile {
            flame_height_ft: within(
                "--flame-height-ft",
                args.flame_height_ft,
                0.0,
                500.0,
                "burning-pile",
            )?,
        },
        SourceArg::SurfaceFire => Source::SurfaceFire {
            flame_length_ft: within(
                "--flame-length-ft",
                args.flame_length_ft,
                0.0,
                500.0,
                "surface-fire",
            )?,
        },
    };
    let terrain = Terrain {
        location,
        ridge_to_valley_mi: args.ridge_to_valley_mi,
        ridge_to_valley_ft: args.ridge_to_valley_ft,
    };
    let s = spotting(
        &source,
        args.wind20_mph,
        args.cover_height_ft,
        args.open_canopy,
        &terrain,
    );
    let numbers = [
        s.flat_distance_mi,
        s.mountain_distance_mi,
        s.firebrand_height_ft,
        s.cover_height_used_ft,
    ];
    if numbers.iter().any(|v| !v.is_finite()) {
        bail!("these inputs give a non-finite distance: nothing printed");
    }
    if args.json {
        let mut out = json!({
            "flat_distance_mi": s.flat_distance_mi,
            "mountain_distance_mi": s.mountain_distance_mi,
            "firebrand_height_ft": s.firebrand_height_ft,
            "cover_height_used_ft": s.cover_height_used_ft,
        });
        if matches!(source, Source::TorchingTrees { .. }) {
            out["torch_flame_height_ft"] = json!(s.torch_flame_height_ft);
            out["torch_flame_ratio"] = json!(s.torch_flame_ratio);
            out["torch_flame_duration"] = json!(s.torch_flame_duration);
        }
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "firebrand height {:.1} ft over cover {:.1} ft",
            s.firebrand_height_ft, s.cover_height_used_ft
        );
        println!("flat_distance_mi     {:.6}", s.flat_distance_mi);
        println!("mountain_distance_mi {:.6}", s.mountain_distance_mi);
    }
    Ok(ExitCode::SUCCESS)
}
