//! `emberpath import-osm`: an OpenStreetMap extract → a road-condition PNG and its georeference.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use emberpath::geo::osm::{ImportOptions, import};
use emberpath::geo::{Georef, LonLatBox};
use emberpath::roads::mask;

/// Draw the roads of an OpenStreetMap extract (.osm, .osm.gz, .osm.pbf) as a road-condition PNG
/// (green good, white bad, black background) in the UTM zone of the area's centre, with its
/// georeference beside it as NAME.geo.json. Paved main roads are good; tracks (grade 2–5 or
/// ungraded), unpaved surfaces and rough smoothness are bad; footways and paths only with
/// --include-paths.
#[derive(Debug, Args)]
pub struct ImportOsmArgs {
    /// The OSM file.
    file: PathBuf,
    /// Cell size, metres.
    #[arg(long, default_value_t = 10.0, value_parser = super::parse_cell_size)]
    cell_size_m: f64,
    /// Only this box, degrees: WEST,SOUTH,EAST,NORTH (default: all the roads).
    #[arg(long, allow_hyphen_values = true)]
    bbox: Option<String>,
    /// Footways, paths, steps, cycleways and bridleways as bad roads.
    #[arg(long)]
    include_paths: bool,
    /// Where to write the PNG (the georeference goes beside it).
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: ImportOsmArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([("--out", Some(args.out.as_path()))])?;
    let bbox = args
        .bbox
        .as_deref()
        .map(|text| LonLatBox::parse(text).with_context(|| format!("--bbox {text}")))
        .transpose()?;
    let options = ImportOptions {
        cell_size_m: args.cell_size_m,
        bbox,
        include_paths: args.include_paths,
    };
    let timer = Instant::now();
    let imported = import(&args.file, &options)
        .with_context(|| format!("importing {}", args.file.display()))?;
    let import_ms = timer.elapsed().as_secs_f64() * 1e3;
    let map = &imported.map;
    mask::write_map_png(map, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    imported
        .georef
        .write_sidecar(&args.out)
        .context("writing the georeference")?;
    let gis = imported
        .georef
        .write_gis_sidecars(&args.out)
        .context("writing the world file and GDAL's .aux.xml")?;
    let (_, good, bad) = map.class_counts();
    let (largest, total) = map.largest_component_4();
    let share = if total == 0 {
        0.0
    } else {
        largest as f64 / total as f64
    };
    let sidecar = Georef::sidecar_path(&args.out);
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "out": args.out,
                "georef": sidecar,
                "world_file": gis[0],
                "aux_xml": gis[1],
                "crs": imported.georef.crs,
                "width": map.width(),
                "height": map.height(),
                "cell_size_m": map.cell_size_m(),
                "nodes": imported.counts.nodes,
                "ways": imported.counts.ways,
                "roads": imported.counts.roads,
                "good_cells": good,
                "bad_cells": bad,
                "largest_component_share": share,
                "import_ms": import_ms,
            })
        );
    } else {
        println!(
            "{}: {} nodes, {} ways, {} roads drawn in {:.0} ms",
            args.file.display(),
            imported.counts.nodes,
            imported.counts.ways,
            imported.counts.roads,
            import_ms
        );
        println!(
            "wrote {} ({}×{} cells of {} m, {}), {}, {} and {}",
            args.out.display(),
            map.width(),
            map.height(),
            map.cell_size_m(),
            imported.georef.crs,
            sidecar.display(),
            gis[0].display(),
            gis[1].display()
        );
        println!(
            "road cells: {good} good, {bad} bad; {:.1} % in one 4-connected network",
            share * 100.0
        );
    }
    Ok(ExitCode::SUCCESS)
}
