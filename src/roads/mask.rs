//! The paper's colour masks: green = good road, white = bad road, black = background.
//!
//! A pixel takes the class of the nearest palette colour (Euclidean distance in RGB) when that
//! distance is at most the tolerance. The default tolerance, [`DEFAULT_TOLERANCE`] = 100, is well
//! under half the smallest distance between two palette colours (black–green: 255), so no pixel
//! is ever near two classes, while anti-aliased edges and JPEG noise still classify. Pixels
//! beyond the tolerance of every colour (red fire, grey smoke, blue markers) are made background
//! and counted, so the caller can report them.

use std::io::Cursor;
use std::path::Path;

use image::{ImageReader, Rgb, RgbImage};

use super::class::RoadClass;
use super::map::{LoadedMap, MapError, RoadMap};
use crate::grid::{Cell, Grid};

// The paper's mask colours; it draws the route red, the start blue and the goal yellow.
pub use crate::style::mask::{BACKGROUND_RGB, BAD_RGB, GOAL_RGB, GOOD_RGB, ROUTE_RGB, START_RGB};

/// Largest RGB distance to a palette colour that still counts as that colour.
pub const DEFAULT_TOLERANCE: f64 = 100.0;

/// The palette colour of a class.
pub fn class_rgb(class: RoadClass) -> [u8; 3] {
    match class {
        RoadClass::Background => BACKGROUND_RGB,
        RoadClass::Good => GOOD_RGB,
        RoadClass::Bad => BAD_RGB,
    }
}

/// The class of a pixel, or `None` when it is beyond `tolerance` of every palette colour.
pub fn classify_pixel(rgb: [u8; 3], tolerance: f64) -> Option<RoadClass> {
    let distance = |p: [u8; 3]| -> f64 {
        rgb.iter()
            .zip(p)
            .map(|(&a, b)| (f64::from(a) - f64::from(b)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    [RoadClass::Background, RoadClass::Good, RoadClass::Bad]
        .into_iter()
        .map(|c| (c, distance(class_rgb(c))))
        .filter(|&(_, d)| d <= tolerance)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| c)
}

/// Reads a colour mask in any format the `image` crate was built with (PNG, JPEG, BMP, TIFF,
/// GIF, WebP, PNM, TGA, QOI).
pub fn read_mask(path: &Path, tolerance: f64) -> Result<LoadedMap, MapError> {
    let bytes = crate::io::read_input(path).map_err(|source| MapError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    decode_mask(&bytes, path, tolerance)
}

/// Decodes a colour mask from the bytes of an image file; `path` only names it in errors. The
/// image's declared size is checked against the budget before it is decoded.
pub fn decode_mask(bytes: &[u8], path: &Path, tolerance: f64) -> Result<LoadedMap, MapError> {
    use image::ImageDecoder as _;
    if bytes.is_empty() {
        return Err(MapError::Empty {
            path: path.to_path_buf(),
        });
    }
    let image_err = |source| MapError::Image {
        path: path.to_path_buf(),
        source,
    };
    let budget = crate::limits::current();
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| image_err(image::ImageError::IoError(e)))?;
    // The decoder's own allocation cap, as a second guard behind the size check below.
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(budget.max_image_bytes);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(image_err)?;
    let (width, height) = decoder.dimensions();
    budget
        .image_bytes(
            u64::from(width),
            u64::from(height),
            decoder.total_bytes() / (u64::from(width) * u64::from(height)).max(1),
        )
        .map_err(|e| MapError::Invalid {
            path: path.to_path_buf(),
            message: format!("the image declares {e}"),
        })?;
    let image = image::DynamicImage::from_decoder(decoder)
        .map_err(image_err)?
        .into_rgb8();
    let (width, height) = image.dimensions();
    if width == 0 || height == 0 {
        return Err(MapError::Empty {
            path: path.to_path_buf(),
        });
    }
    let mut unmatched_pixels = 0;
    let mut first_unmatched = None;
    let classes = image
        .enumerate_pixels()
        .map(|(x, y, p)| {
            classify_pixel(p.0, tolerance).unwrap_or_else(|| {
                unmatched_pixels += 1;
                first_unmatched.get_or_insert(Cell::new(x, y));
                RoadClass::Background
            })
        })
        .collect();
    let classes = Grid::from_vec(width, height, classes).ok_or_else(|| MapError::Invalid {
        path: path.to_path_buf(),
        message: "decoded pixel count does not match the image size".into(),
    })?;
    Ok(LoadedMap {
        map: RoadMap::new(classes, RoadMap::DEFAULT_CELL_SIZE_M),
        unmatched_pixels,
        first_unmatched,
    })
}

/// The map in the paper's colours.
pub fn to_image(map: &RoadMap) -> RgbImage {
    RgbImage::from_fn(map.width(), map.height(), |x, y| {
        Rgb(class_rgb(map.class(Cell::new(x, y))))
    })
}

/// The map with a route drawn as the paper does: route red, start blue, goal yellow. The
/// markers are small discs so they stay visible on large maps.
pub fn draw_route(map: &RoadMap, route: &[Cell], start: Cell, goal: Cell) -> RgbImage {
    let mut image = to_image(map);
    draw_route_on(&mut image, map, route, start, goal);
    image
}

/// The map in the paper's colours with `paint` laid over it where it says (fire, smoke), then
/// the route and the markers on top.
pub fn draw_route_over(
    map: &RoadMap,
    paint: impl Fn(Cell) -> Option<[u8; 3]>,
    route: &[Cell],
    start: Cell,
    goal: Cell,
) -> RgbImage {
    let mut image = to_image(map);
    for (x, y, p) in image.enumerate_pixels_mut() {
        if let Some(rgb) = paint(Cell::new(x, y)) {
            *p = Rgb(rgb);
        }
    }
    draw_route_on(&mut image, map, route, start, goal);
    image
}

fn draw_route_on(image: &mut RgbImage, map: &RoadMap, route: &[Cell], start: Cell, goal: Cell) {
    for &c in route {
        image.put_pixel(c.x, c.y, Rgb(ROUTE_RGB));
    }
    let marker_radius = (map.width().max(map.height()) / 256).max(1) as i64;
    for (centre, rgb) in [(start, START_RGB), (goal, GOAL_RGB)] {
        for dy in -marker_radius..=marker_radius {
            for dx in -marker_radius..=marker_radius {
                if dx * dx + dy * dy > marker_radius * marker_radius {
                    continue;
                }
                let x = i64::from(centre.x) + dx;
                let y = i64::from(centre.y) + dy;
                if map.classes().contains_xy(x, y) {
                    image.put_pixel(x as u32, y as u32, Rgb(rgb));
                }
            }
        }
    }
}

/// Writes a PNG atomically: to a temporary file beside `path`, renamed once complete, so a
/// failed write never leaves a file that looks finished.
pub fn write_png(image: &RgbImage, path: &Path) -> Result<(), MapError> {
    let mut encoded = Vec::new();
    image
        .write_to(&mut Cursor::new(&mut encoded), image::ImageFormat::Png)
        .map_err(|source| MapError::Encode {
            path: path.to_path_buf(),
            source,
        })?;
    crate::io::write_atomically(path, &encoded).map_err(|source| MapError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes the map as a paper-colour PNG.
pub fn write_map_png(map: &RoadMap, path: &Path) -> Result<(), MapError> {
    write_png(&to_image(map), path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_and_tolerance() {
        assert_eq!(classify_pixel([0, 255, 0], 100.0), Some(RoadClass::Good));
        assert_eq!(classify_pixel([20, 230, 30], 100.0), Some(RoadClass::Good));
        assert_eq!(classify_pixel([250, 250, 250], 100.0), Some(RoadClass::Bad));
        assert_eq!(
            classify_pixel([10, 5, 0], 100.0),
            Some(RoadClass::Background)
        );
        assert_eq!(classify_pixel([255, 0, 0], 100.0), None);
        assert_eq!(classify_pixel([128, 128, 128], 100.0), None);
        assert_eq!(classify_pixel([20, 230, 30], 10.0), None);
    }
}
