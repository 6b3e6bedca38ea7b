//! Small files that declare huge sizes, and the ordinary files the hostile cases need beside
//! them, written byte by byte so that no test allocates what the files claim.

use std::io::Write;
use std::path::Path;

/// A PNG whose header declares `width`×`height` RGB pixels, with a few bytes of image data.
pub fn png_declaring(path: &Path, width: u32, height: u32) {
    fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let mut crc = flate2::Crc::new();
        crc.update(kind);
        crc.update(data);
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.extend_from_slice(&crc.sum().to_be_bytes());
    }
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(&[0u8; 4096]).expect("deflate");
    chunk(&mut out, b"IDAT", &z.finish().expect("deflate"));
    chunk(&mut out, b"IEND", &[]);
    std::fs::write(path, out).expect("write png");
}

/// A little-endian GeoTIFF (8-bit, one strip of 16 bytes, UTM 31N) declaring `width`×`height`.
pub fn tiff_declaring(path: &Path, width: u32, height: u32) {
    // Entries: (tag, type, count, value or offset); type 3 SHORT, 4 LONG, 12 DOUBLE.
    let scale: Vec<u8> = [10.0f64, 10.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let tie: Vec<u8> = [0.0f64, 0.0, 0.0, 370_000.0, 4_720_000.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let keys: Vec<u8> = [1u16, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32631]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let entries = 12u32;
    let ifd_len = 2 + entries * 12 + 4;
    let extra_at = 8 + ifd_len;
    let (scale_at, tie_at) = (extra_at, extra_at + scale.len() as u32);
    let keys_at = tie_at + tie.len() as u32;
    let data_at = keys_at + keys.len() as u32;
    let table: [(u16, u16, u32, u32); 12] = [
        (256, 4, 1, width),
        (257, 4, 1, height),
        (258, 3, 1, 8),
        (259, 3, 1, 1),
        (262, 3, 1, 1),
        (273, 4, 1, data_at),
        (277, 3, 1, 1),
        (278, 4, 1, height),
        (279, 4, 1, 16),
        (33550, 12, 3, scale_at),
        (33922, 12, 6, tie_at),
        (34735, 3, (keys.len() / 2) as u32, keys_at),
    ];
    let mut out = b"II*\0".to_vec();
    out.extend_from_slice(&8u32.to_le_bytes());
    out.extend_from_slice(&(entries as u16).to_le_bytes());
    for (tag, kind, count, value) in table {
        out.extend_from_slice(&tag.to_le_bytes());
        out.extend_from_slice(&kind.to_le_bytes());
        out.extend_from_slice(&count.to_le_bytes());
        if kind == 3 && count == 1 {
            out.extend_from_slice(&(value as u16).to_le_bytes());
            out.extend_from_slice(&[0, 0]);
        } else {
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&scale);
    out.extend_from_slice(&tie);
    out.extend_from_slice(&keys);
    out.extend_from_slice(&[0u8; 16]);
    std::fs::write(path, out).expect("write tiff");
}

/// A zip holding one `.hgt` entry of `bytes` zeros (deflated to almost nothing).
pub fn zip_with_hgt(path: &Path, bytes: usize) {
    let file = std::fs::File::create(path).expect("create zip");
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(bytes > u32::MAX as usize);
    zip.start_file("N42E001.hgt", options).expect("entry");
    let block = vec![0u8; 1 << 20];
    let mut left = bytes;
    while left > 0 {
        let n = left.min(block.len());
        zip.write_all(&block[..n]).expect("write entry");
        left -= n;
    }
    zip.finish().expect("finish zip");
}

/// Like [`zip_with_hgt`], but the zip's headers declare `declared` bytes for the entry.
pub fn zip_with_lying_hgt(path: &Path, bytes: usize, declared: u32) {
    zip_with_hgt(path, bytes);
    let mut zip = std::fs::read(path).expect("read zip");
    assert_eq!(&zip[..4], b"PK\x03\x04", "a local header first");
    // The uncompressed size: at 22 in the local header, at 24 in the central directory's.
    zip[22..26].copy_from_slice(&declared.to_le_bytes());
    let central = zip
        .windows(4)
        .rposition(|w| w == b"PK\x01\x02")
        .expect("central directory");
    zip[central + 24..central + 28].copy_from_slice(&declared.to_le_bytes());
    std::fs::write(path, zip).expect("write zip");
}

/// A gzipped OSM document holding one node with an attribute of `bytes` bytes.
pub fn osm_gz_with_attribute(path: &Path, bytes: usize) {
    let file = std::fs::File::create(path).expect("create gz");
    let mut gz = flate2::write::GzEncoder::new(file, flate2::Compression::fast());
    gz.write_all(b"<?xml version='1.0'?><osm version='0.6'><node id='1' lat='1' lon='1' note='")
        .expect("write");
    let block = vec![b'a'; 1 << 20];
    let mut left = bytes;
    while left > 0 {
        let n = left.min(block.len());
        gz.write_all(&block[..n]).expect("write");
        left -= n;
    }
    gz.write_all(b"'/></osm>").expect("write");
    gz.finish().expect("finish gz");
}

/// An 8×8 colour mask with a green road along row 4, and its georeference beside it
/// (`NAME.geo.json`, UTM 31N) with `sidecar` edited by the caller.
pub fn georeferenced_mask(dir: &Path, name: &str, sidecar: impl FnOnce(&mut serde_json::Value)) {
    let mut img = image::RgbImage::new(8, 8);
    for x in 0..8 {
        img.put_pixel(x, 4, image::Rgb([0, 255, 0]));
    }
    let png = dir.join(format!("{name}.png"));
    img.save(&png).expect("save mask");
    let mut g = serde_json::json!({
        "crs": "EPSG:32631",
        "zone": {"number": 31, "north": true},
        "west_easting_m": 370000.0,
        "north_northing_m": 4720000.0,
        "cell_size_m": 10.0,
        "width": 8,
        "height": 8
    });
    sidecar(&mut g);
    std::fs::write(
        dir.join(format!("{name}.geo.json")),
        serde_json::to_string_pretty(&g).expect("json"),
    )
    .expect("write sidecar");
}

/// A scenario on the georeferenced 8×8 mask of [`georeferenced_mask`], with `extra` TOML.
pub fn scenario_on_mask(dir: &Path, file: &str, mask: &str, extra: &str) {
    std::fs::write(
        dir.join(file),
        format!(
            "[map]\nkind = \"file\"\npath = \"{mask}.png\"\ncell_size_m = 10.0\n\n[evacuee]\nstart = [0, 4]\ngoal = [7, 4]\n\n{extra}\n"
        ),
    )
    .expect("write scenario");
}
