//! `[fuels]`: LANDFIRE-style fuel and canopy GeoTIFFs that the test writes (no LANDFIRE tile
//! can be fetched here), resampled onto a georeferenced road mask; and every way they can be
//! wrong, refused with the field, the file and the cell.

use std::path::{Path, PathBuf};

use super::common::{assert_fails_with, emberpath, scratch};
use super::s;
use emberpath::geo::{Georef, Zone};
use emberpath::grid::Cell;
use emberpath::scenario::Scenario;

const ZONE: Zone = Zone {
    number: 10,
    north: true,
};
const WEST: f64 = 500_000.0;
const NORTH: f64 = 4_000_000.0;
/// The road grid: 100 × 40 cells of 10 m, one good road along row 20.
const W: u32 = 100;
const H: u32 = 40;

/// 30 m LANDFIRE-like pixels over the grid (a little larger than it): fuel by third (GR2 on the
/// west, TU5 in the middle, NB1 urban on the east), timber canopy over the TU5.
fn write_rasters(dir: &Path, fuel_at: impl Fn(u32) -> f32, cbh: f32, georef: Option<&Georef>) {
    let (pw, ph) = (36u32, 15u32);
    let fallback = Georef::new(ZONE, WEST, NORTH, 30.0, pw, ph);
    let georef = georef.unwrap_or(&fallback);
    let layer = |name: &str, value: &dyn Fn(u32) -> f32| {
        let values: Vec<f32> = (0..pw * ph).map(|i| value(i % pw)).collect();
        emberpath::geo::geotiff::write_f32(&dir.join(name), pw, ph, &values, Some(georef), None)
            .expect("write raster");
    };
    let timber = |px: u32| (12..24).contains(&px);
    layer("fbfm40.tif", &fuel_at);
    layer("cc.tif", &|px| if timber(px) { 70.0 } else { 0.0 });
    layer("ch.tif", &|px| if timber(px) { 200.0 } else { 0.0 });
    layer("cbh.tif", &|px| if timber(px) { cbh } else { 0.0 });
    layer("cbd.tif", &|px| if timber(px) { 18.0 } else { 0.0 });
}

fn thirds(px: u32) -> f32 {
    match px {
        0..12 => 102.0,
        12..24 => 165.0,
        _ => 91.0,
    }
}

/// The road mask with its sidecar, and a scenario naming `fuels` (a TOML body).
fn scenario(dir: &Path, fuels: &str, sidecar: bool) -> PathBuf {
    let png = dir.join("roads.png");
    image::RgbImage::from_fn(W, H, |_, y| {
        if y == 20 {
            image::Rgb([0, 255, 0])
        } else {
            image::Rgb([0, 0, 0])
        }
    })
    .save(&png)
    .expect("png");
    if sidecar {
        Georef::new(ZONE, WEST, NORTH, 10.0, W, H)
            .write_sidecar(&png)
            .expect("sidecar");
    }
    let path = dir.join("fuels.toml");
    std::fs::write(
        &path,
        format!(
            r#"[map]
kind = "file"
path = "roads.png"
cell_size_m = 10
[fire]
model = "rothermel"
[[fire.sources]]
x = 40
y = 8
[[weather]]
time_s = 0
wind_speed_mps = 12.0
wind_from_deg = 270.0
[evacuee]
start = [2, 20]
goal = [97, 20]
[run]
duration_s = 900
{fuels}"#
        ),
    )
    .expect("scenario");
    path
}

const ALL: &str = r#"[fuels]
fuel_model = "fbfm40.tif"
codes = "fbfm40"
canopy_cover = "cc.tif"
canopy_height = "ch.tif"
canopy_base_height = "cbh.tif"
canopy_bulk_density = "cbd.tif"
"#;

#[test]
fn landfire_rasters_land_on_the_road_grid_and_carry_crown_fire() {
    let dir = scratch("fuels");
    write_rasters(&dir, thirds, 20.0, None);
    let path = scenario(&dir, ALL, true);
    let scenario = Scenario::load(&path).expect("scenario with fuel rasters");
    // Each 10 m cell takes the 30 m pixel its centre lies in.
    for (x, y) in [(5u32, 5u32), (35, 5), (36, 30), (71, 5), (72, 5), (99, 39)] {
        let c = Cell::new(x, y);
        let want = match x / 3 {
            0..12 => 102,
            12..24 => 165,
            _ => 0,
        };
        assert_eq!(scenario.fuel[c], want, "{c}");
    }
    assert_eq!(
        scenario.fuel[Cell::new(50, 20)],
        0,
        "the road is a fuel break"
    );
    let canopy = scenario.canopy.as_ref().expect("canopy layers");
    let under = canopy.at(Cell::new(50, 5));
    assert_eq!(
        (
            under.cover_pct,
            under.height_dm,
            under.base_height_dm,
            under.bulk_density_cg_per_m3
        ),
        (70, 200, 20, 18)
    );
    assert!(!canopy.at(Cell::new(10, 5)).has_crowns());
    // The fire on these layers: through the timber's crowns, never onto the urban third.
    let landscape = emberpath::fire::landscape::Landscape::surface(scenario.fuel.clone())
        .with_canopy(scenario.canopy.clone());
    let model = emberpath::fire::surface::RothermelModel::on(
        landscape,
        scenario.terrain.clone(),
        &[(Cell::new(40, 8), 0.0)],
        emberpath::weather::Wind {
            speed_mps: 12.0,
            from_deg: 270.0,
        },
        900.0,
        None,
    );
    let burned = |x0: u32, x1: u32| {
        (x0..x1)
            .flat_map(|x| (0..H).map(move |y| Cell::new(x, y)))
            .filter(|&c| model.arrival_s()[c].is_finite())
            .count()
    };
    assert!(burned(36, 72) > 100, "the timber burns");
    assert_eq!(burned(72, W), 0, "nothing burns on NB1");
    let crowns = model
        .fire_types()
        .iter_cells()
        .filter(|(c, t)| c.x >= 36 && c.x < 72 && **t >= 2)
        .count();
    assert!(crowns > 100, "the crowns burn: {crowns} cells");
    // And a run on them goes.
    let mut world = emberpath::sim::World::new(scenario).expect("first route");
    world.run(|_| {});
    assert!(world.is_finished());
}

#[test]
fn bad_fuel_rasters_are_refused_with_the_field_and_the_cell() {
    let dir = scratch("fuels-bad");
    let run = |path: &Path| {
        let out = dir.join("end.png");
        let o = emberpath(&["simulate", "--scenario", s(path), "--out", s(&out)]);
        assert!(!out.exists(), "no output after a refusal");
        o
    };
    // A code that is no FBFM40 model.
    write_rasters(
        &dir,
        |px| if px == 20 { 57.0 } else { thirds(px) },
        20.0,
        None,
    );
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.fuel_model", "fbfm40.tif", "57", "FBFM40"]);
    // FBFM13 codes declared as FBFM40.
    write_rasters(&dir, |_| 8.0, 20.0, None);
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.fuel_model", "holds 8"]);
    // A base height above the canopy.
    write_rasters(&dir, thirds, 250.0, None);
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.canopy_base_height", "above the canopy height"]);
    // Three canopy rasters of four.
    write_rasters(&dir, thirds, 20.0, None);
    let three = ALL.replace("canopy_bulk_density = \"cbd.tif\"\n", "");
    let o = run(&scenario(&dir, &three, true));
    assert_fails_with(&o, &["fuels", "missing: canopy_bulk_density"]);
    // An unknown code system, and an unknown key.
    let o = run(&scenario(
        &dir,
        &ALL.replace("\"fbfm40\"\n", "\"fbfm99\"\n"),
        true,
    ));
    assert_fails_with(&o, &["fuels.toml", "fbfm99"]);
    // A map with no georeference.
    std::fs::remove_file(Georef::sidecar_path(&dir.join("roads.png"))).ok();
    let o = run(&scenario(&dir, ALL, false));
    assert_fails_with(&o, &["fuels", "georeferenced map"]);
    // Rasters somewhere else.
    let away = Georef::new(ZONE, WEST + 50_000.0, NORTH, 30.0, 36, 15);
    write_rasters(&dir, thirds, 20.0, Some(&away));
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.fuel_model", "does not overlap"]);
    // A TIFF with no georeference at all.
    image::GrayImage::from_pixel(36, 15, image::Luma([102u8]))
        .save(dir.join("fbfm40.tif"))
        .expect("plain tiff");
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.fuel_model", "no georeference"]);
    // A missing file.
    std::fs::remove_file(dir.join("fbfm40.tif")).ok();
    let o = run(&scenario(&dir, ALL, true));
    assert_fails_with(&o, &["fuels.fuel_model", "fbfm40.tif"]);
}
