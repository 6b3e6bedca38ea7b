//! Real-world input benchmark: importing the Andorra OpenStreetMap extract at 10 m cells (PBF
//! and gzipped XML) and Sentinel-2 fire detection on the 400×400 scene, from ../shared/data.
//! `cargo bench --bench import`.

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
}
