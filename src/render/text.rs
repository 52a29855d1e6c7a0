//! Labels in an embedded 8×8 bitmap font (`font8x8`), so pictures need no system fonts.

use font8x8::{UnicodeFonts, BASIC_FONTS, GREEK_FONTS, LATIN_FONTS};
use image::{Rgb, RgbImage};

/// Height in pixels of one line of text at `scale`.
pub fn line_height(scale: u32) -> u32 {
    8 * scale
}

/// Width in pixels of `s` at `scale` (8 pixels a character).
pub fn text_width(s: &str, scale: u32) -> u32 {
    8 * scale * s.chars().count() as u32
}

/// Draws `s` with its top-left corner at (`x`, `y`); each font pixel is a `scale`×`scale`
/// square. Characters the font lacks are drawn as `?`; pixels outside the image are skipped.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, s: &str, scale: u32, color: [u8; 3]) {
    let scale = scale.max(1) as i64;
    for (i, c) in s.chars().enumerate() {
        // font8x8's '|' is a broken bar that reads as ':' at small sizes.
        let glyph = (c == '|')
            .then_some([0x18; 8])
            .or_else(|| BASIC_FONTS.get(c))
            .or_else(|| GREEK_FONTS.get(c))
            .or_else(|| LATIN_FONTS.get(c))
            .or_else(|| BASIC_FONTS.get('?'))
            .unwrap_or([0; 8]);
        let x0 = x + 8 * scale * i as i64;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                // font8x8 rows are bytes with the leftmost pixel in bit 0.
                if bits & (1 << col) == 0 {
                    continue;
                }
                fill_rect(
                    img,
                    x0 + col * scale,
                    y + row as i64 * scale,
                    scale as u32,
                    scale as u32,
                    color,
                );
            }
        }
    }
}

/// Fills a `w`×`h` rectangle at (`x`, `y`), clipped to the image.
pub fn fill_rect(img: &mut RgbImage, x: i64, y: i64, w: u32, h: u32, color: [u8; 3]) {
    let (iw, ih) = (img.width() as i64, img.height() as i64);
    for py in y.max(0)..(y + h as i64).min(ih) {
        for px in x.max(0)..(x + w as i64).min(iw) {
            img.put_pixel(px as u32, py as u32, Rgb(color));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_inside_its_box_and_clips() {
        let mut img = RgbImage::from_pixel(40, 20, Rgb([255, 255, 255]));
        draw_text(&mut img, 2, 2, "Aω", 1, [0, 0, 0]);
        let dark: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [0, 0, 0])
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(!dark.is_empty());
        assert!(dark
            .iter()
            .all(|&(x, y)| (2..2 + text_width("Aω", 1)).contains(&x) && (2..10).contains(&y)));
        // Off the edges: no panic.
        draw_text(&mut img, -5, 15, "clipped", 2, [0, 0, 0]);
    }
}
