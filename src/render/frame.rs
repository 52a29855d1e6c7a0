//! One picture of one cloud: an orthographic camera onto a world plane, particles splatted as
//! discs back to front, coloured by |ω| (the fluid) or the body colour, and a caption strip with
//! the simulated time and the colour scale.

use super::colormap::{rd_yl_bu, vorticity_color};
use super::points::Particle;
use super::text::{draw_text, fill_rect, line_height, text_width};
use crate::ros::cloud::KIND_SOLID;
use image::{Rgb, RgbImage};

/// Background: white, as the paper's figures.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Bodies: near black ("a fixed black cube", Fig. 5).
pub const BODY: [u8; 3] = [32, 32, 32];
/// Text.
pub const INK: [u8; 3] = [0, 0, 0];
/// Text scale: 16-pixel characters.
pub const TEXT_SCALE: u32 = 2;
/// Height of a caption or label strip (px).
pub const STRIP: u32 = 8 * TEXT_SCALE + 8;
/// Empty border around the particles (px).
const MARGIN: f32 = 8.0;

/// The world plane a picture shows. 2D scenes lie in x–z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum View {
    /// x to the right, z up, looking along +y.
    #[default]
    Xz,
    /// x to the right, y up, looking down (−z).
    Xy,
    /// y to the right, z up, looking along −x.
    Yz,
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<View, String> {
        match s {
            "xz" => Ok(View::Xz),
            "xy" => Ok(View::Xy),
            "yz" => Ok(View::Yz),
            _ => Err(format!("view {s:?}: expected xz, xy or yz")),
        }
    }
}

impl View {
    /// (right, up, nearness): the screen axes and how close a point is to the viewer.
    fn project(self, p: [f32; 3]) -> (f32, f32, f32) {
        match self {
            View::Xz => (p[0], p[2], -p[1]),
            View::Xy => (p[0], p[1], p[2]),
            View::Yz => (p[1], p[2], p[0]),
        }
    }

    /// The coordinate along the viewing axis (y for xz, z for xy, x for yz), m.
    pub fn depth(self, p: [f32; 3]) -> f32 {
        match self {
            View::Xz => p[1],
            View::Xy => p[2],
            View::Yz => p[0],
        }
    }
}

/// World (m) to pixels: uniform scale, the bounding box (grown by one disc radius) fitted to
/// `width`, the height following the box's aspect (at most 4 × width).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub view: View,
    /// Plot size (px), without the caption strip.
    pub width: u32,
    pub height: u32,
    /// px per m.
    pub scale: f32,
    /// Screen coordinates (m) of the plot's lower-left corner inside the margin.
    origin: [f32; 2],
    /// Extra left offset (px) when the height limit narrows the picture.
    offset: f32,
}

impl Camera {
    pub fn new(view: View, min: [f32; 3], max: [f32; 3], radius: f32, width: u32) -> Camera {
        let (u0, v0, _) = view.project(min);
        let (u1, v1, _) = view.project(max);
        let (u0, u1) = (u0.min(u1) - radius, u0.max(u1) + radius);
        let (v0, v1) = (v0.min(v1) - radius, v0.max(v1) + radius);
        let width = width.max(32);
        let inner = width as f32 - 2.0 * MARGIN;
        let (du, dv) = ((u1 - u0).max(1e-6), (v1 - v0).max(1e-6));
        let max_height = 4 * width;
        let mut scale = inner / du;
        if dv * scale + 2.0 * MARGIN > max_height as f32 {
            scale = (max_height as f32 - 2.0 * MARGIN) / dv;
        }
        let height = ((dv * scale + 2.0 * MARGIN).ceil() as u32).clamp(16, max_height);
        Camera {
            view,
            width,
            height,
            scale,
            origin: [u0, v0],
            offset: 0.5 * (inner - du * scale),
        }
    }

    /// Pixel coordinates (x right, y down; pixel centres at .5) of a world point, and its
    /// nearness to the viewer.
    pub fn to_pixel(&self, p: [f32; 3]) -> (f32, f32, f32) {
        let (u, v, near) = self.view.project(p);
        (
            MARGIN + self.offset + (u - self.origin[0]) * self.scale,
            self.height as f32 - MARGIN - (v - self.origin[1]) * self.scale,
            near,
        )
    }
}

/// How a frame is drawn, shared by all frames of a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    pub camera: Camera,
    /// Disc radius (m) of the fluid particles.
    pub radius: f32,
    /// Disc radius (m) of the body particles (bodies are sampled at their own spacing).
    pub body_radius: f32,
    /// The |ω| (1/s) at the red end of the scale.
    pub color_max: f32,
    /// Draw bodies over all fluid (a submerged 3D body is otherwise hidden by the water around it).
    pub bodies_on_top: bool,
    /// Only fluid particles whose coordinate along the viewing axis lies in [lo, hi] (m): a
    /// section through a 3D scene, whose wake the water in front of it would otherwise hide.
    pub slab: Option<(f32, f32)>,
}

/// Pixel offsets of a disc of radius `r` px (at least the centre pixel).
fn disc(r: f32) -> Vec<(i32, i32)> {
    let n = r.ceil() as i32;
    let mut out = Vec::new();
    for dy in -n..=n {
        for dx in -n..=n {
            if ((dx * dx + dy * dy) as f32) <= r * r {
                out.push((dx, dy));
            }
        }
    }
    if out.is_empty() {
        out.push((0, 0));
    }
    out
}

/// The plot of one moment: fluid particles coloured by |ω|, body particles (`bodies`, and any
/// fluid-cloud point of kind solid) in [`BODY`], all sorted far to near so nearer discs cover
/// farther ones in a 3D scene.
pub fn draw_plot(look: &Look, fluid: &[Particle], bodies: &[Particle]) -> RgbImage {
    let cam = &look.camera;
    let mut img = RgbImage::from_pixel(cam.width, cam.height, Rgb(BACKGROUND));
    // (nearness, x, y, colour, body?)
    let mut splats: Vec<(f32, f32, f32, [u8; 3], bool)> =
        Vec::with_capacity(fluid.len() + bodies.len());
    for p in fluid {
        if let Some((lo, hi)) = look.slab {
            let d = cam.view.depth(p.position);
            if d < lo || d > hi {
                continue;
            }
        }
        let (x, y, near) = cam.to_pixel(p.position);
        if p.kind == KIND_SOLID {
            splats.push((near, x, y, BODY, true));
        } else {
            splats.push((near, x, y, vorticity_color(p.omega, look.color_max), false));
        }
    }
    for p in bodies {
        let (x, y, near) = cam.to_pixel(p.position);
        let near = if look.bodies_on_top {
            f32::INFINITY
        } else {
            near
        };
        splats.push((near, x, y, BODY, true));
    }
    // Stable: in a 2D scene (all equally near) bodies stay on top of the fluid.
    splats.sort_by(|a, b| a.0.total_cmp(&b.0));
    let fluid_disc = disc(look.radius * cam.scale);
    let body_disc = disc(look.body_radius * cam.scale);
    let (w, h) = (cam.width as i32, cam.height as i32);
    for (_, x, y, color, body) in splats {
        let (cx, cy) = (x.floor() as i32, y.floor() as i32);
        let offsets = if body { &body_disc } else { &fluid_disc };
        for &(dx, dy) in offsets {
            let (px, py) = (cx + dx, cy + dy);
            if px >= 0 && py >= 0 && px < w && py < h {
                img.put_pixel(px as u32, py as u32, Rgb(color));
            }
        }
    }
    img
}

/// `plot` with a caption strip below it: the simulated time on the left, the colour scale on
/// the right.
pub fn with_caption(plot: &RgbImage, time_s: f64, color_max: f32) -> RgbImage {
    let (w, h) = plot.dimensions();
    let mut img = RgbImage::from_pixel(w, h + STRIP, Rgb(BACKGROUND));
    image::imageops::replace(&mut img, plot, 0, 0);
    let y = (h + 4) as i64;
    let time = format!("t = {time_s:.3} s");
    draw_text(&mut img, 6, y, &time, TEXT_SCALE, INK);
    let room = w.saturating_sub(text_width(&time, TEXT_SCALE) + 24);
    draw_legend(&mut img, y, room, color_max);
    img
}

/// The colour scale, "|ω| 0 ▭ 12.3 1/s", right-aligned on the line at `y`, if it fits in
/// `room` pixels.
pub fn draw_legend(img: &mut RgbImage, y: i64, room: u32, color_max: f32) {
    let w = img.width();
    let left = "|ω| 0 ";
    let right = format!(" {} 1/s", short(color_max));
    let bar = (w / 5).clamp(40, 200);
    let total = text_width(left, TEXT_SCALE) + bar + text_width(&right, TEXT_SCALE);
    if total > room {
        return;
    }
    let x0 = (w - total - 6) as i64;
    draw_text(img, x0, y, left, TEXT_SCALE, INK);
    let bx = x0 + text_width(left, TEXT_SCALE) as i64;
    for i in 0..bar {
        let c = rd_yl_bu(i as f32 / (bar - 1) as f32);
        fill_rect(img, bx + i as i64, y + 2, 1, line_height(TEXT_SCALE) - 4, c);
    }
    draw_text(img, bx + bar as i64, y, &right, TEXT_SCALE, INK);
}

/// A number in about four significant digits, without trailing zeros.
pub fn short(x: f32) -> String {
    let digits = match x.abs() {
        a if a >= 1000.0 => 0,
        a if a >= 100.0 => 1,
        a if a >= 10.0 => 2,
        _ => 3,
    };
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_fits_the_box_and_keeps_z_up() {
        let cam = Camera::new(View::Xz, [0.0, 0.0, 0.0], [2.0, 0.0, 1.0], 0.0, 416);
        assert_eq!(cam.width, 416);
        assert!((cam.scale - 200.0).abs() < 1e-3);
        assert_eq!(cam.height, 216);
        let (x, y, _) = cam.to_pixel([0.0, 0.0, 0.0]);
        assert!((x - 8.0).abs() < 1e-3 && (y - 208.0).abs() < 1e-3);
        let (x, y, _) = cam.to_pixel([2.0, 0.0, 1.0]);
        assert!((x - 408.0).abs() < 1e-3 && (y - 8.0).abs() < 1e-3);
    }

    #[test]
    fn tall_boxes_are_limited_to_four_widths() {
        let cam = Camera::new(View::Xz, [0.0; 3], [0.01, 0.0, 10.0], 0.0, 100);
        assert_eq!(cam.height, 400);
        let (x, _, _) = cam.to_pixel([0.005, 0.0, 5.0]);
        assert!((x - 50.0).abs() < 0.5, "centred: {x}");
    }

    #[test]
    fn nearer_particles_cover_farther_ones() {
        let cam = Camera::new(View::Xz, [-1.0; 3], [1.0; 3], 0.0, 64);
        let look = Look {
            camera: cam,
            radius: 0.2,
            body_radius: 0.2,
            color_max: 1.0,
            bodies_on_top: false,
            slab: None,
        };
        let p = |y: f32, omega: f32| Particle {
            position: [0.0, y, 0.0],
            omega,
            kind: 0,
        };
        // Viewer at −y: the particle at y = −0.5 is nearer, whatever the order.
        for fluid in [[p(-0.5, 1.0), p(0.5, 0.0)], [p(0.5, 0.0), p(-0.5, 1.0)]] {
            let img = draw_plot(&look, &fluid, &[]);
            assert_eq!(img.get_pixel(32, 32).0, rd_yl_bu(1.0));
        }
        // A body behind the fluid is hidden, unless bodies are drawn on top.
        let body = [p(0.5, 0.0)];
        let water = [p(-0.5, 1.0)];
        assert_eq!(
            draw_plot(&look, &water, &body).get_pixel(32, 32).0,
            rd_yl_bu(1.0)
        );
        let on_top = Look {
            bodies_on_top: true,
            ..look
        };
        assert_eq!(draw_plot(&on_top, &water, &body).get_pixel(32, 32).0, BODY);
        // A slab keeps only the fluid inside it: the far particle shows through.
        let slab = Look {
            slab: Some((0.0, 1.0)),
            ..look
        };
        let fluid = [p(-0.5, 1.0), p(0.5, 0.0)];
        assert_eq!(
            draw_plot(&slab, &fluid, &[]).get_pixel(32, 32).0,
            rd_yl_bu(0.0)
        );
        let empty = Look {
            slab: Some((2.0, 3.0)),
            ..look
        };
        assert_eq!(
            draw_plot(&empty, &fluid, &[]).get_pixel(32, 32).0,
            BACKGROUND
        );
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(12.0), "12");
        assert_eq!(short(12.345), "12.35");
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(1234.4), "1234");
    }
}
