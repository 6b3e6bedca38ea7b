//! Elevation models → terrain on a road grid.
//!
//! Reads SRTM `.hgt` (and `.hgt.zip`: 1201² or 3601² big-endian int16 samples, the tile's
//! south-west corner in its name, voids −32768), ESRI ASCII grids (`.asc`) and single-band
//! GeoTIFFs (geographic WGS84 or WGS84 UTM, from their GeoKeys). An ASCII grid carries no CRS:
//! one whose corner lies within ±180/±90 with a cell under a degree is read as longitude and
//! latitude, any other in the road grid's own UTM zone. Samples are taken bilinearly at each
//! road cell's centre; voids (and cells beyond the model's edge) are filled from their
//! neighbours.

use std::io::Read;
use std::path::Path;

use crate::geo::{GeoError, Georef, Zone, utm};
use crate::grid::{Cell, Grid};
use crate::terrain::Heightfield;

/// The coordinate system of a model's grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DemCrs {
    /// Longitude (x) and latitude (y), degrees.
    Geographic,
    /// Easting and northing, metres.
    Utm(Zone),
    /// Easting and northing in whatever UTM zone the road grid uses (an ASCII grid).
    SameAsRoads,
}

impl DemCrs {
    /// The CRS a GeoTIFF's EPSG code names (`path` names it in errors): geographic WGS84
    /// (EPSG:4326) or a WGS84 UTM zone (EPSG:326xx/327xx).
    pub fn of_geotiff(path: &Path, epsg: Option<u32>) -> Result<DemCrs, GeoError> {
        match epsg {
            Some(4326) => Ok(DemCrs::Geographic),
            Some(code) => Zone::from_epsg(code).map(DemCrs::Utm).ok_or_else(|| {
                GeoError::format(
                    path,
                    format!("EPSG:{code} is not supported (WGS84 geographic or UTM only)"),
                )
            }),
            None => Err(GeoError::format(
                path,
                "the GeoTIFF names no coordinate system",
            )),
        }
    }

    /// The centre of `cell` of the road grid `georef`, in this CRS's coordinates.
    pub fn cell_center(self, georef: &Georef, cell: Cell) -> (f64, f64) {
        let (e, n) = georef.cell_center_m(cell);
        match self {
            DemCrs::SameAsRoads => (e, n),
            DemCrs::Utm(zone) if zone == georef.zone => (e, n),
            DemCrs::Utm(zone) => {
                let (lon, lat) = utm::inverse(georef.zone, e, n);
                utm::forward(zone, lon, lat)
            }
            DemCrs::Geographic => utm::inverse(georef.zone, e, n),
        }
    }
}

/// An elevation model: samples on a regular grid, row 0 to the north.
#[derive(Clone, Debug, PartialEq)]
pub struct Dem {
    pub crs: DemCrs,
    pub width: usize,
    pub height: usize,
    /// x of the centre of column 0 and y of the centre of row 0, in the CRS's units.
    pub x0: f64,
    pub y0: f64,
    /// Spacing between samples (y decreases southwards by `dy` per row).
    pub dx: f64,
    pub dy: f64,
    /// Metres; NaN where the model has no value.
    pub values: Vec<f32>,
}

impl Dem {
    /// Reads an elevation model by its extension: `.hgt`, `.hgt.zip` (or `.zip`), `.asc`,
    /// `.tif`/`.tiff`.
    pub fn load(path: &Path) -> Result<Dem, GeoError> {
        let name = path.to_string_lossy().to_lowercase();
        if name.ends_with(".tif") || name.ends_with(".tiff") {
            return read_geotiff_dem(path);
        }
        if !(name.ends_with(".zip") || name.ends_with(".hgt") || name.ends_with(".asc")) {
            return Err(GeoError::format(
                path,
                "unknown elevation format: expected .hgt, .hgt.zip, .asc or .tif",
            ));
        }
        let bytes = crate::io::read_input(path).map_err(|source| GeoError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// An elevation model from the bytes of a `.hgt`, `.hgt.zip` or `.asc` file, told apart by
    /// `path`'s extension (which also names it in errors).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Dem, GeoError> {
        let name = path.to_string_lossy().to_lowercase();
        if name.ends_with(".zip") {
            let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes))
                .map_err(|e| GeoError::format(path, format!("not a readable zip: {e}")))?;
            let entry = (0..archive.len())
                .filter_map(|i| archive.name_for_index(i).map(|n| (i, n.to_string())))
                .find(|(_, n)| n.to_lowercase().ends_with(".hgt"))
                .ok_or_else(|| GeoError::format(path, "the zip holds no .hgt file"))?;
            let file = archive
                .by_index(entry.0)
                .map_err(|e| GeoError::format(path, format!("cannot unpack {}: {e}", entry.1)))?;
            // No tile is larger than 3601² samples: a bigger entry is refused before it is
            // unpacked, and one that lies about its size stops at the same limit.
            let limit = MAX_HGT_BYTES.min(crate::limits::current().max_decompressed_bytes);
            if file.size() > limit {
                return Err(GeoError::format(
                    path,
                    format!(
                        "entry {} unpacks to {} bytes, larger than any SRTM tile ({MAX_HGT_BYTES} bytes)",
                        entry.1,
                        file.size()
                    ),
                ));
            }
            let declared = file.size();
            let mut data = Vec::with_capacity(usize::try_from(declared).unwrap_or(0));
            crate::limits::LimitedReader::new(file, limit, format!("entry {}", entry.1))
                .read_to_end(&mut data)
                .map_err(|e| {
                    let lied = crate::limits::LimitExceeded::in_io(&e)
                        .is_some_and(|l| l.limit == MAX_HGT_BYTES);
                    let message = if lied {
                        format!(
                            "entry {} unpacks to more than the {} bytes it declares, past the \
                             largest SRTM tile ({MAX_HGT_BYTES} bytes)",
                            entry.1, declared
                        )
                    } else {
                        format!("cannot unpack {}: {e}", entry.1)
                    };
                    GeoError::format(path, message)
                })?;
            let inner = Path::new(&entry.1);
            parse_hgt(path, inner, &data)
        } else if name.ends_with(".hgt") {
            parse_hgt(path, path, bytes)
        } else if name.ends_with(".asc") {
            let text = std::str::from_utf8(bytes)
                .map_err(|_| GeoError::format(path, "an ESRI ASCII grid must be text"))?;
            parse_ascii(path, text)
        } else {
            Err(GeoError::format(
                path,
                "unknown elevation format: expected .hgt, .hgt.zip or .asc",
            ))
        }
    }

    /// Bilinear sample at a point in the model's CRS; `None` off the model or where a void
    /// takes part.
    pub fn sample(&self, x: f64, y: f64) -> Option<f64> {
        let fx = (x - self.x0) / self.dx;
        let fy = (self.y0 - y) / self.dy;
        let (w, h) = (self.width as f64, self.height as f64);
        if !(fx >= 0.0 && fy >= 0.0 && fx <= w - 1.0 && fy <= h - 1.0) {
            return None;
        }
        let c = (fx.floor() as usize).min(self.width.saturating_sub(2));
        let r = (fy.floor() as usize).min(self.height.saturating_sub(2));
        let (tx, ty) = (fx - c as f64, fy - r as f64);
        let mut v = 0.0;
        for (dr, dc, weight) in [
            (0, 0, (1.0 - tx) * (1.0 - ty)),
            (0, 1, tx * (1.0 - ty)),
            (1, 0, (1.0 - tx) * ty),
            (1, 1, tx * ty),
        ] {
            if weight <= 0.0 {
                continue;
            }
            let value = f64::from(*self.values.get((r + dr) * self.width + c + dc)?);
            if !value.is_finite() {
                return None;
            }
            v += weight * value;
        }
        Some(v)
    }

    /// The model resampled onto a georeferenced grid, voids filled. Fails when no cell of the
    /// grid falls on the model. Returns the terrain and the share of cells sampled directly.
    pub fn to_terrain(&self, georef: &Georef) -> Result<(Heightfield, f64), GeoError> {
        let (w, h) = (georef.width, georef.height);
        let mut grid = Grid::new(w, h, f32::NAN);
        let mut sampled = 0usize;
        for y in 0..h {
            for x in 0..w {
                let cell = Cell::new(x, y);
                let (px, py) = self.crs.cell_center(georef, cell);
                if let Some(v) = self.sample(px, py) {
                    grid[cell] = v as f32;
                    sampled += 1;
                }
            }
        }
        if sampled == 0 {
            return Err(GeoError::Invalid {
                message: format!(
                    "the elevation model does not overlap the road grid ({}, {}×{} cells from {:.0} E {:.0} N)",
                    georef.crs, w, h, georef.west_easting_m, georef.north_northing_m
                ),
            });
        }
        fill_voids(&mut grid);
        let share = sampled as f64 / (f64::from(w) * f64::from(h));
        Ok((Heightfield::new(grid, georef.cell_size_m), share))
    }
}

/// Fills NaN cells from their filled neighbours, ring by ring outwards from the known ones.
fn fill_voids(grid: &mut Grid<f32>) {
    let (w, h) = (grid.width(), grid.height());
    let mut frontier: Vec<Cell> = grid
        .iter_cells()
        .filter(|(_, v)| v.is_nan())
        .map(|(c, _)| c)
        .collect();
    while !frontier.is_empty() {
        let mut next = Vec::new();
        let mut updates = Vec::new();
        for &c in &frontier {
            let (mut sum, mut n) = (0.0f64, 0);
            for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                let (x, y) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                if x >= 0 && y >= 0 && x < i64::from(w) && y < i64::from(h) {
                    let v = grid[Cell::new(x as u32, y as u32)];
                    if v.is_finite() {
                        sum += f64::from(v);
                        n += 1;
                    }
                }
            }
            if n > 0 {
                updates.push((c, (sum / f64::from(n)) as f32));
            } else {
                next.push(c);
            }
        }
        if updates.is_empty() {
            break;
        }
        for (c, v) in updates {
            grid[c] = v;
        }
        frontier = next;
    }
}

/// The bytes of the largest SRTM tile (3601² 16-bit samples).
const MAX_HGT_BYTES: u64 = 3601 * 3601 * 2;

fn parse_hgt(path: &Path, name: &Path, data: &[u8]) -> Result<Dem, GeoError> {
    let samples = data.len() / 2;
    let side = (samples as f64).sqrt().round() as usize;
    if side * side * 2 != data.len() || !(side == 1201 || side == 3601) {
        return Err(GeoError::format(
            path,
            format!(
                "{} bytes is not an SRTM tile (1201² or 3601² 16-bit samples)",
                data.len()
            ),
        ));
    }
    let stem = name
        .file_name()
        .map(|n| n.to_string_lossy().to_uppercase())
        .unwrap_or_default();
    let bad_name = || {
        GeoError::format(
            path,
            format!(
                "cannot tell the tile's corner from its name {stem:?} (expected like N42E001.hgt)"
            ),
        )
    };
    let (ns, rest) = stem.split_at_checked(1).ok_or_else(bad_name)?;
    let lat: f64 = rest
        .get(..2)
        .and_then(|t| t.parse().ok())
        .ok_or_else(bad_name)?;
    let ew = rest.get(2..3).ok_or_else(bad_name)?;
    let lon: f64 = rest
        .get(3..6)
        .and_then(|t| t.parse().ok())
        .ok_or_else(bad_name)?;
    let lat = match ns {
        "N" => lat,
        "S" => -lat,
        _ => return Err(bad_name()),
    };
    let lon = match ew {
        "E" => lon,
        "W" => -lon,
        _ => return Err(bad_name()),
    };
    let values = data
        .chunks_exact(2)
        .map(|b| {
            let v = i16::from_be_bytes([b[0], b[1]]);
            if v == -32768 { f32::NAN } else { f32::from(v) }
        })
        .collect();
    let step = 1.0 / (side as f64 - 1.0);
    Ok(Dem {
        crs: DemCrs::Geographic,
        width: side,
        height: side,
        x0: lon,
        y0: lat + 1.0,
        dx: step,
        dy: step,
        values,
    })
}

fn parse_ascii(path: &Path, text: &str) -> Result<Dem, GeoError> {
    let mut header = std::collections::HashMap::new();
    let mut lines = text.lines().enumerate().peekable();
    while let Some((_, line)) = lines.peek() {
        let mut parts = line.split_whitespace();
        let (Some(key), Some(value)) = (parts.next(), parts.next()) else {
            lines.next();
            continue;
        };
        if key.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
            header.insert(key.to_lowercase(), value.to_string());
            lines.next();
        } else {
            break;
        }
    }
    let get = |k: &str| -> Result<f64, GeoError> {
        header
            .get(k)
            .ok_or_else(|| GeoError::format(path, format!("the ESRI ASCII header lacks {k}")))?
            .parse::<f64>()
            .map_err(|_| GeoError::format(path, format!("header {k} is not a number")))
    };
    let count = |k: &str| -> Result<u64, GeoError> {
        let text = header
            .get(k)
            .ok_or_else(|| GeoError::format(path, format!("the ESRI ASCII header lacks {k}")))?;
        text.parse::<u64>().ok().filter(|&n| n >= 2).ok_or_else(|| {
            GeoError::format(
                path,
                format!("header {k} must be a whole number of 2 or more, got {text:?}"),
            )
        })
    };
    let (ncols, nrows, cell) = (count("ncols")?, count("nrows")?, get("cellsize")?);
    let cells = crate::limits::current()
        .grid_cells(ncols, nrows)
        .map_err(|e| GeoError::format(path, format!("the header declares {e}")))?;
    let (ncols, nrows) = (ncols as usize, nrows as usize);
    if !(cell.is_finite() && cell > 0.0) {
        return Err(GeoError::format(
            path,
            format!("header cellsize must be a positive number, got {cell}"),
        ));
    }
    let (x0, y_top) = match (get("xllcorner"), get("yllcorner")) {
        (Ok(x), Ok(y)) => (x + cell / 2.0, y + cell * nrows as f64 - cell / 2.0),
        _ => (
            get("xllcenter")?,
            get("yllcenter")? + cell * (nrows as f64 - 1.0),
        ),
    };
    if !(x0.is_finite() && y_top.is_finite()) {
        return Err(GeoError::format(
            path,
            "the header's corner (xllcorner/yllcorner or xllcenter/yllcenter) must be finite",
        ));
    }
    let nodata = get("nodata_value").ok();
    let mut values = Vec::with_capacity(cells);
    for (i, line) in lines {
        for token in line.split_whitespace() {
            if values.len() == cells {
                return Err(GeoError::format(
                    path,
                    format!(
                        "line {}: more values than the header's {ncols}×{nrows} cells",
                        i + 1
                    ),
                ));
            }
            let v: f64 = token.parse().map_err(|_| {
                GeoError::format(path, format!("line {}: {token:?} is not a number", i + 1))
            })?;
            if !v.is_finite() {
                return Err(GeoError::format(
                    path,
                    format!("line {}: {token:?} is not a finite number", i + 1),
                ));
            }
            values.push(if Some(v) == nodata {
                f32::NAN
            } else {
                v as f32
            });
        }
    }
    if values.len() != cells {
        return Err(GeoError::format(
            path,
            format!("{} values for {ncols}×{nrows} cells", values.len()),
        ));
    }
    let geographic = x0.abs() <= 180.0 && y_top.abs() <= 90.0 && cell < 1.0;
    Ok(Dem {
        crs: if geographic {
            DemCrs::Geographic
        } else {
            DemCrs::SameAsRoads
        },
        width: ncols,
        height: nrows,
        x0,
        y0: y_top,
        dx: cell,
        dy: cell,
        values,
    })
}

fn read_geotiff_dem(path: &Path) -> Result<Dem, GeoError> {
    let raster = crate::geo::sentinel::read_geotiff(path)?;
    if raster.bands.len() != 1 {
        return Err(GeoError::format(
            path,
            format!(
                "an elevation GeoTIFF needs one band, this one has {}",
                raster.bands.len()
            ),
        ));
    }
    let crs = DemCrs::of_geotiff(path, raster.epsg)?;
    let nodata = raster.nodata;
    let values = raster.bands[0]
        .iter()
        .map(|&v| {
            if Some(f64::from(v)) == nodata || v <= -32767.0 {
                f32::NAN
            } else {
                v
            }
        })
        .collect();
    Ok(Dem {
        crs,
        width: raster.width,
        height: raster.height,
        x0: raster.x0 + raster.dx / 2.0,
        y0: raster.y0 - raster.dy / 2.0,
        dx: raster.dx,
        dy: raster.dy,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_grids_and_void_filling() {
        let text = "ncols 4\nnrows 3\nxllcorner 1000\nyllcorner 2000\ncellsize 10\nNODATA_value -9999\n\
                    1 2 3 4\n5 -9999 7 8\n9 10 11 12\n";
        let dem = parse_ascii(Path::new("t.asc"), text).expect("valid");
        assert_eq!(dem.crs, DemCrs::SameAsRoads);
        assert_eq!((dem.x0, dem.y0), (1005.0, 2025.0));
        assert_eq!(dem.sample(1005.0, 2025.0), Some(1.0));
        assert_eq!(dem.sample(1010.0, 2025.0), Some(1.5));
        assert_eq!(dem.sample(1015.0, 2015.0), None, "next to the void");
        let georef = Georef::new(
            Zone {
                number: 31,
                north: true,
            },
            1000.0,
            2030.0,
            10.0,
            4,
            3,
        );
        let (terrain, share) = dem.to_terrain(&georef).expect("overlaps");
        assert!((share - 11.0 / 12.0).abs() < 1e-9, "{share}");
        let filled = terrain.elevation_m(Cell::new(1, 1));
        assert!((filled - 6.0).abs() < 1e-6, "mean of 2, 5, 7, 10: {filled}");
        let far = Georef::new(
            Zone {
                number: 31,
                north: true,
            },
            9e5,
            5e6,
            10.0,
            4,
            3,
        );
        let err = dem.to_terrain(&far).expect_err("no overlap");
        assert!(err.to_string().contains("does not overlap"), "{err}");
        assert!(
            parse_ascii(
                Path::new("t.asc"),
                "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"
            )
            .is_err()
        );
    }
}
