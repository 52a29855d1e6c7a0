//! Pictures made of pictures: panels of several runs side by side under their labels, and
//! contact sheets (a grid of small frames, each captioned with its time, one colour scale below).

use super::frame::{draw_legend, BACKGROUND, INK, STRIP, TEXT_SCALE};
use super::text::{draw_text, text_width};
use image::imageops::{self, FilterType};
use image::{Rgb, RgbImage};

/// Space between panels and tiles (px), and its colour.
pub const GAP: u32 = 4;
pub const GAP_COLOR: [u8; 3] = [200, 200, 200];

/// A strip of `width` px holding `text` centred (clipped if too long).
fn label_strip(width: u32, text: &str) -> RgbImage {
    let mut img = RgbImage::from_pixel(width, STRIP, Rgb(BACKGROUND));
    let x = (width as i64 - text_width(text, TEXT_SCALE) as i64) / 2;
    draw_text(&mut img, x.max(2), 4, text, TEXT_SCALE, INK);
    img
}

/// A blank panel of the given size saying why it is blank.
pub fn blank(width: u32, height: u32, why: &str) -> RgbImage {
    let mut img = RgbImage::from_pixel(width, height, Rgb(BACKGROUND));
    let x = (width as i64 - text_width(why, TEXT_SCALE) as i64) / 2;
    draw_text(
        &mut img,
        x.max(2),
        height as i64 / 2 - 8,
        why,
        TEXT_SCALE,
        INK,
    );
    img
}

/// Panels left to right, each under its label, with a gap between them, and the colour scale
/// ending at `color_max` along the bottom (narrow panels have no room for their own). Panels
/// of different sizes are top-aligned.
pub fn side_by_side(panels: &[RgbImage], labels: &[String], color_max: f32) -> RgbImage {
    let n = panels.len() as u32;
    let width = panels.iter().map(|p| p.width()).sum::<u32>() + GAP * n.saturating_sub(1);
    let height = 2 * STRIP + panels.iter().map(|p| p.height()).max().unwrap_or(0);
    let mut img = RgbImage::from_pixel(width, height, Rgb(GAP_COLOR));
    let mut x = 0i64;
    for (k, p) in panels.iter().enumerate() {
        let mut column = RgbImage::from_pixel(p.width(), height - STRIP, Rgb(BACKGROUND));
        imageops::replace(&mut column, &label_strip(p.width(), &labels[k]), 0, 0);
        imageops::replace(&mut column, p, 0, STRIP as i64);
        imageops::replace(&mut img, &column, x, 0);
        x += (p.width() + GAP) as i64;
    }
    let mut legend = RgbImage::from_pixel(width, STRIP, Rgb(BACKGROUND));
    draw_legend(&mut legend, 4, width, color_max);
    imageops::replace(&mut img, &legend, 0, (height - STRIP) as i64);
    img
}

/// A contact sheet: `cells` (picture, caption) row-major in `columns` columns, each picture
/// scaled to `tile_width`, its caption below it; `header` labels the columns (one per column,
/// for side-by-side sheets); the colour scale ending at `color_max` runs along the bottom.
pub fn contact_sheet(
    cells: &[(RgbImage, String)],
    columns: usize,
    tile_width: u32,
    header: Option<&[String]>,
    color_max: f32,
) -> RgbImage {
    let columns = columns.max(1);
    let rows = cells.len().div_ceil(columns);
    let tiles: Vec<(RgbImage, &String)> = cells
        .iter()
        .map(|(img, caption)| {
            let h = ((img.height() as f64 * tile_width as f64 / img.width().max(1) as f64).round()
                as u32)
                .max(1);
            (
                imageops::resize(img, tile_width, h, FilterType::Triangle),
                caption,
            )
        })
        .collect();
    let tile_h = tiles.iter().map(|t| t.0.height()).max().unwrap_or(0) + STRIP;
    let head = if header.is_some() { STRIP + GAP } else { 0 };
    let width = columns as u32 * tile_width + GAP * (columns as u32 + 1);
    let height = head + rows as u32 * (tile_h + GAP) + GAP + STRIP;
    let mut img = RgbImage::from_pixel(width, height, Rgb(GAP_COLOR));
    let x_of = |c: usize| (GAP + c as u32 * (tile_width + GAP)) as i64;
    if let Some(labels) = header {
        for (c, l) in labels.iter().take(columns).enumerate() {
            imageops::replace(&mut img, &label_strip(tile_width, l), x_of(c), GAP as i64);
        }
    }
    for (i, (tile, caption)) in tiles.iter().enumerate() {
        let (r, c) = (i / columns, i % columns);
        let y = (head + GAP + r as u32 * (tile_h + GAP)) as i64;
        let mut cell = RgbImage::from_pixel(tile_width, tile_h, Rgb(BACKGROUND));
        imageops::replace(&mut cell, tile, 0, 0);
        draw_text(
            &mut cell,
            6,
            (tile_h - STRIP + 4) as i64,
            caption,
            TEXT_SCALE,
            INK,
        );
        imageops::replace(&mut img, &cell, x_of(c), y);
    }
    let mut legend = RgbImage::from_pixel(width, STRIP, Rgb(BACKGROUND));
    draw_legend(&mut legend, 4, width, color_max);
    imageops::replace(&mut img, &legend, 0, (height - STRIP) as i64);
    img
}

/// `n` indices spread evenly over `0..count`, first and last included.
pub fn evenly_spaced(count: usize, n: usize) -> Vec<usize> {
    match (count, n.min(count)) {
        (0, _) | (_, 0) => vec![],
        (_, 1) => vec![0],
        (c, n) => (0..n)
            .map(|i| ((i * (c - 1)) as f64 / (n - 1) as f64).round() as usize)
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_spacing() {
        assert_eq!(evenly_spaced(10, 4), vec![0, 3, 6, 9]);
        assert_eq!(evenly_spaced(3, 8), vec![0, 1, 2]);
        assert_eq!(evenly_spaced(5, 1), vec![0]);
        assert!(evenly_spaced(0, 3).is_empty());
    }

    #[test]
    fn sizes_add_up() {
        let p = RgbImage::from_pixel(100, 50, Rgb([0, 0, 255]));
        let s = side_by_side(&[p.clone(), p.clone()], &["off".into(), "on".into()], 1.0);
        assert_eq!(s.dimensions(), (204, 50 + 2 * STRIP));
        let cells: Vec<(RgbImage, String)> = (0..5).map(|k| (p.clone(), format!("{k}"))).collect();
        let sheet = contact_sheet(&cells, 2, 60, None, 1.0);
        assert_eq!(sheet.width(), 2 * 60 + 3 * GAP);
        assert_eq!(sheet.height(), 3 * (30 + STRIP + GAP) + GAP + STRIP);
    }
}
