//! Real-world input benchmark: importing the Andorra OpenStreetMap extract at 10 m cells (PBF
//! and gzipped XML) and Sentinel-2 fire detection on the 400×400 scene, from ../shared/data;
//! then the fire perimeters' tracer: ours (cell edges) beside the `contour` crate's marching
//! squares on the default scene's burned area. `cargo bench --bench import`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use emberpath::geo::osm::{ImportOptions, import};
use emberpath::geo::sentinel::{Baseline, detect};

/// Median and fastest of `runs` timed calls, milliseconds.
fn time_ms(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    f(); // warm the page cache
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times[0])
}

fn data(rel: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel);
    if path.exists() {
        Some(path)
    } else {
        println!("skipped: {} not found", path.display());
        None
    }
}

fn main() {
    let options = ImportOptions {
        cell_size_m: 10.0,
        bbox: None,
        include_paths: false,
    };
    for rel in ["osm/andorra.osm.pbf", "osm/andorra.osm.gz"] {
        let Some(path) = data(rel) else { continue };
        let mut cells = (0, 0);
        let (median, best) = time_ms(10, || {
            let imported = import(&path, &options).expect("Andorra imports");
            cells = (imported.map.width(), imported.map.height());
        });
        println!(
            "import {rel} at 10 m ({}×{} cells): median {median:.1} ms, best {best:.1} ms",
            cells.0, cells.1
        );
    }
    if let Some(path) = data("sentinel2/G90292_20230514.tif") {
        let mut found = 0;
        let (median, best) = time_ms(30, || {
            found = detect(&path, &[], Baseline::Offset)
                .expect("detection")
                .fire_pixels;
        });
        println!(
            "detect-fire on the 400×400 scene ({found} fire pixels): median {median:.2} ms, best {best:.2} ms"
        );
    }
    perimeters();
}

/// Both tracers on the burned area of the default scene at the end of its run and of a
/// longer Rothermel run on it, side by side: time and the area they enclose.
fn perimeters() {
    use emberpath::geo::geojson::{contour_outline, rings_area_cells, trace_rings};
    use emberpath::grid::BitGrid;
    use emberpath::scenario::Scenario;
    use emberpath::sim::World;
    let mut scenario = Scenario::default_scene().expect("default scene");
    scenario.file.evacuee.speed_good_mps = 0.01; // the evacuee stays, the fire runs its hour
    scenario.file.evacuee.speed_bad_mps = 0.01;
    let mut world = World::new(scenario).expect("world");
    while !world.is_finished() {
        world.step();
    }
    let burn = world.burn_time_s();
    let mut mask = BitGrid::new(burn.width(), burn.height());
    for (c, &t) in burn.iter_cells() {
        if t.is_finite() {
            mask.set(c, true);
        }
    }
    let burned = mask.count_ones();
    for round in 0..2 {
        let mut ours_area = 0.0;
        let (ours_ms, _) = time_ms(5, || {
            ours_area = rings_area_cells(&trace_rings(&mask));
        });
        let mut theirs = (0.0, 0);
        let (theirs_ms, _) = time_ms(5, || {
            let m = contour_outline(&mask).expect("contour");
            let area: f64 =
                m.0.iter()
                    .map(|p| {
                        let ring_area = |r: &geo_types::LineString<f64>| {
                            r.0.windows(2)
                                .map(|w| w[0].x * w[1].y - w[1].x * w[0].y)
                                .sum::<f64>()
                                .abs()
                                / 2.0
                        };
                        ring_area(p.exterior()) - p.interiors().iter().map(ring_area).sum::<f64>()
                    })
                    .sum();
            theirs = (area, m.0.len());
        });
        println!(
            "perimeters of {burned} burned cells (round {round}): ours (cell edges) median {ours_ms:.1} ms, area {ours_area:.0} cells; contour crate (marching squares) median {theirs_ms:.1} ms, area {:.0} cells ({:+.2} %), {} polygons",
            theirs.0,
            (theirs.0 / burned as f64 - 1.0) * 100.0,
            theirs.1
        );
    }
}
