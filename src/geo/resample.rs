//! A single-band GeoTIFF of categories or integer codes (fuel models, canopy values) sampled by
//! nearest neighbour onto a georeferenced road grid: each road cell takes the pixel its centre
//! falls in, so codes are never blended. The raster may be in geographic WGS84 or any WGS84 UTM
//! zone (LANDFIRE's products can be had in either through its download service); it need not
//! share the road grid's cell size or alignment.

use std::path::Path;

use crate::geo::dem::DemCrs;
use crate::geo::{GeoError, Georef};
use crate::grid::{Cell, Grid};

/// A raster's values on the road grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Resampled {
    /// The pixel under each cell's centre; NaN off the raster and where it has no data.
    pub values: Grid<f32>,
    /// Cells whose centre fell on the raster.
    pub on_raster: usize,
}

/// Reads the one-band GeoTIFF at `path` and samples it onto `georef`'s cells. Fails on a
/// raster with more bands, no coordinate system, an unsupported one, or none of the grid on it.
pub fn nearest_onto(path: &Path, georef: &Georef) -> Result<Resampled, GeoError> {
    let raster = crate::geo::sentinel::read_geotiff(path)?;
    if raster.bands.len() != 1 {
        return Err(GeoError::format(
            path,
            format!("needs one band, this raster has {}", raster.bands.len()),
        ));
    }
    let crs = DemCrs::of_geotiff(path, raster.epsg)?;
    let band = &raster.bands[0];
    let (w, h) = (georef.width, georef.height);
    let mut values = Grid::new(w, h, f32::NAN);
    let mut on_raster = 0usize;
    for y in 0..h {
        for x in 0..w {
            let cell = Cell::new(x, y);
            let (px, py) = crs.cell_center(georef, cell);
            let col = ((px - raster.x0) / raster.dx).floor();
            let row = ((raster.y0 - py) / raster.dy).floor();
            if !(col >= 0.0
                && row >= 0.0
                && col < raster.width as f64
                && row < raster.height as f64)
            {
                continue;
            }
            on_raster += 1;
            let v = band[row as usize * raster.width + col as usize];
            let nodata = raster.nodata.is_some_and(|nd| f64::from(v) == nd);
            if v.is_finite() && !nodata {
                values[cell] = v;
            }
        }
    }
    if on_raster == 0 {
        return Err(GeoError::format(
            path,
            format!(
                "does not overlap the road grid ({}, {}×{} cells of {} m from {:.0} E {:.0} N)",
                georef.crs,
                w,
                h,
                georef.cell_size_m,
                georef.west_easting_m,
                georef.north_northing_m
            ),
        ));
    }
    Ok(Resampled { values, on_raster })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Zone;

    /// A 4×2 raster of 20 m pixels under a 10 m road grid: every road cell takes the pixel its
    /// centre lies in, codes unblended.
    #[test]
    fn nearest_pixel_under_each_cell() {
        let dir = std::env::temp_dir().join(format!("emberpath-resample-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let zone = Zone {
            number: 10,
            north: true,
        };
        let raster_ref = Georef::new(zone, 500_000.0, 4_000_000.0, 20.0, 4, 2);
        let path = dir.join("codes.tif");
        let codes = [101.0, 102.0, 121.0, 141.0, 161.0, 181.0, 201.0, 91.0];
        crate::geo::geotiff::write_f32(&path, 4, 2, &codes, Some(&raster_ref), None)
            .expect("write");
        let roads = Georef::new(zone, 500_000.0, 4_000_000.0, 10.0, 8, 4);
        let r = nearest_onto(&path, &roads).expect("resample");
        assert_eq!(r.on_raster, 32);
        for y in 0..4u32 {
            for x in 0..8u32 {
                let want = codes[(y / 2 * 4 + x / 2) as usize];
                assert_eq!(r.values[Cell::new(x, y)], want, "({x}, {y})");
            }
        }
        // A grid elsewhere does not overlap: a clear error.
        let away = Georef::new(zone, 600_000.0, 4_000_000.0, 10.0, 8, 4);
        let err = nearest_onto(&path, &away).expect_err("no overlap");
        assert!(err.to_string().contains("does not overlap"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
