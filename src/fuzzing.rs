//! One entry per reader, taking raw bytes, for the cargo-fuzz targets in `fuzz/` and for the
//! stable test that runs the same entries over seeds and their mutations (`tests/hostile/`).
//! Each entry must return, never panic, whatever the bytes; results are thrown away.
//!
//! The entries run under a small budget ([`FUZZ_LIMITS`]), so that a valid input cannot make a
//! run slow by asking for a big (but allowed) grid: what is fuzzed is the checking, not the
//! size of the work behind it.

use std::io::Cursor;
use std::path::Path;
use std::sync::Once;

use crate::geo::{Georef, Zone};
use crate::limits::{self, Limits};

/// The budget the entries run under.
pub const FUZZ_LIMITS: Limits = Limits {
    max_cells: 1 << 16,
    max_image_bytes: 16 << 20,
    max_file_bytes: 1 << 20,
    max_decompressed_bytes: 16 << 20,
    max_xml_token_bytes: 64 << 10,
    max_osm_nodes: 100_000,
    max_particles: 10_000,
    max_snapshots: 100,
    max_steps: 10_000,
    max_world_bytes: 64 << 20,
};

fn budget() {
    static SET: Once = Once::new();
    SET.call_once(|| limits::set(FUZZ_LIMITS));
}

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// The georeferenced grid the elevation entries sample onto (UTM 31N, near N42E001).
fn small_grid() -> Georef {
    let zone = Zone {
        number: 31,
        north: true,
    };
    Georef::new(zone, 330_000.0, 4_700_000.0, 100.0, 32, 32)
}

/// A Moving AI `.map`.
pub fn movingai_map(data: &[u8]) {
    budget();
    if let Some(t) = text(data) {
        let _ = crate::roads::movingai::parse_map(t, Path::new("fuzz.map"));
    }
}

/// A Moving AI `.scen`.
pub fn movingai_scen(data: &[u8]) {
    budget();
    if let Some(t) = text(data) {
        let _ = crate::roads::movingai::parse_scen(t, Path::new("fuzz.scen"));
    }
}

/// A colour mask in any image format.
pub fn mask_image(data: &[u8]) {
    budget();
    let _ = crate::roads::mask::decode_mask(
        data,
        Path::new("fuzz.png"),
        crate::roads::mask::DEFAULT_TOLERANCE,
    );
}

/// A scenario file; the files it names are looked for in a folder that does not exist.
pub fn scenario_toml(data: &[u8]) {
    budget();
    if let Some(t) = text(data) {
        let _ =
            crate::scenario::Scenario::from_toml(t, Path::new("/nonexistent-fuzz/scenario.toml"));
    }
}

fn osm(name: &str, data: &[u8]) {
    budget();
    let path = Path::new(name);
    if let Ok((roads, counts)) =
        crate::geo::osm::read_roads_from(path, Cursor::new(data), false, None)
    {
        let options = crate::geo::osm::ImportOptions {
            cell_size_m: 50.0,
            ..Default::default()
        };
        let _ = crate::geo::osm::draw_roads(path, &roads, counts, &options);
    }
}

/// OSM XML, plain or gzipped (told by its first bytes).
pub fn osm_xml(data: &[u8]) {
    osm("fuzz.osm", data);
}

/// A gzip stream (of OSM XML).
pub fn osm_gz(data: &[u8]) {
    osm("fuzz.osm.gz", data);
}

/// OSM PBF.
pub fn osm_pbf(data: &[u8]) {
    osm("fuzz.osm.pbf", data);
}

fn dem(name: &str, data: &[u8]) {
    budget();
    if let Ok(dem) = crate::geo::dem::Dem::from_bytes(Path::new(name), data) {
        let _ = dem.to_terrain(&small_grid());
    }
}

/// A zip holding an SRTM tile.
pub fn dem_zip(data: &[u8]) {
    dem("N42E001.hgt.zip", data);
}

/// An SRTM `.hgt` tile.
pub fn dem_hgt(data: &[u8]) {
    dem("N42E001.hgt", data);
}

/// An ESRI ASCII grid.
pub fn dem_asc(data: &[u8]) {
    dem("fuzz.asc", data);
}

/// A GeoTIFF (every band, as the elevation and Sentinel-2 readers take it).
pub fn geotiff(data: &[u8]) {
    budget();
    let _ = crate::geo::sentinel::read_geotiff_from(Path::new("fuzz.tif"), Cursor::new(data));
}

/// A georeference sidecar (`.geo.json`) for a 64×64 image.
pub fn sidecar_json(data: &[u8]) {
    budget();
    if let Some(t) = text(data)
        && let Ok(g) = Georef::parse_sidecar(t, Path::new("fuzz.geo.json"), 64, 64)
    {
        let _ = g.lonlat(crate::grid::Cell::new(63, 63));
    }
}

/// A reader's entry: it takes any bytes and must return.
pub type Entry = fn(&[u8]);

/// Every entry by name, as the fuzz targets and the seed folders are named.
pub const ENTRIES: [(&str, Entry); 12] = [
    ("movingai_map", movingai_map),
    ("movingai_scen", movingai_scen),
    ("mask_image", mask_image),
    ("scenario_toml", scenario_toml),
    ("osm_xml", osm_xml),
    ("osm_gz", osm_gz),
    ("osm_pbf", osm_pbf),
    ("dem_zip", dem_zip),
    ("dem_hgt", dem_hgt),
    ("dem_asc", dem_asc),
    ("geotiff", geotiff),
    ("sidecar_json", sidecar_json),
];
