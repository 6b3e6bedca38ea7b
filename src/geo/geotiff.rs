//! Writing one-band float rasters as GeoTIFF, georeferenced in the map's UTM zone so that GDAL
//! and QGIS place them: ModelPixelScale, ModelTiepoint (the top-left corner of the top-left
//! cell) and a GeoKey directory naming the projected CRS by its EPSG code, pixel-is-area, metres
//! (GeoTIFF 1.1, OGC 19-008r4, §7). No-data cells carry GDAL's `GDAL_NODATA` tag (42113).
//! Without a georeference the file is a plain float TIFF.

use std::path::Path;

use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

use super::{GeoError, Georef};

/// GeoKey ids and values (GeoTIFF 1.1 §7): model type, raster type, projected CRS, linear unit.
const GT_MODEL_TYPE: u16 = 1024;
const MODEL_TYPE_PROJECTED: u16 = 1;
const GT_RASTER_TYPE: u16 = 1025;
const RASTER_PIXEL_IS_AREA: u16 = 1;
const PROJECTED_CRS: u16 = 3072;
const PROJ_LINEAR_UNITS: u16 = 3076;
const LINEAR_METRE: u16 = 9001;
/// GDAL's no-data tag: the value as ASCII.
const GDAL_NODATA: u16 = 42113;

/// Writes `values` (row-major, `width` × `height`) to `path` as a 32-bit float GeoTIFF; the file
/// appears under its name only once complete.
pub fn write_f32(
    path: &Path,
    width: u32,
    height: u32,
    values: &[f32],
    georef: Option<&Georef>,
    nodata: Option<f32>,
) -> Result<(), GeoError> {
    if values.len() != width as usize * height as usize {
        return Err(GeoError::Invalid {
            message: format!("{} values for a {width}×{height} raster", values.len()),
        });
    }
    let write_err = |message: String| GeoError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(message),
    };
    let os_err = |source: std::io::Error| GeoError::Write {
        path: path.to_path_buf(),
        source,
    };
    // Removed if anything below fails (or a signal comes): no partial file is ever left.
    let mut pending = crate::io::PendingFile::create(path).map_err(os_err)?;
    let mut out = std::io::BufWriter::new(pending.file());
    {
        let mut tiff = TiffEncoder::new(&mut out).map_err(|e| write_err(e.to_string()))?;
        let mut image = tiff
            .new_image::<colortype::Gray32Float>(width, height)
            .map_err(|e| write_err(e.to_string()))?;
        if let Some(g) = georef {
            let epsg: u16 =
                g.crs
                    .trim_start_matches("EPSG:")
                    .parse()
                    .map_err(|_| GeoError::Invalid {
                        message: format!("{}: not an EPSG code GeoTIFF can name", g.crs),
                    })?;
            let dir = image.encoder();
            dir.write_tag(
                Tag::ModelPixelScaleTag,
                &[g.cell_size_m, g.cell_size_m, 0.0][..],
            )
            .map_err(|e| write_err(e.to_string()))?;
            dir.write_tag(
                Tag::ModelTiepointTag,
                &[0.0, 0.0, 0.0, g.west_easting_m, g.north_northing_m, 0.0][..],
            )
            .map_err(|e| write_err(e.to_string()))?;
            let keys: [u16; 20] = [
                1,
                1,
                0,
                4, // version 1.1.0, four keys
                GT_MODEL_TYPE,
                0,
                1,
                MODEL_TYPE_PROJECTED,
                GT_RASTER_TYPE,
                0,
                1,
                RASTER_PIXEL_IS_AREA,
                PROJECTED_CRS,
                0,
                1,
                epsg,
                PROJ_LINEAR_UNITS,
                0,
                1,
                LINEAR_METRE,
            ];
            dir.write_tag(Tag::GeoKeyDirectoryTag, &keys[..])
                .map_err(|e| write_err(e.to_string()))?;
        }
        if let Some(v) = nodata {
            image
                .encoder()
                .write_tag(Tag::Unknown(GDAL_NODATA), format!("{v}").as_str())
                .map_err(|e| write_err(e.to_string()))?;
        }
        image
            .write_data(values)
            .map_err(|e| write_err(e.to_string()))?;
    }
    // Flushed here, not on drop, so a full disk is an error rather than a short file.
    std::io::Write::flush(&mut out).map_err(os_err)?;
    drop(out);
    pending.commit().map_err(os_err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Zone;

    /// The file holds the values and the georeference GDAL reads: pixel size, the top-left
    /// corner, the EPSG code of the UTM zone, pixel-is-area, metres, and the no-data value.
    #[test]
    fn a_georeferenced_raster_reads_back_with_its_tags() {
        let dir = std::env::temp_dir().join(format!("emberpath-geotiff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("t.tif");
        let g = Georef::new(
            Zone {
                number: 31,
                north: true,
            },
            400_000.0,
            4_710_000.0,
            10.0,
            3,
            2,
        );
        let values = [1.0, 2.5, -9999.0, 4.0, 5.0, 6.0];
        write_f32(&path, 3, 2, &values, Some(&g), Some(-9999.0)).expect("write");
        let mut dec =
            tiff::decoder::Decoder::new(std::fs::File::open(&path).expect("open")).expect("tiff");
        assert_eq!(dec.dimensions().expect("size"), (3, 2));
        let f64s = |dec: &mut tiff::decoder::Decoder<std::fs::File>, tag| {
            dec.get_tag_f64_vec(tag).expect("tag")
        };
        assert_eq!(
            f64s(&mut dec, Tag::ModelPixelScaleTag),
            vec![10.0, 10.0, 0.0]
        );
        assert_eq!(
            f64s(&mut dec, Tag::ModelTiepointTag),
            vec![0.0, 0.0, 0.0, 400_000.0, 4_710_000.0, 0.0]
        );
        let keys = dec.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).expect("keys");
        let key = |id: u16| keys.chunks(4).skip(1).find(|k| k[0] == id).map(|k| k[3]);
        assert_eq!(key(PROJECTED_CRS), Some(32631));
        assert_eq!(key(GT_MODEL_TYPE), Some(MODEL_TYPE_PROJECTED));
        assert_eq!(key(GT_RASTER_TYPE), Some(RASTER_PIXEL_IS_AREA));
        assert_eq!(key(PROJ_LINEAR_UNITS), Some(LINEAR_METRE));
        assert_eq!(
            dec.get_tag_ascii_string(Tag::Unknown(GDAL_NODATA))
                .expect("nodata"),
            "-9999"
        );
        let tiff::decoder::DecodingResult::F32(read) = dec.read_image().expect("pixels") else {
            panic!("floats");
        };
        assert_eq!(read, values);
        // A wrong size is refused and leaves nothing behind.
        let bad = dir.join("bad.tif");
        assert!(write_f32(&bad, 3, 3, &values, None, None).is_err());
        assert!(!bad.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
