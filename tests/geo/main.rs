//! Real-world inputs: OpenStreetMap roads, an SRTM elevation model and a Sentinel-2 fire
//! detection from ../shared/data (Andorra, and a fire in British Columbia), the GeoJSON they
//! export, and clear errors on bad files.

use std::path::{Path, PathBuf};
use std::process::Output;

#[path = "../common/mod.rs"]
mod common;
mod fuels;
mod gis;
use common::{assert_fails_with, emberpath, scratch, stderr};

use emberpath::geo::dem::Dem;
use emberpath::scenario::Scenario;

fn json_of(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "failed: {}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

/// A file from ../shared/data, or `None` (with a skip line) when the data is absent;
/// with EMBERPATH_REQUIRE_DATA=1 its absence fails the test.
fn data(rel: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel);
    if path.exists() {
        return Some(path.canonicalize().expect("canonical path"));
    }
    assert!(
        std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
        "{} is missing and EMBERPATH_REQUIRE_DATA=1",
        path.display()
    );
    println!("skipped: {} not found", path.display());
    None
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

const ANDORRA_LA_VELLA: [f64; 2] = [1.5211, 42.5078];
const CANILLO: [f64; 2] = [1.5976, 42.5676];

#[test]
fn andorra_roads_import_as_one_network_of_both_classes() {
    let Some(pbf) = data("osm/andorra.osm.pbf") else {
        return;
    };
    let Some(gz) = data("osm/andorra.osm.gz") else {
        return;
    };
    let dir = scratch("andorra");
    let from_pbf = dir.join("pbf.png");
    let v = json_of(&emberpath(&[
        "import-osm",
        s(&pbf),
        "--out",
        s(&from_pbf),
        "--json",
    ]));
    assert_eq!(v["crs"], "EPSG:32631", "Andorra lies in UTM zone 31N: {v}");
    assert_eq!(v["cell_size_m"], 10.0);
    assert!(v["good_cells"].as_u64().expect("count") > 10_000, "{v}");
    assert!(v["bad_cells"].as_u64().expect("count") > 1_000, "{v}");
    let share = v["largest_component_share"].as_f64().expect("share");
    assert!(share >= 0.95, "only {share} of road cells in one network");
    // The grid spans the country (about 30 × 25 km) at 10 m cells.
    let (w, h) = (
        v["width"].as_u64().expect("w"),
        v["height"].as_u64().expect("h"),
    );
    assert!(
        (2000..3500).contains(&w) && (2000..3500).contains(&h),
        "{w}×{h}"
    );
    let sidecar: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("pbf.geo.json")).expect("sidecar beside the PNG"),
    )
    .expect("sidecar JSON");
    assert_eq!(sidecar["crs"], "EPSG:32631");
    assert_eq!(sidecar["width"], v["width"]);

    // The XML extract is the same data: the same picture.
    let from_gz = dir.join("gz.png");
    json_of(&emberpath(&[
        "import-osm",
        s(&gz),
        "--out",
        s(&from_gz),
        "--json",
    ]));
    assert_eq!(
        std::fs::read(&from_pbf).expect("pbf png"),
        std::fs::read(&from_gz).expect("gz png"),
        "the .osm.pbf and .osm.gz extracts drew different maps"
    );
}

#[test]
fn srtm_puts_andorra_la_vella_at_about_a_thousand_metres() {
    let Some(hgt) = data("dem/N42E001.hgt.zip") else {
        return;
    };
    let dem = Dem::load(&hgt).expect("SRTM tile");
    let [lon, lat] = ANDORRA_LA_VELLA;
    let z = dem.sample(lon, lat).expect("inside the tile");
    assert!((1000.0..=1100.0).contains(&z), "Andorra la Vella at {z} m");
    // Pic de Coma Pedrosa, the highest summit, stands near 2,940 m; the tile's top is near it.
    let z = dem.sample(1.4445, 42.5918).expect("inside the tile");
    assert!((2700.0..=3000.0).contains(&z), "Coma Pedrosa at {z} m");
}

#[test]
fn a_route_between_two_andorran_towns_and_a_fire_on_real_terrain() {
    let (Some(pbf), Some(_)) = (data("osm/andorra.osm.pbf"), data("dem/N42E001.hgt.zip")) else {
        return;
    };
    let dir = scratch("route");
    let map = dir.join("andorra.png");
    json_of(&emberpath(&[
        "import-osm",
        s(&pbf),
        "--bbox",
        "1.48,42.49,1.62,42.60",
        "--out",
        s(&map),
        "--json",
    ]));
    let route_json = dir.join("route.geojson");
    let ll = |p: [f64; 2]| format!("{},{}", p[0], p[1]);
    let plan = json_of(&emberpath(&[
        "plan",
        "--map",
        s(&map),
        "--start-lonlat",
        &ll(ANDORRA_LA_VELLA),
        "--goal-lonlat",
        &ll(CANILLO),
        "--geojson",
        s(&route_json),
        "--json",
    ]));
    // The valley road is about 13 km; the straight line about 9 km.
    let length_m = plan["length_m"].as_f64().expect("length");
    assert!((9_000.0..20_000.0).contains(&length_m), "{length_m} m");
    assert!(plan["travel_time_s"].as_f64().expect("time") > length_m / 8.0 - 1.0);
    let fc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&route_json).expect("GeoJSON"))
            .expect("JSON");
    assert_eq!(fc["type"], "FeatureCollection");
    let feature = &fc["features"][0];
    assert_eq!(feature["geometry"]["type"], "LineString");
    for key in ["cost", "length_m", "travel_time_s", "planner"] {
        assert!(
            feature["properties"].get(key).is_some(),
            "no {key}: {feature}"
        );
    }
    let coords = feature["geometry"]["coordinates"]
        .as_array()
        .expect("coords");
    let near = |c: &serde_json::Value, p: [f64; 2]| {
        let (lon, lat) = (c[0].as_f64().expect("lon"), c[1].as_f64().expect("lat"));
        // Within about 200 m.
        (lon - p[0]).abs() < 0.0025 && (lat - p[1]).abs() < 0.002
    };
    assert!(
        near(&coords[0], ANDORRA_LA_VELLA),
        "starts at {}",
        coords[0]
    );
    assert!(
        near(&coords[coords.len() - 1], CANILLO),
        "ends at {}",
        coords[coords.len() - 1]
    );

    // The same trip as the shipped scenario, on SRTM terrain, with a Rothermel fire across the
    // valley road (its paths lead to ../shared/data, found above).
    let scenario_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/andorra.toml");
    let scenario = Scenario::load(&scenario_path).expect("scenario");
    let start_z = scenario.terrain.elevation_m(scenario.start);
    assert!((1000.0..=1100.0).contains(&start_z), "start at {start_z} m");
    let goal_z = scenario.terrain.elevation_m(scenario.goal);
    assert!((1350.0..=1700.0).contains(&goal_z), "Canillo at {goal_z} m");
    let fire_json = dir.join("fire.geojson");
    let sim_route = dir.join("travelled.geojson");
    let picture = dir.join("end.png");
    let v = json_of(&emberpath(&[
        "simulate",
        "--scenario",
        s(&scenario_path),
        "--json",
        "--route-geojson",
        s(&sim_route),
        "--fire-geojson",
        s(&fire_json),
        "--out",
        s(&picture),
    ]));
    assert_eq!(v["outcome"], "escaped", "{v}");
    assert!(v["burned_cells"].as_u64().expect("burned") > 100, "{v}");
    // The fire closes the valley road: the evacuee re-plans onto a longer way round.
    assert!(v["replans"].as_u64().expect("replans") >= 1, "{v}");
    assert!(
        v["route_cost"].as_f64().expect("cost") > plan["cost"].as_f64().expect("cost"),
        "{v}"
    );
    let fire: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fire_json).expect("fire GeoJSON"))
            .expect("JSON");
    let perimeters = fire["features"].as_array().expect("features");
    assert!(!perimeters.is_empty());
    let last = perimeters.last().expect("a perimeter");
    assert_eq!(last["geometry"]["type"], "MultiPolygon");
    let ring = &last["geometry"]["coordinates"][0][0];
    assert!(ring.as_array().expect("ring").len() >= 4);
    assert_eq!(
        ring[0],
        ring[ring.as_array().expect("ring").len() - 1],
        "closed ring"
    );
    let travelled: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sim_route).expect("route")).expect("JSON");
    assert_eq!(travelled["features"][0]["properties"]["outcome"], "escaped");
    let png = image::open(&picture).expect("end picture").to_rgb8();
    assert_eq!(
        png.dimensions(),
        (scenario.map.width(), scenario.map.height())
    );
}

#[test]
fn sentinel2_detection_finds_the_fire_front() {
    let Some(tif) = data("sentinel2/G90292_20230514.tif") else {
        return;
    };
    let dir = scratch("sentinel");
    let mask = dir.join("mask.png");
    let v = json_of(&emberpath(&[
        "detect-fire",
        s(&tif),
        "--json",
        "--out",
        s(&mask),
    ]));
    let pixels = v["fire_pixels"].as_u64().expect("pixels");
    assert!(
        (196..=264).contains(&pixels),
        "{pixels} fire pixels, expected 230 ± 15 %"
    );
    let clusters = v["clusters"].as_array().expect("clusters");
    let in_clusters: u64 = clusters
        .iter()
        .map(|c| c["pixels"].as_u64().expect("n"))
        .sum();
    assert_eq!(in_clusters, pixels);
    // The front is a chain of real clusters, not speckle: most fire pixels lie in clusters of
    // five or more, and all of them within one part of the scene (the front is about 3 km long
    // in a 8 km scene).
    let in_big: u64 = clusters
        .iter()
        .map(|c| c["pixels"].as_u64().expect("n"))
        .filter(|&n| n >= 5)
        .sum();
    assert!(
        in_big * 4 >= pixels * 3,
        "only {in_big} of {pixels} in clusters of 5+"
    );
    let xs: Vec<f64> = clusters
        .iter()
        .map(|c| c["centroid_px"][0].as_f64().expect("x"))
        .collect();
    let ys: Vec<f64> = clusters
        .iter()
        .map(|c| c["centroid_px"][1].as_f64().expect("y"))
        .collect();
    let span = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        span(&xs) < 200.0 && span(&ys) < 200.0,
        "clusters spread over {}×{} px",
        span(&xs),
        span(&ys)
    );
    // The scene is in British Columbia (UTM 10N): the clusters must say so in degrees.
    for c in clusters {
        let (lon, lat) = (
            c["longitude"].as_f64().expect("lon"),
            c["latitude"].as_f64().expect("lat"),
        );
        assert!(
            (-124.0..-122.0).contains(&lon) && (57.0..59.0).contains(&lat),
            "{c}"
        );
    }
    let img = image::open(&mask).expect("mask").to_rgb8();
    let red = img.pixels().filter(|p| p.0[0] > 200).count() as u64;
    assert_eq!(red, pixels);
}

#[test]
fn bad_geographic_inputs_fail_clearly() {
    let dir = scratch("bad");
    let out = dir.join("out.png");

    // An empty bounding box.
    if let Some(pbf) = data("osm/andorra.osm.pbf") {
        let o = emberpath(&[
            "import-osm",
            s(&pbf),
            "--bbox",
            "1.5,42.5,1.5,42.6",
            "--out",
            s(&out),
        ]);
        assert_fails_with(&o, &["bbox", "empty"]);
        assert!(!out.exists());

        // A PBF cut after its first blobs of nodes: no ways.
        let bytes = std::fs::read(&pbf).expect("pbf");
        let cut = dir.join("nodes_only.osm.pbf");
        std::fs::write(&cut, &bytes[..first_blobs_len(&bytes, 2)]).expect("write");
        let o = emberpath(&["import-osm", s(&cut), "--out", s(&out)]);
        assert_fails_with(&o, &["nodes_only.osm.pbf", "no ways"]);
        assert!(!out.exists());
    }

    // A gzip whose compressed stream is damaged.
    if let Some(gz) = data("osm/andorra.osm.gz") {
        let mut bytes = std::fs::read(&gz).expect("gz");
        bytes.truncate(200_000);
        for b in &mut bytes[20_000..21_000] {
            *b ^= 0x5a;
        }
        let bad = dir.join("corrupt.osm.gz");
        std::fs::write(&bad, &bytes).expect("write");
        let o = emberpath(&["import-osm", s(&bad), "--out", s(&out)]);
        assert_fails_with(&o, &["corrupt.osm.gz", "gzip"]);
        assert!(!out.exists());
    }

    // A GeoTIFF without the bands the rule needs.
    if let Some(tif) = data("sentinel2/G90292_20230514.tif") {
        let o = emberpath(&["detect-fire", s(&tif), "--bands", "B2,B3,B4"]);
        assert_fails_with(&o, &["B11", "B12", "B2, B3, B4"]);
        let o = emberpath(&["detect-fire", s(&tif), "--bands", "B11,B12"]);
        assert_fails_with(&o, &["3 band(s)", "2 band names"]);
    }

    // An elevation model that lies elsewhere (SRTM of Andorra under the roads of Monaco).
    if let (Some(monaco), Some(hgt)) = (data("osm/monaco.osm.gz"), data("dem/N42E001.hgt.zip")) {
        let scenario = dir.join("monaco.toml");
        std::fs::write(
            &scenario,
            format!(
                "[map]\nkind = \"osm\"\npath = \"{}\"\n[terrain]\ndem = \"{}\"\n[evacuee]\nstart = [0, 0]\ngoal = [1, 1]\n",
                s(&monaco),
                s(&hgt)
            ),
        )
        .expect("scenario");
        let o = emberpath(&["simulate", "--scenario", s(&scenario)]);
        assert_fails_with(&o, &["monaco.toml", "terrain.dem", "does not overlap"]);
    }
}

/// The length of a PBF's first `n` blobs (each a 4-byte big-endian header length, a BlobHeader
/// whose field 3 is the blob's size, then the blob): the OSMHeader, then data in file order.
fn first_blobs_len(bytes: &[u8], n: usize) -> usize {
    let mut at = 0;
    for _ in 0..n {
        let header_len =
            u32::from_be_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize;
        let header = &bytes[at + 4..at + 4 + header_len];
        at += 4 + header_len + blob_datasize(header);
    }
    at
}

fn blob_datasize(header: &[u8]) -> usize {
    let varint = |i: &mut usize| {
        let mut v = 0usize;
        let mut shift = 0;
        loop {
            let b = header[*i];
            *i += 1;
            v |= usize::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return v;
            }
            shift += 7;
        }
    };
    let mut i = 0;
    while i < header.len() {
        let key = varint(&mut i);
        match (key >> 3, key & 7) {
            (3, 0) => return varint(&mut i),
            (_, 0) => {
                varint(&mut i);
            }
            (_, 2) => {
                let len = varint(&mut i);
                i += len;
            }
            other => panic!("unexpected BlobHeader field {other:?}"),
        }
    }
    panic!("BlobHeader without datasize")
}

#[test]
fn a_scenario_takes_its_ignitions_from_a_sentinel2_detection_on_its_grid() {
    use emberpath::geo::sentinel::{Baseline, detect};
    use emberpath::geo::{Georef, Zone};
    let Some(tif) = data("sentinel2/G90292_20230514.tif") else {
        return;
    };
    // A road grid of 20 m cells over the scene's area (UTM 10N, from its header): two roads
    // crossing, background around them, georeferenced by a sidecar.
    let dir = scratch("ignitions");
    let png = dir.join("roads.png");
    let (w, h) = (400u32, 400u32);
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        if x == 20 || y == 380 {
            image::Rgb([0, 255, 0])
        } else {
            image::Rgb([0, 0, 0])
        }
    });
    img.save(&png).expect("png");
    let zone = Zone::from_epsg(32610).expect("zone");
    let georef = Georef::new(zone, 478_880.0, 6_439_940.0, 20.0, w, h);
    georef.write_sidecar(&png).expect("sidecar");
    let scenario_path = dir.join("detected.toml");
    std::fs::write(
        &scenario_path,
        format!(
            r#"[map]
kind = "file"
path = "roads.png"
cell_size_m = 20
[fire]
model = "rothermel"
fuel_model = 1
detection = "{}"
[evacuee]
start = [20, 20]
goal = [380, 380]
"#,
            s(&tif)
        ),
    )
    .expect("scenario");
    let scenario = Scenario::load(&scenario_path).expect("scenario with detected ignitions");
    let detection = detect(&tif, &[], Baseline::Offset).expect("detection");
    let expected: Vec<emberpath::Cell> = detection
        .clusters
        .iter()
        .filter_map(|c| georef.cell_at_m(c.centroid_map[0], c.centroid_map[1]))
        .collect();
    assert_eq!(
        expected.len(),
        detection.clusters.len(),
        "every cluster lies on this grid"
    );
    let got: Vec<emberpath::Cell> = scenario
        .sources
        .iter()
        .map(|f| emberpath::Cell::new(f.x, f.y))
        .collect();
    assert_eq!(got, expected, "one ignition at each cluster's centroid");
    // The largest cluster sits at pixel (283.9, 68.6) of the 20 m scene.
    assert!(
        got[0].x.abs_diff(284) <= 1 && got[0].y.abs_diff(69) <= 1,
        "{}",
        got[0]
    );
    // And the fire starts there.
    let mut world = emberpath::sim::World::new(scenario).expect("world");
    for _ in 0..5 {
        world.step();
    }
    assert!(
        world.burn_time_s()[got[0]].is_finite(),
        "no fire at the largest cluster"
    );
}
