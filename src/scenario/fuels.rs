//! `[fuels]`: LANDFIRE-style fuel and canopy rasters onto a georeferenced map, each value
//! checked. The conventions are LANDFIRE's: FBFM13 (1–13) or FBFM40 (101–204) codes with
//! 91–99 not burnable; canopy cover in percent; canopy height and base height in m × 10; canopy
//! bulk density in kg/m³ × 100. Cells off a raster or where it has no data (its GDAL no-data
//! value, or LANDFIRE's fill values −9999 and 32767) get no fuel or no canopy; roads are fuel
//! breaks whatever the raster says.

use std::path::Path;

use super::ScenarioError;
use super::file::{FuelCodes, FuelsSection};
use crate::fire::fuel_models;
use crate::fire::landscape::{CanopyCell, CanopyLayers};
use crate::geo::Georef;
use crate::geo::resample::nearest_onto;
use crate::grid::{Cell, Grid};
use crate::roads::RoadMap;

/// The tallest canopy taken, m × 10 (150 m; the tallest trees are about 115 m).
const MAX_HEIGHT_DM: f64 = 1500.0;
/// The densest canopy taken, kg/m³ × 100 (2 kg/m³; LANDFIRE's tops out near 0.45).
const MAX_CBD: f64 = 200.0;

/// A refusal: the field, and why.
type Refused = (String, String);

/// The fuel grid and canopy layers the section names, on `map`'s cells. `beside` turns a path
/// the file gives into one relative to the file.
pub(super) fn load(
    section: &FuelsSection,
    map: &RoadMap,
    georef: Option<&Georef>,
    beside: impl Fn(&Path) -> std::path::PathBuf,
    path: &Path,
) -> Result<(Grid<u8>, Option<CanopyLayers>), ScenarioError> {
    let invalid = |(field, message): Refused| ScenarioError::Invalid {
        path: path.to_path_buf(),
        at: None,
        field,
        message,
    };
    let Some(georef) = georef else {
        return Err(invalid((
            "fuels".into(),
            "fuel rasters need a georeferenced map (kind = \"osm\", or a mask with a .geo.json beside it)".into(),
        )));
    };
    let read = |field: &str, rel: &Path| {
        nearest_onto(&beside(rel), georef).map_err(|source| ScenarioError::Geo {
            path: path.to_path_buf(),
            field: format!("fuels.{field}"),
            source,
        })
    };
    let codes = read("fuel_model", &section.fuel_model)?;
    let mut fuel = Grid::new(map.width(), map.height(), 0u8);
    for (cell, &v) in codes.values.iter_cells() {
        let model = fuel_code(section.codes, v).map_err(|message| {
            invalid((
                "fuels.fuel_model".into(),
                format!(
                    "{}: the pixel under cell ({}, {}) {message}",
                    beside(&section.fuel_model).display(),
                    cell.x,
                    cell.y
                ),
            ))
        })?;
        fuel[cell] = if map.class(cell).is_road() { 0 } else { model };
    }
    let layers = [
        ("canopy_cover", &section.canopy_cover),
        ("canopy_height", &section.canopy_height),
        ("canopy_base_height", &section.canopy_base_height),
        ("canopy_bulk_density", &section.canopy_bulk_density),
    ];
    let given = layers.iter().filter(|(_, p)| p.is_some()).count();
    if given == 0 {
        return Ok((fuel, None));
    }
    if given != 4 {
        let missing: Vec<&str> = layers
            .iter()
            .filter(|(_, p)| p.is_none())
            .map(|(f, _)| *f)
            .collect();
        return Err(invalid((
            "fuels".into(),
            format!(
                "the canopy needs all four rasters (cover, height, base height, bulk density); missing: {}",
                missing.join(", ")
            ),
        )));
    }
    let mut canopy = CanopyLayers::open(map.width(), map.height());
    let mut grids = Vec::with_capacity(4);
    for (field, rel) in layers {
        let Some(rel) = rel else { continue };
        grids.push((field, rel, read(field, rel)?.values));
    }
    for y in 0..map.height() {
        for x in 0..map.width() {
            let cell = Cell::new(x, y);
            let mut v = [0u16; 4];
            for (k, (field, rel, grid)) in grids.iter().enumerate() {
                let hi = match k {
                    0 => 100.0,
                    3 => MAX_CBD,
                    _ => MAX_HEIGHT_DM,
                };
                v[k] = canopy_value(grid[cell], hi).map_err(|message| {
                    invalid((
                        format!("fuels.{field}"),
                        format!(
                            "{}: the pixel under cell ({x}, {y}) {message}",
                            beside(rel).display()
                        ),
                    ))
                })?;
            }
            let [cover, height, base, cbd] = v;
            if height > 0 && base > height {
                return Err(invalid((
                    "fuels.canopy_base_height".into(),
                    format!(
                        "at cell ({x}, {y}) the canopy base height {base} ({} m) is above the canopy height {height} ({} m)",
                        f64::from(base) / 10.0,
                        f64::from(height) / 10.0
                    ),
                )));
            }
            canopy.set(
                cell,
                CanopyCell {
                    cover_pct: cover as u8,
                    height_dm: height,
                    base_height_dm: base,
                    bulk_density_cg_per_m3: cbd,
                },
            );
        }
    }
    Ok((fuel, Some(canopy)))
}

/// A no-data value by LANDFIRE's convention.
fn is_fill(v: f32) -> bool {
    v.is_nan() || v == -9999.0 || v == 32767.0
}

/// A raster's fuel code as a fuel model number (0: not burnable), or why it is not one.
pub(super) fn fuel_code(codes: FuelCodes, v: f32) -> Result<u8, String> {
    if is_fill(v) {
        return Ok(0);
    }
    if v.fract() != 0.0 || !(0.0..=255.0).contains(&v) {
        return Err(format!("holds {v}, not a fuel model code"));
    }
    let code = v as u8;
    if codes == FuelCodes::Worldcover {
        return worldcover_fuel(code).ok_or_else(|| {
            format!("holds {code}, not an ESA WorldCover class (10, 20, …, 90, 95, 100)")
        });
    }
    if (91..=99).contains(&code) {
        return Ok(0);
    }
    let fits = match codes {
        FuelCodes::Fbfm13 => (1..=13).contains(&code),
        FuelCodes::Fbfm40 | FuelCodes::Worldcover => code >= 101,
    };
    if fits && fuel_models::by_number(code).is_some() {
        return Ok(code);
    }
    Err(match codes {
        FuelCodes::Fbfm13 => {
            format!("holds {code}, not an FBFM13 code (1–13, or 91–99 not burnable)")
        }
        FuelCodes::Fbfm40 | FuelCodes::Worldcover => format!(
            "holds {code}, not an FBFM40 code (101–109, 121–124, 141–149, 161–165, 181–189, 201–204, or 91–99 not burnable)"
        ),
    })
}

/// The fuel model this project assumes for an ESA WorldCover class (0: not burnable). A
/// starting point for places LANDFIRE does not cover, not a calibration: land cover says what
/// grows, not how much of it burns, so local fuel maps should replace it where they exist.
///
/// | class | WorldCover | fuel model |
/// |---|---|---|
/// | 10 | tree cover | 10 (FM10: timber litter with understory) |
/// | 20 | shrubland | 142 (SH2: moderate load, dry climate shrub) |
/// | 30 | grassland | 102 (GR2: low load, dry climate grass) |
/// | 40 | cropland | 101 (GR1: short, sparse, dry climate grass; stubble) |
/// | 50 | built-up | 0 (NB1: urban) |
/// | 60 | bare or sparse vegetation | 0 (NB9: bare ground) |
/// | 70 | snow and ice | 0 (NB2) |
/// | 80 | permanent water | 0 (NB8) |
/// | 90 | herbaceous wetland | 103 (GR3: low load, very coarse, humid climate grass) |
/// | 95 | mangroves | 0 (too wet to carry fire in this model) |
/// | 100 | moss and lichen | 101 (GR1) |
pub fn worldcover_fuel(class: u8) -> Option<u8> {
    Some(match class {
        10 => 10,
        20 => 142,
        30 => 102,
        40 => 101,
        50 | 60 | 70 | 80 | 95 => 0,
        90 => 103,
        100 => 101,
        _ => return None,
    })
}

/// A canopy raster's value rounded to its integer unit (0 where there is no data), or why it
/// is out of range.
fn canopy_value(v: f32, hi: f64) -> Result<u16, String> {
    if is_fill(v) {
        return Ok(0);
    }
    let v = f64::from(v);
    if !(0.0..=hi).contains(&v) {
        return Err(format!("holds {v}, outside 0–{hi}"));
    }
    Ok(v.round() as u16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landfire_codes() {
        assert_eq!(fuel_code(FuelCodes::Fbfm40, 102.0), Ok(102));
        assert_eq!(fuel_code(FuelCodes::Fbfm40, 91.0), Ok(0));
        assert_eq!(fuel_code(FuelCodes::Fbfm40, 99.0), Ok(0));
        assert_eq!(fuel_code(FuelCodes::Fbfm40, -9999.0), Ok(0));
        assert_eq!(fuel_code(FuelCodes::Fbfm13, 8.0), Ok(8));
        assert!(
            fuel_code(FuelCodes::Fbfm40, 8.0).is_err(),
            "an FBFM13 code in FBFM40"
        );
        assert!(fuel_code(FuelCodes::Fbfm13, 102.0).is_err());
        assert!(fuel_code(FuelCodes::Fbfm40, 110.0).is_err());
        assert!(fuel_code(FuelCodes::Fbfm40, 101.5).is_err());
        assert!(fuel_code(FuelCodes::Fbfm40, -3.0).is_err());
        assert_eq!(fuel_code(FuelCodes::Worldcover, 30.0), Ok(102));
        assert_eq!(fuel_code(FuelCodes::Worldcover, 80.0), Ok(0));
        assert!(fuel_code(FuelCodes::Worldcover, 35.0).is_err());
        for class in [10u8, 20, 30, 40, 90, 100] {
            let model = worldcover_fuel(class).expect("a class");
            assert!(fuel_models::by_number(model).is_some(), "{class} → {model}");
        }
        assert_eq!(canopy_value(55.4, 100.0), Ok(55));
        assert!(canopy_value(101.0, 100.0).is_err());
        assert!(canopy_value(-1.0, 100.0).is_err());
        assert_eq!(canopy_value(f32::NAN, 100.0), Ok(0));
    }
}
