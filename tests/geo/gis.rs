//! GIS outputs read back by GDAL itself: the burn-time and peak-smoke GeoTIFFs and the road
//! map's world file and `.aux.xml`.

use super::*;

/// `gdalinfo`'s path when GDAL is installed; `None` with a skip line when not, and with
/// EMBERPATH_REQUIRE_GDAL=1 (set by `.ci/run`, which installs gdal-bin) its absence fails.
fn gdal() -> Option<()> {
    let found = std::process::Command::new("gdalinfo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        return Some(());
    }
    assert!(
        std::env::var("EMBERPATH_REQUIRE_GDAL").as_deref() != Ok("1"),
        "gdalinfo is missing and EMBERPATH_REQUIRE_GDAL=1"
    );
    println!("skipped: gdalinfo not found (install gdal-bin)");
    None
}

/// `gdalinfo -json` of `path`, after checking that GDAL sees the georeference's EPSG code in
/// the CRS and its geotransform (west, cell, 0, north, 0, −cell) to 1 mm.
fn gdal_info_placed_as(path: &Path, georef: &emberpath::geo::Georef) -> serde_json::Value {
    let o = std::process::Command::new("gdalinfo")
        .arg("-json")
        .arg(path)
        .output()
        .expect("gdalinfo");
    assert!(
        o.status.success(),
        "gdalinfo {}: {}",
        path.display(),
        stderr(&o)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("gdalinfo JSON");
    let wkt = j["coordinateSystem"]["wkt"]
        .as_str()
        .expect("GDAL sees a CRS");
    let epsg = georef.zone.epsg();
    assert!(
        wkt.contains(&format!("ID[\"EPSG\",{epsg}]")),
        "{}: {wkt}",
        path.display()
    );
    let gt: Vec<f64> = j["geoTransform"]
        .as_array()
        .expect("GDAL sees an origin")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let want = [
        georef.west_easting_m,
        georef.cell_size_m,
        0.0,
        georef.north_northing_m,
        0.0,
        -georef.cell_size_m,
    ];
    assert_eq!(gt.len(), 6, "{}: {gt:?}", path.display());
    for (g, w) in gt.iter().zip(want) {
        assert!(
            (g - w).abs() < 1e-3,
            "{}: geotransform {gt:?} vs {want:?}",
            path.display()
        );
    }
    j
}

/// `simulate --burn-time-tif` and `--smoke-max-tif` on the Andorra scene, read back by GDAL
/// itself: the UTM zone's EPSG code, the geotransform to 1 mm, Float32, no-data −9999 for the
/// burn time, and pixel values equal to the run's burn times (a fresh run of the same seed).
#[test]
fn burn_time_and_smoke_geotiffs_open_in_gdal() {
    let Some(_) = data("osm/andorra.osm.pbf") else {
        return;
    };
    let Some(()) = gdal() else { return };
    let dir = scratch("gdal");
    let (bt, sm) = (dir.join("burn.tif"), dir.join("smoke.tif"));
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/andorra.toml");
    let o = emberpath(&[
        "simulate",
        "--scenario",
        scen.to_str().expect("utf8"),
        "--burn-time-tif",
        bt.to_str().expect("utf8"),
        "--smoke-max-tif",
        sm.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let scenario = Scenario::load(&scen).expect("scenario");
    let georef = scenario.georef.clone().expect("Andorra is georeferenced");
    let mut world = emberpath::sim::World::new(scenario).expect("route");
    world.run(|_| {});
    for path in [&bt, &sm] {
        let j = gdal_info_placed_as(path, &georef);
        assert_eq!(j["size"], serde_json::json!([georef.width, georef.height]));
        assert_eq!(j["bands"][0]["type"], "Float32");
    }
    assert_eq!(
        gdal_info_placed_as(&bt, &georef)["bands"][0]["noDataValue"],
        -9999.0
    );
    // Pixel values where the fire burned, and no-data where it did not.
    let burn = world.burn_time_s();
    let burned: Vec<(emberpath::Cell, f64)> = burn
        .iter_cells()
        .filter(|(_, t)| t.is_finite())
        .map(|(c, t)| (c, *t))
        .step_by(97)
        .take(6)
        .collect();
    assert!(burned.len() >= 3, "the Andorra fire burns");
    let unburned = burn
        .iter_cells()
        .find(|(_, t)| !t.is_finite())
        .map(|(c, _)| c)
        .expect("an unburned cell");
    let value_at = |c: emberpath::Cell| -> f64 {
        let o = std::process::Command::new("gdallocationinfo")
            .args([
                "-valonly",
                bt.to_str().expect("utf8"),
                &c.x.to_string(),
                &c.y.to_string(),
            ])
            .output()
            .expect("gdallocationinfo");
        String::from_utf8_lossy(&o.stdout)
            .trim()
            .parse()
            .expect("a value")
    };
    for (c, t) in burned {
        assert!(
            (value_at(c) - t).abs() < 1e-2,
            "{c}: {} vs {t}",
            value_at(c)
        );
    }
    assert_eq!(value_at(unburned), -9999.0);
}

/// The road map `import-osm` writes opens in GDAL with its CRS and origin: the world file and
/// the `.aux.xml` beside the PNG give EPSG:32631 and the sidecar's origin and cell size to 1 mm.
#[test]
fn imported_road_maps_open_in_gdal_with_their_crs() {
    let Some(pbf) = data("osm/andorra.osm.pbf") else {
        return;
    };
    let Some(()) = gdal() else { return };
    let dir = scratch("gdal-import");
    let png = dir.join("roads.png");
    let v = json_of(&emberpath(&[
        "import-osm",
        s(&pbf),
        "--out",
        s(&png),
        "--cell-size-m",
        "25",
        "--json",
    ]));
    assert!(Path::new(v["world_file"].as_str().expect("world file")).exists());
    assert!(Path::new(v["aux_xml"].as_str().expect("aux.xml")).exists());
    let (w, h) = image::image_dimensions(&png).expect("png size");
    let georef = emberpath::geo::Georef::read_sidecar(&png, w, h)
        .expect("readable")
        .expect("a sidecar");
    assert_eq!(georef.zone.epsg(), 32631);
    gdal_info_placed_as(&png, &georef);
}

/// `departure --geotiff` on a georeferenced map (the demo road mask given a UTM 33S sidecar,
/// a paper-model fire): GDAL reads the minutes left as Float32 in EPSG:32733 with the
/// sidecar's geotransform and the no-data value −9999 off road.
#[test]
fn departure_geotiff_opens_in_gdal() {
    use emberpath::geo::{Georef, Zone};
    let Some(()) = gdal() else { return };
    let dir = scratch("gdal-departure");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_roads.png");
    let png = dir.join("roads.png");
    std::fs::copy(&demo, &png).expect("copy the demo mask");
    let (w, h) = image::image_dimensions(&png).expect("dimensions");
    let zone = Zone::from_epsg(32733).expect("zone");
    let georef = Georef::new(zone, 300_000.0, 7_000_000.0, 5.0, w, h);
    georef.write_sidecar(&png).expect("sidecar");
    let scen = dir.join("dep.toml");
    std::fs::write(
        &scen,
        r#"[map]
kind = "file"
path = "roads.png"
cell_size_m = 5
[fire]
model = "paper"
[[fire.sources]]
x = 60
y = 150
radius_cells = 3
[evacuee]
start = [17, 200]
goal = [200, 17]
[forecast]
members = 4
horizon_s = 900
"#,
    )
    .expect("scenario");
    let (pic, tif) = (dir.join("dep.png"), dir.join("dep.tif"));
    let o = emberpath(&[
        "departure",
        "--scenario",
        s(&scen),
        "--out",
        s(&pic),
        "--geotiff",
        s(&tif),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = gdal_info_placed_as(&tif, &georef);
    assert_eq!(j["bands"][0]["type"], "Float32");
    assert_eq!(j["bands"][0]["noDataValue"], -9999.0);
    assert_eq!(j["size"], serde_json::json!([w, h]));
}
