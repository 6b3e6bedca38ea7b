//! Real-world inputs and outputs: the georeference of a grid (UTM, WGS84), OpenStreetMap roads
//! ([`osm`]), elevation models ([`dem`]), Sentinel-2 active-fire detection ([`sentinel`]) and
//! GeoJSON export ([`geojson`]).
//!
//! A georeferenced grid keeps the one grid convention: cell (x, y) is column x, row y, (0,0) the
//! north-west corner; x grows east and y grows south, so northing falls as y grows.

pub mod dem;
pub mod geojson;
pub mod geotiff;
pub mod osm;
pub mod osm_read;
pub mod resample;
pub mod sentinel;
pub mod utm;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::grid::Cell;
pub use utm::Zone;

/// Errors of the geographic readers and writers; each names the file it is about.
#[derive(Debug, thiserror::Error)]
pub enum GeoError {
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    #[error("{message}")]
    Invalid { message: String },
}

impl GeoError {
    pub(crate) fn format(path: &Path, message: impl Into<String>) -> Self {
        GeoError::Format {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// A longitude/latitude box, degrees: west, south, east, north.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LonLatBox {
    pub west: f64,
    pub south: f64,
    pub east: f64,
    pub north: f64,
}

impl LonLatBox {
    /// Parses `west,south,east,north` (degrees), refusing an empty or inverted box.
    pub fn parse(text: &str) -> Result<Self, GeoError> {
        let parts: Vec<f64> = text
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| GeoError::Invalid {
                message: format!(
                    "bounding box {text:?}: expected four numbers west,south,east,north (degrees)"
                ),
            })?;
        let [west, south, east, north] = parts[..] else {
            return Err(GeoError::Invalid {
                message: format!(
                    "bounding box {text:?}: expected four numbers west,south,east,north, got {}",
                    parts.len()
                ),
            });
        };
        let b = LonLatBox {
            west,
            south,
            east,
            north,
        };
        b.check()?;
        Ok(b)
    }

    pub fn check(&self) -> Result<(), GeoError> {
        let ok = (-180.0..=180.0).contains(&self.west)
            && (-180.0..=180.0).contains(&self.east)
            && (-90.0..=90.0).contains(&self.south)
            && (-90.0..=90.0).contains(&self.north);
        if !ok {
            return Err(GeoError::Invalid {
                message: format!(
                    "bounding box west {} south {} east {} north {}: each longitude must be a \
                     number from -180 to 180°, each latitude from -90 to 90°",
                    self.west, self.south, self.east, self.north
                ),
            });
        }
        if !(self.west < self.east && self.south < self.north) {
            return Err(GeoError::Invalid {
                message: format!(
                    "bounding box is empty: west {} must be below east {} and south {} below north {}",
                    self.west, self.east, self.south, self.north
                ),
            });
        }
        Ok(())
    }

    pub fn contains(&self, lon: f64, lat: f64) -> bool {
        lon >= self.west && lon <= self.east && lat >= self.south && lat <= self.north
    }
}

/// Where a grid lies on the Earth: a UTM zone (WGS84), the easting of its west edge and the
/// northing of its north edge, and the cell size. Written beside an exported PNG as
/// `NAME.geo.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Georef {
    /// `EPSG:326zz` (north) or `EPSG:327zz` (south).
    pub crs: String,
    pub zone: Zone,
    pub west_easting_m: f64,
    pub north_northing_m: f64,
    pub cell_size_m: f64,
    pub width: u32,
    pub height: u32,
}

impl Georef {
    pub fn new(
        zone: Zone,
        west_easting_m: f64,
        north_northing_m: f64,
        cell_size_m: f64,
        width: u32,
        height: u32,
    ) -> Self {
        Self {
            crs: format!("EPSG:{}", zone.epsg()),
            zone,
            west_easting_m,
            north_northing_m,
            cell_size_m,
            width,
            height,
        }
    }

    /// Easting and northing of a cell's centre.
    pub fn cell_center_m(&self, cell: Cell) -> (f64, f64) {
        self.point_m(f64::from(cell.x) + 0.5, f64::from(cell.y) + 0.5)
    }

    /// Easting and northing of a point in fractional cell units (x east, y south).
    pub fn point_m(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.west_easting_m + x * self.cell_size_m,
            self.north_northing_m - y * self.cell_size_m,
        )
    }

    /// Fractional cell position of a projected point.
    pub fn cell_xy(&self, easting_m: f64, northing_m: f64) -> (f64, f64) {
        (
            (easting_m - self.west_easting_m) / self.cell_size_m,
            (self.north_northing_m - northing_m) / self.cell_size_m,
        )
    }

    /// The cell holding a projected point, if it is on the grid.
    pub fn cell_at_m(&self, easting_m: f64, northing_m: f64) -> Option<Cell> {
        let (x, y) = self.cell_xy(easting_m, northing_m);
        (x >= 0.0 && y >= 0.0 && x < f64::from(self.width) && y < f64::from(self.height))
            .then(|| Cell::new(x as u32, y as u32))
    }

    /// Longitude and latitude of a cell's centre, degrees.
    pub fn lonlat(&self, cell: Cell) -> (f64, f64) {
        let (e, n) = self.cell_center_m(cell);
        utm::inverse(self.zone, e, n)
    }

    /// The cell holding a longitude/latitude, if it is on the grid.
    pub fn cell_at_lonlat(&self, lon: f64, lat: f64) -> Option<Cell> {
        if !((-180.0..=180.0).contains(&lon) && (-80.0..=84.0).contains(&lat)) {
            return None;
        }
        let (e, n) = utm::forward(self.zone, lon, lat);
        self.cell_at_m(e, n)
    }

    /// `map.png` → `map.geo.json`.
    pub fn sidecar_path(image: &Path) -> PathBuf {
        image.with_extension("geo.json")
    }

    pub fn write_sidecar(&self, image: &Path) -> Result<(), GeoError> {
        let path = Self::sidecar_path(image);
        let text = serde_json::to_string_pretty(self).map_err(|e| GeoError::Invalid {
            message: e.to_string(),
        })?;
        crate::io::write_atomically(&path, text.as_bytes())
            .map_err(|source| GeoError::Write { path, source })
    }

    /// Writes what GIS tools read beside a PNG: a world file (`.pgw`: pixel size, rotation,
    /// the centre of the top-left pixel) and GDAL's PAM file (`NAME.png.aux.xml`) with the
    /// zone's WKT in `<SRS>` and the geotransform; GDAL's PNG driver ignores a `.prj`, and both
    /// GDAL and QGIS read these. Returns the two paths.
    pub fn write_gis_sidecars(&self, image: &Path) -> Result<[PathBuf; 2], GeoError> {
        let cs = self.cell_size_m;
        let world = image.with_extension("pgw");
        let text = format!(
            "{cs}\n0\n0\n{}\n{}\n{}\n",
            -cs,
            self.west_easting_m + cs / 2.0,
            self.north_northing_m - cs / 2.0
        );
        crate::io::write_atomically(&world, text.as_bytes()).map_err(|source| GeoError::Write {
            path: world.clone(),
            source,
        })?;
        let mut name = image.as_os_str().to_owned();
        name.push(".aux.xml");
        let pam = PathBuf::from(name);
        let xml = format!(
            "<PAMDataset>\n  <SRS dataAxisToSRSAxisMapping=\"1,2\">{}</SRS>\n  <GeoTransform>{}, {cs}, 0, {}, 0, {}</GeoTransform>\n</PAMDataset>\n",
            self.zone.wkt(),
            self.west_easting_m,
            self.north_northing_m,
            -cs
        );
        crate::io::write_atomically(&pam, xml.as_bytes()).map_err(|source| GeoError::Write {
            path: pam.clone(),
            source,
        })?;
        Ok([world, pam])
    }

    /// The sidecar beside `image`, when there is one, checked against the image's size.
    pub fn read_sidecar(image: &Path, width: u32, height: u32) -> Result<Option<Self>, GeoError> {
        let path = Self::sidecar_path(image);
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            _ => {}
        }
        // A sidecar is a few hundred bytes of JSON.
        let text =
            crate::io::read_input_text_up_to(&path, 1 << 20).map_err(|source| GeoError::Read {
                path: path.clone(),
                source,
            })?;
        Self::parse_sidecar(&text, &path, width, height).map(Some)
    }

    /// Parses and checks a sidecar's text: a zone of 1–60 whose EPSG code the `crs` names, a
    /// positive cell size, a finite origin in UTM's range, and the size of the image it
    /// describes. `path` names it in errors.
    pub fn parse_sidecar(
        text: &str,
        path: &Path,
        width: u32,
        height: u32,
    ) -> Result<Self, GeoError> {
        let g: Georef = serde_json::from_str(text)
            .map_err(|e| GeoError::format(path, format!("not a georeference: {e}")))?;
        let bad = |message: String| Err(GeoError::format(path, message));
        if !(1..=60).contains(&g.zone.number) {
            return bad(format!(
                "zone.number {} is not a UTM zone (1–60)",
                g.zone.number
            ));
        }
        if g.crs != format!("EPSG:{}", g.zone.epsg()) {
            return bad(format!(
                "crs {:?} does not match zone {}{} (EPSG:{})",
                g.crs,
                g.zone.number,
                if g.zone.north { "N" } else { "S" },
                g.zone.epsg()
            ));
        }
        if !(g.cell_size_m.is_finite() && g.cell_size_m > 0.0 && g.cell_size_m <= 100_000.0) {
            return bad(format!(
                "cell_size_m {} must be a positive number of metres (at most 100 km)",
                g.cell_size_m
            ));
        }
        // UTM eastings lie within a few hundred km of 500 000 m, northings within 0–10 000 km.
        let (east, north) = (g.west_easting_m, g.north_northing_m);
        let extent_e = f64::from(g.width) * g.cell_size_m;
        let extent_n = f64::from(g.height) * g.cell_size_m;
        if !(east.is_finite() && (-1.0e6..=2.0e6).contains(&east) && (east + extent_e) <= 2.0e6) {
            return bad(format!(
                "west_easting_m {east} is not a UTM easting (−1 000 000 to 2 000 000 m with the grid)"
            ));
        }
        if !(north.is_finite() && (north - extent_n) >= -1.0e6 && north <= 1.1e7) {
            return bad(format!(
                "north_northing_m {north} is not a UTM northing (0 to 10 000 000 m with the grid)"
            ));
        }
        if (g.width, g.height) != (width, height) {
            return bad(format!(
                "describes a {}×{} grid, but the image beside it is {width}×{height}",
                g.width, g.height
            ));
        }
        Ok(g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_coordinates_round_trip() {
        let g = Georef::new(
            Zone {
                number: 31,
                north: true,
            },
            370_000.0,
            4_720_000.0,
            10.0,
            100,
            50,
        );
        assert_eq!(g.crs, "EPSG:32631");
        assert_eq!(g.cell_center_m(Cell::new(0, 0)), (370_005.0, 4_719_995.0));
        assert_eq!(g.cell_at_m(370_995.0, 4_719_505.0), Some(Cell::new(99, 49)));
        assert_eq!(g.cell_at_m(371_000.0, 4_719_600.0), None);
        let (lon, lat) = g.lonlat(Cell::new(42, 17));
        assert_eq!(g.cell_at_lonlat(lon, lat), Some(Cell::new(42, 17)));
    }

    #[test]
    fn bounding_boxes() {
        let b = LonLatBox::parse("1.4, 42.4, 1.8, 42.7").expect("valid");
        assert!(b.contains(1.5, 42.5) && !b.contains(1.9, 42.5));
        let empty = LonLatBox::parse("1.8,42.4,1.4,42.7").expect_err("inverted");
        assert!(empty.to_string().contains("empty"), "{empty}");
        assert!(LonLatBox::parse("1,2,3").is_err());
        assert!(LonLatBox::parse("a,b,c,d").is_err());
    }
}
