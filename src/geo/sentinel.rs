//! Sentinel-2 active-fire detection, and the GeoTIFF reader it shares with the elevation models.
//!
//! Reflectance from digital numbers: `(DN − 1000) / 10000` for processing baseline 04.00 and
//! later (products from 25 January 2022 on carry a +1000 offset), `DN / 10000` before. A pixel
//! is fire when `B12 / B11 ≥ 1.4` and `B12 ≥ 0.15` (hot surfaces are bright at 2.2 µm and much
//! less so at 1.6 µm) and, when B8A is present, `B12 > B8A` as well (clouds and bright soil are
//! brighter in the near infrared than at 2.2 µm). Fire pixels are gathered into 8-connected
//! clusters; each becomes a fire source at its centroid.

use std::path::Path;

use serde::Serialize;

use crate::geo::{GeoError, Georef, Zone, utm};
use crate::grid::{BitGrid, Cell};

/// A GeoTIFF's bands and where they lie.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    pub width: usize,
    pub height: usize,
    /// One row-major plane per band.
    pub bands: Vec<Vec<f32>>,
    /// Band names from GDAL's metadata, when it gives them (e.g. "B12").
    pub band_names: Vec<Option<String>>,
    /// EPSG code of the CRS, from the GeoKeys.
    pub epsg: Option<u32>,
    /// West edge of column 0 and north edge of row 0, and the pixel size, in the CRS's units.
    pub x0: f64,
    pub y0: f64,
    pub dx: f64,
    pub dy: f64,
    pub nodata: Option<f64>,
}

fn tiff_error(path: &Path, e: tiff::TiffError) -> GeoError {
    match e {
        tiff::TiffError::IoError(source) => GeoError::Read {
            path: path.to_path_buf(),
            source,
        },
        other => GeoError::format(path, format!("not a readable GeoTIFF: {other}")),
    }
}

fn to_f32(data: tiff::decoder::DecodingResult, path: &Path) -> Result<Vec<f32>, GeoError> {
    use tiff::decoder::DecodingResult as D;
    Ok(match data {
        D::U8(v) => v.into_iter().map(f32::from).collect(),
        D::U16(v) => v.into_iter().map(f32::from).collect(),
        D::U32(v) => v.into_iter().map(|x| x as f32).collect(),
        D::I8(v) => v.into_iter().map(f32::from).collect(),
        D::I16(v) => v.into_iter().map(f32::from).collect(),
        D::I32(v) => v.into_iter().map(|x| x as f32).collect(),
        D::F32(v) => v,
        D::F64(v) => v.into_iter().map(|x| x as f32).collect(),
        D::F16(v) => v.into_iter().map(|x| x.to_f32()).collect(),
        _ => return Err(GeoError::format(path, "unsupported GeoTIFF sample type")),
    })
}

/// Reads every band of a (strip or tiled, chunky or planar) GeoTIFF.
pub fn read_geotiff(path: &Path) -> Result<Raster, GeoError> {
    let file = crate::io::open_input(path).map_err(|source| GeoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    read_geotiff_from(path, std::io::BufReader::new(file))
}

/// Reads every band of a GeoTIFF from `input`; `path` names it in errors. The declared size
/// and bands are checked against the budget before the bands are allocated.
pub fn read_geotiff_from(
    path: &Path,
    input: impl std::io::Read + std::io::Seek,
) -> Result<Raster, GeoError> {
    use tiff::tags::Tag;
    let budget = crate::limits::current();
    let mut limits = tiff::decoder::Limits::default();
    limits.decoding_buffer_size = usize::try_from(budget.max_image_bytes).unwrap_or(usize::MAX);
    let mut dec = tiff::decoder::Decoder::new(input)
        .map_err(|e| tiff_error(path, e))?
        .with_limits(limits);
    let (w, h) = dec.dimensions().map_err(|e| tiff_error(path, e))?;
    let samples = dec
        .find_tag_unsigned::<u16>(Tag::SamplesPerPixel)
        .map_err(|e| tiff_error(path, e))?
        .unwrap_or(1);
    if samples == 0 {
        return Err(GeoError::format(path, "SamplesPerPixel is 0"));
    }
    // Every band is held as f32.
    budget
        .image_bytes(u64::from(w), u64::from(h), 4 * u64::from(samples))
        .map_err(|e| {
            GeoError::format(
                path,
                format!("the GeoTIFF declares {samples} band(s) of {w}×{h}: {e}"),
            )
        })?;
    let (w, h, samples) = (w as usize, h as usize, usize::from(samples));
    let planar = dec
        .find_tag_unsigned::<u16>(Tag::PlanarConfiguration)
        .map_err(|e| tiff_error(path, e))?
        == Some(2);
    let f64s = |dec: &mut tiff::decoder::Decoder<_>, tag| -> Result<Option<Vec<f64>>, GeoError> {
        match dec.find_tag(tag).map_err(|e| tiff_error(path, e))? {
            Some(v) => v.into_f64_vec().map(Some).map_err(|e| tiff_error(path, e)),
            None => Ok(None),
        }
    };
    let scale = f64s(&mut dec, Tag::ModelPixelScaleTag)?;
    let tie = f64s(&mut dec, Tag::ModelTiepointTag)?;
    let keys = match dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(|e| tiff_error(path, e))?
    {
        Some(v) => v.into_u16_vec().map_err(|e| tiff_error(path, e))?,
        None => Vec::new(),
    };
    let metadata = dec
        .find_tag(Tag::Unknown(42112))
        .ok()
        .flatten()
        .and_then(|v| v.into_string().ok());
    let nodata = dec
        .find_tag(Tag::GdalNodata)
        .ok()
        .flatten()
        .and_then(|v| v.into_string().ok())
        .and_then(|s| s.trim_matches(char::from(0)).trim().parse::<f64>().ok());
    let (Some(scale), Some(tie)) = (scale, tie) else {
        return Err(GeoError::format(
            path,
            "no georeference (ModelPixelScale and ModelTiepoint tags)",
        ));
    };
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if scale.len() < 2
        || tie.len() < 6
        || !positive(scale[0])
        || !positive(scale[1])
        || !tie.iter().take(6).all(|v| v.is_finite())
    {
        return Err(GeoError::format(path, "malformed georeference tags"));
    }
    // GeoKeys: header of 4, then (key, location, count, value) quadruples.
    let key = |id: u16| {
        keys.get(4..)
            .unwrap_or_default()
            .chunks_exact(4)
            .find(|k| k[0] == id && k[1] == 0)
            .map(|k| k[3])
    };
    let epsg = key(3072) // ProjectedCSTypeGeoKey
        .or(key(2048)) // GeographicTypeGeoKey
        .filter(|&c| c != 0 && c != 32767)
        .map(u32::from);
    let pixel_is_point = key(1025) == Some(2);
    let (dx, dy) = (scale[0], scale[1]);
    let (mut x0, mut y0) = (tie[3] - tie[0] * dx, tie[4] + tie[1] * dy);
    if pixel_is_point {
        (x0, y0) = (x0 - dx / 2.0, y0 + dy / 2.0);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(GeoError::format(
            path,
            "the georeference puts the raster at infinity",
        ));
    }

    let mut bands = vec![vec![0f32; w * h]; samples];
    let chunks = match dec.get_chunk_type() {
        tiff::decoder::ChunkType::Strip => dec.strip_count(),
        tiff::decoder::ChunkType::Tile => dec.tile_count(),
    }
    .map_err(|e| tiff_error(path, e))? as usize;
    let (cw, ch) = dec.chunk_dimensions();
    let (cw, ch) = (cw as usize, ch as usize);
    let across = w.div_ceil(cw.max(1));
    let per_plane = if planar {
        chunks / samples.max(1)
    } else {
        chunks
    };
    for k in 0..chunks {
        let (band0, index) = if planar {
            (k / per_plane.max(1), k % per_plane.max(1))
        } else {
            (0, k)
        };
        let (dw, dh) = dec.chunk_data_dimensions(k as u32);
        let (dw, dh) = (dw as usize, dh as usize);
        let data = to_f32(
            dec.read_chunk(k as u32).map_err(|e| tiff_error(path, e))?,
            path,
        )?;
        let (ox, oy) = ((index % across) * cw, (index / across) * ch);
        let per_pixel = if planar { 1 } else { samples };
        // Chunk rows are as wide as the data, or the whole tile for tiles.
        let row_len = if data.len() >= cw * dh * per_pixel && cw * per_pixel * dh == data.len() {
            cw
        } else {
            dw
        };
        for r in 0..dh {
            for c in 0..dw {
                let (x, y) = (ox + c, oy + r);
                if x >= w || y >= h {
                    continue;
                }
                for s in 0..per_pixel {
                    let v = data
                        .get((r * row_len + c) * per_pixel + s)
                        .copied()
                        .unwrap_or(f32::NAN);
                    // A malformed file may name more planes than it declares bands.
                    if let Some(band) = bands.get_mut(band0 + s) {
                        band[y * w + x] = v;
                    }
                }
            }
        }
    }
    let band_names = (0..samples)
        .map(|i| metadata.as_deref().and_then(|m| band_name(m, i)))
        .collect();
    Ok(Raster {
        width: w,
        height: h,
        bands,
        band_names,
        epsg,
        x0,
        y0,
        dx,
        dy,
        nodata,
    })
}

/// The Sentinel-2 band name (B1 … B12, B8A) GDAL's metadata gives band `index` (0-based), from
/// an item `Band_{index+1}` or one with `sample="{index}"`.
fn band_name(metadata: &str, index: usize) -> Option<String> {
    let tags = [
        format!("name=\"Band_{}\"", index + 1),
        format!("sample=\"{index}\""),
    ];
    for item in metadata.split("<Item ").skip(1) {
        let (attrs, rest) = item.split_once('>')?;
        if !tags.iter().any(|t| attrs.contains(t.as_str())) {
            continue;
        }
        let text = rest.split('<').next().unwrap_or_default();
        let found = text.split(|c: char| !c.is_ascii_alphanumeric()).find(|t| {
            t.len() >= 2
                && t.starts_with('B')
                && t[1..]
                    .trim_end_matches('A')
                    .chars()
                    .all(|c| c.is_ascii_digit())
        });
        if let Some(f) = found {
            return Some(f.to_string());
        }
    }
    None
}

/// How digital numbers become reflectance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Baseline {
    /// Processing baseline 04.00 and later: `(DN − 1000) / 10000`.
    #[default]
    Offset,
    /// Older products: `DN / 10000`.
    NoOffset,
}

/// The detection rule's thresholds.
pub const RATIO_B12_B11: f64 = 1.4;
pub const MIN_B12: f64 = 0.15;

/// One cluster of fire pixels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FireCluster {
    pub pixels: usize,
    /// Centroid, pixel units (x column, y row; pixel centres at +0.5).
    pub centroid_px: [f64; 2],
    /// Centroid in the image's CRS (easting, northing).
    pub centroid_map: [f64; 2],
    pub longitude: f64,
    pub latitude: f64,
}

/// What a scene shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Detection {
    pub width: usize,
    pub height: usize,
    pub crs: Option<String>,
    pub fire_pixels: usize,
    pub clusters: Vec<FireCluster>,
    #[serde(skip)]
    pub mask: BitGrid,
    /// Where the image lies (UTM), for placing its clusters on a road grid.
    #[serde(skip)]
    pub zone: Option<Zone>,
}

/// Detects active fire in a Sentinel-2 GeoTIFF. `bands` names the file's bands in order (e.g.
/// `["B9", "B11", "B12"]`); empty: the names in the file's metadata.
pub fn detect(path: &Path, bands: &[String], baseline: Baseline) -> Result<Detection, GeoError> {
    let raster = read_geotiff(path)?;
    let names: Vec<Option<String>> = if bands.is_empty() {
        raster.band_names.clone()
    } else {
        if bands.len() != raster.bands.len() {
            return Err(GeoError::format(
                path,
                format!(
                    "the file has {} band(s) but {} band names were given ({})",
                    raster.bands.len(),
                    bands.len(),
                    bands.join(",")
                ),
            ));
        }
        bands
            .iter()
            .map(|b| Some(b.trim().to_uppercase()))
            .collect()
    };
    let find = |want: &str| names.iter().position(|n| n.as_deref() == Some(want));
    let (Some(b11), Some(b12)) = (find("B11"), find("B12")) else {
        let known: Vec<String> = names
            .iter()
            .map(|n| n.clone().unwrap_or_else(|| "?".into()))
            .collect();
        return Err(GeoError::format(
            path,
            format!(
                "detection needs bands B11 and B12; the file's bands are [{}] (name them with --bands)",
                known.join(", ")
            ),
        ));
    };
    let b8a = find("B8A");
    let offset = match baseline {
        Baseline::Offset => 1000.0,
        Baseline::NoOffset => 0.0,
    };
    let refl = |band: usize, i: usize| (f64::from(raster.bands[band][i]) - offset) / 10_000.0;
    let (w, h) = (raster.width, raster.height);
    let mut mask = BitGrid::new(w as u32, h as u32);
    for i in 0..w * h {
        let (r11, r12) = (refl(b11, i), refl(b12, i));
        let mut fire = r12 >= MIN_B12 && r11 > 0.0 && r12 / r11 >= RATIO_B12_B11;
        if let Some(b) = b8a {
            fire &= r12 > refl(b, i);
        }
        if fire {
            mask.set_index(i, true);
        }
    }
    let zone = raster.epsg.and_then(Zone::from_epsg);
    let clusters = clusters_8(&mask)
        .into_iter()
        .map(|cells| {
            let n = cells.len() as f64;
            let cx = cells.iter().map(|c| f64::from(c.x) + 0.5).sum::<f64>() / n;
            let cy = cells.iter().map(|c| f64::from(c.y) + 0.5).sum::<f64>() / n;
            let (e, no) = (raster.x0 + cx * raster.dx, raster.y0 - cy * raster.dy);
            let (lon, lat) = match (zone, raster.epsg) {
                (Some(z), _) => utm::inverse(z, e, no),
                (None, Some(4326)) => (e, no),
                _ => (f64::NAN, f64::NAN),
            };
            FireCluster {
                pixels: cells.len(),
                centroid_px: [cx, cy],
                centroid_map: [e, no],
                longitude: lon,
                latitude: lat,
            }
        })
        .collect();
    Ok(Detection {
        width: w,
        height: h,
        crs: raster.epsg.map(|c| format!("EPSG:{c}")),
        fire_pixels: mask.count_ones(),
        clusters,
        mask,
        zone,
    })
}

/// 8-connected clusters of set cells, largest first.
pub fn clusters_8(mask: &BitGrid) -> Vec<Vec<Cell>> {
    let (w, h) = (mask.width(), mask.height());
    let mut seen = BitGrid::new(w, h);
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let start = Cell::new(x, y);
            if !mask.get(start) || seen.get(start) {
                continue;
            }
            seen.set(start, true);
            let mut stack = vec![start];
            let mut cells = Vec::new();
            while let Some(c) = stack.pop() {
                cells.push(c);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (nx, ny) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                        if nx < 0 || ny < 0 || nx >= i64::from(w) || ny >= i64::from(h) {
                            continue;
                        }
                        let n = Cell::new(nx as u32, ny as u32);
                        if mask.get(n) && !seen.get(n) {
                            seen.set(n, true);
                            stack.push(n);
                        }
                    }
                }
            }
            out.push(cells);
        }
    }
    out.sort_by_key(|c| std::cmp::Reverse(c.len()));
    out
}

impl Detection {
    /// The clusters' centroids as cells of a road grid, those that fall on it.
    pub fn ignitions_on(&self, georef: &Georef) -> Vec<Cell> {
        self.clusters
            .iter()
            .filter_map(|c| {
                if self.zone == Some(georef.zone) {
                    georef.cell_at_m(c.centroid_map[0], c.centroid_map[1])
                } else if c.longitude.is_finite() {
                    georef.cell_at_lonlat(c.longitude, c.latitude)
                } else {
                    None
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_names_from_gdal_metadata() {
        let m = r#"<GDALMetadata>
  <Item name="Band_1">20230514 60m: B9 945nm</Item>
  <Item name="Band_2">20230514 20m: B11 1610nm</Item>
  <Item name="DESCRIPTION" sample="2" role="description">B8A</Item>
</GDALMetadata>"#;
        assert_eq!(band_name(m, 0).as_deref(), Some("B9"));
        assert_eq!(band_name(m, 1).as_deref(), Some("B11"));
        assert_eq!(band_name(m, 2).as_deref(), Some("B8A"));
        assert_eq!(band_name(m, 3), None);
    }

    #[test]
    fn clusters_are_8_connected() {
        let mut m = BitGrid::new(6, 4);
        for (x, y) in [(0, 0), (1, 1), (2, 2), (5, 0), (5, 3), (4, 3)] {
            m.set(Cell::new(x, y), true);
        }
        let sizes: Vec<usize> = clusters_8(&m).iter().map(Vec::len).collect();
        assert_eq!(sizes, vec![3, 2, 1]);
    }
}
