//! A caption burned into a rendered frame (the animated export's time, wind and outcome): a
//! dark band along the bottom with text in a 5×7 bitmap font of our own, so that frames carry
//! their facts without a font file or a text renderer on the GPU.

use image::{Rgba, RgbaImage};

/// Glyph cell: 5 columns by 7 rows, plus a column of space.
const GLYPH_W: u32 = 5;
const GLYPH_H: u32 = 7;
const ADVANCE: u32 = GLYPH_W + 1;

/// Rows of a glyph, top first; bit 4 is the left column.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        ' ' => [0; 7],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        ',' => [0, 0, 0, 0, 0x0C, 0x04, 0x08],
        ':' => [0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        '+' => [0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0],
        '=' => [0, 0, 0x1F, 0, 0x1F, 0, 0],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        '°' => [0x0C, 0x12, 0x12, 0x0C, 0, 0, 0],
        '×' => [0, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0],
        _ => [0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04], // '?'
    }
}

/// The pixel scale of the font for an image `height` pixels tall (2 at 360, 3 at 1080).
pub fn scale_for(height: u32) -> u32 {
    (height / 300).clamp(1, 4) + 1
}

/// Width in pixels of `text` at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    (text.chars().count() as u32 * ADVANCE).saturating_sub(1) * scale
}

/// Draws `text` with its top left at (`x`, `y`), clipped to the image.
pub fn draw_text(image: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32, ink: Rgba<u8>) {
    for (k, c) in text.chars().enumerate() {
        let rows = glyph(c);
        let gx = x + k as u32 * ADVANCE * scale;
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..GLYPH_W {
                if bits & (0x10 >> col) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let (px, py) = (gx + col * scale + dx, y + row as u32 * scale + dy);
                        if px < image.width() && py < image.height() {
                            image.put_pixel(px, py, ink);
                        }
                    }
                }
            }
        }
    }
}

/// Darkens a band along the bottom of `image` and writes `lines` in it, one under the other.
pub fn burn_caption(image: &mut RgbaImage, lines: &[String]) {
    // As large as the height suggests, smaller where the longest line would not fit.
    let longest = lines
        .iter()
        .map(|l| l.chars().count() as u32)
        .max()
        .unwrap_or(0);
    let fits = (image.width().saturating_sub(6) / (longest * ADVANCE).max(1)).max(1);
    let scale = scale_for(image.height()).min(fits);
    let line_h = (GLYPH_H + 3) * scale;
    let band = (lines.len() as u32 * line_h + 2 * scale).min(image.height());
    let top = image.height() - band;
    for y in top..image.height() {
        for x in 0..image.width() {
            let p = image.get_pixel_mut(x, y);
            // A quarter of the scene shows through, so the band reads as part of the frame.
            for c in &mut p.0[..3] {
                *c /= 4;
            }
            p.0[3] = 255;
        }
    }
    for (k, line) in lines.iter().enumerate() {
        let y = top + 2 * scale + k as u32 * line_h;
        draw_text(image, 3 * scale, y, line, scale, Rgba([240, 240, 240, 255]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lit pixel of a glyph lands where its bitmap says, at the scale asked for.
    #[test]
    fn text_is_drawn_as_its_bitmap() {
        let mut img = RgbaImage::from_pixel(40, 20, Rgba([0, 0, 0, 255]));
        let ink = Rgba([255, 255, 255, 255]);
        draw_text(&mut img, 2, 3, "17", 2, ink);
        for (k, c) in ['1', '7'].into_iter().enumerate() {
            for (row, bits) in glyph(c).iter().enumerate() {
                for col in 0..GLYPH_W {
                    let lit = bits & (0x10 >> col) != 0;
                    let px = 2 + (k as u32 * ADVANCE + col) * 2;
                    let py = 3 + row as u32 * 2;
                    assert_eq!(
                        *img.get_pixel(px + 1, py + 1) == ink,
                        lit,
                        "{c} at {col},{row}"
                    );
                }
            }
        }
        assert_eq!(text_width("17", 2), 22);
    }

    #[test]
    fn every_glyph_used_by_captions_is_drawn() {
        let caption = "T 0:12:30 STEP 25 WIND 2.0 M/S FROM 250° RUNNING (P=50%) +-,×";
        assert!(
            caption
                .chars()
                .all(|c| c == ' ' || glyph(c) != glyph('\u{1}'))
        );
        // Lower case is drawn as upper case.
        assert_eq!(glyph('a'), glyph('A'));
    }

    #[test]
    fn a_long_caption_is_drawn_smaller_to_fit() {
        let mut img = RgbaImage::from_pixel(200, 360, Rgba([0, 0, 0, 255]));
        let line = "X".repeat(30); // 180 px at scale 1, 360 at the height's scale 2
        burn_caption(&mut img, std::slice::from_ref(&line));
        let lit_right = (0..img.height())
            .flat_map(|y| (190..200).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 == [240, 240, 240, 255])
            .count();
        assert_eq!(lit_right, 0, "nothing reaches the right edge");
        assert!(img.pixels().any(|p| p.0 == [240, 240, 240, 255]));
    }

    #[test]
    fn the_caption_band_darkens_the_bottom_only() {
        let mut img = RgbaImage::from_pixel(320, 180, Rgba([200, 100, 40, 255]));
        burn_caption(&mut img, &["step 3".into(), "wind 2 m/s".into()]);
        assert_eq!(
            *img.get_pixel(5, 5),
            Rgba([200, 100, 40, 255]),
            "the scene above is kept"
        );
        let bottom = img.get_pixel(img.width() - 2, img.height() - 2);
        assert_eq!(*bottom, Rgba([50, 25, 10, 255]));
        let lit = img.pixels().filter(|p| p.0 == [240, 240, 240, 255]).count();
        assert!(lit > 50, "{lit} caption pixels");
    }
}
