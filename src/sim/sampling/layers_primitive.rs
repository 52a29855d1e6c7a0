//! Exact layered sampling of primitives in their own frame: the solid is cut into cells of
//! size ≈ r0 (n = round(edge / r0) per edge, like the tank walls) and a cell is kept when its
//! layer index (how many cells lie between it and the surface) is below the number of layers.
//! The outermost layer is therefore half a cell (≈ r0/2) below the surface.

use std::f64::consts::PI;

use nalgebra::Point3;

use super::notes::PartNotes;
use crate::sim::geometry::Shape;

/// Cells along an edge: n = round(edge / r0) ≥ 1, and their size.
pub(super) fn cells(edge: f64, r0: f64) -> (usize, f64) {
    let n = ((edge / r0).round() as usize).max(1);
    (n, edge / n as f64)
}

/// Layer index of cell k of n: its distance in cells from the nearer end.
fn layer_of(k: usize, n: usize) -> usize {
    k.min(n - 1 - k)
}

/// Centre of cell k of n, of size s, on an edge centred on 0.
fn centre(k: usize, n: usize, s: f64) -> f64 {
    (k as f64 + 0.5 - 0.5 * n as f64) * s
}

/// Some(thickness) when the part is thinner than r0 (exactly r0 is not thin: it is one layer).
pub(super) fn thin(thickness: f64, r0: f64) -> Option<f64> {
    (thickness < r0 * (1.0 - 1e-9)).then_some(thickness)
}

/// Layered points of a primitive (not a mesh) in its own frame. `n_layers` = usize::MAX samples
/// the whole volume.
pub(super) fn sample_3d(shape: &Shape, r0: f64, n_layers: usize) -> (Vec<Point3<f64>>, PartNotes) {
    let mut pts = Vec::new();
    let thickness = match shape {
        Shape::Box { size } => {
            let mut c = [0, 1, 2].map(|k| cells(size[k], r0));
            // A plate one cell thick is a single layer: at spacing r0 in its plane it has holes a
            // fluid particle pushed against it can squeeze through (measured on a plate towed at
            // 2 m/s), so its plane is sampled at r0/2. Akinci's volumes keep its weight right.
            if c.iter().any(|c| c.0 == 1) {
                for k in 0..3 {
                    if c[k].0 > 1 {
                        c[k] = cells(size[k], 0.5 * r0);
                    }
                }
            }
            for i in 0..c[0].0 {
                for j in 0..c[1].0 {
                    for k in 0..c[2].0 {
                        let l = layer_of(i, c[0].0)
                            .min(layer_of(j, c[1].0))
                            .min(layer_of(k, c[2].0));
                        if l < n_layers {
                            pts.push(Point3::new(
                                centre(i, c[0].0, c[0].1),
                                centre(j, c[1].0, c[1].1),
                                centre(k, c[2].0, c[2].1),
                            ));
                        }
                    }
                }
            }
            size.min()
        }
        Shape::Sphere { radius } => {
            for l in 0..n_layers {
                let rho = radius - (l as f64 + 0.5) * r0;
                if rho <= 0.0 {
                    break;
                }
                fibonacci_sphere(rho, r0, &mut pts);
            }
            if pts.is_empty() {
                pts.push(Point3::origin());
            }
            2.0 * radius
        }
        Shape::Cylinder { radius, length } => {
            let (nz, sz) = cells(*length, r0);
            let (nr, sr) = cells(*radius, r0);
            for k in 0..nz {
                let z = centre(k, nz, sz);
                for j in 0..nr {
                    // Annulus j counts from the side surface inward.
                    if layer_of(k, nz).min(j) < n_layers {
                        ring(radius - (j as f64 + 0.5) * sr, z, r0, &mut pts);
                    }
                }
            }
            (2.0 * radius).min(*length)
        }
        Shape::Capsule { radius, length } => {
            capsule(*radius, *length, r0, n_layers, &mut pts);
            2.0 * radius
        }
        Shape::Mesh { .. } => unreachable!("meshes are lattice-sampled"),
    };
    let notes = PartNotes {
        thin: thin(thickness, r0),
        ..Default::default()
    };
    (pts, notes)
}

/// Near-uniform points on a sphere of radius rho, about one per r0² (Fibonacci spiral).
fn fibonacci_sphere(rho: f64, r0: f64, out: &mut Vec<Point3<f64>>) {
    let n = (4.0 * PI * rho * rho / (r0 * r0)).round() as usize;
    if n <= 1 {
        out.push(Point3::origin());
        return;
    }
    let golden = PI * (3.0 - 5f64.sqrt());
    for i in 0..n {
        let z = 1.0 - (2 * i + 1) as f64 / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = golden * i as f64;
        out.push(Point3::new(
            rho * r * phi.cos(),
            rho * r * phi.sin(),
            rho * z,
        ));
    }
}

/// round(2π rho / r0) points on a circle of radius rho around the z axis at height z (one point
/// on the axis when the circle is too small to hold two).
fn ring(rho: f64, z: f64, r0: f64, out: &mut Vec<Point3<f64>>) {
    let m = (2.0 * PI * rho / r0).round() as usize;
    if m <= 1 {
        out.push(Point3::new(0.0, 0.0, z));
        return;
    }
    for i in 0..m {
        let t = 2.0 * PI * i as f64 / m as f64;
        out.push(Point3::new(rho * t.cos(), rho * t.sin(), z));
    }
}

/// A capsule's layer l is the capsule of radius R − (l + ½) r0 with the same axis: rings on its
/// cylindrical side at the axial cell centres, and latitude rings on its hemispheres at arc
/// cells continuing the side's spacing.
fn capsule(radius: f64, length: f64, r0: f64, n_layers: usize, out: &mut Vec<Point3<f64>>) {
    let half = 0.5 * length;
    let nz = (length / r0).round() as usize;
    let sz = if nz > 0 { length / nz as f64 } else { 0.0 };
    let start = out.len();
    for l in 0..n_layers {
        let rho = radius - (l as f64 + 0.5) * r0;
        if rho <= 0.0 {
            break;
        }
        for k in 0..nz {
            ring(rho, centre(k, nz, sz), r0, out);
        }
        let n_theta = ((0.5 * PI * rho / r0).round() as usize).max(1);
        for i in 0..n_theta {
            let theta = (i as f64 + 0.5) * 0.5 * PI / n_theta as f64;
            ring(rho * theta.cos(), half + rho * theta.sin(), r0, out);
            ring(rho * theta.cos(), -half - rho * theta.sin(), r0, out);
        }
    }
    if out.len() == start {
        // Thinner than r0: one line of points along the axis.
        let (n, s) = cells(length + 2.0 * radius, r0);
        for k in 0..n {
            out.push(Point3::new(0.0, 0.0, centre(k, n, s)));
        }
    }
}

/// Points of a rectangle a × b (full edges, centred on 0) in its own (u, v) axes.
pub(super) fn rectangle(a: f64, b: f64, r0: f64, n_layers: usize) -> Vec<[f64; 2]> {
    let (mut na, mut sa) = cells(a, r0);
    let (mut nb, mut sb) = cells(b, r0);
    // A strip one cell thick is a single layer, sampled at r0/2 along it as the 3D plate is.
    if nb == 1 && na > 1 {
        (na, sa) = cells(a, 0.5 * r0);
    } else if na == 1 && nb > 1 {
        (nb, sb) = cells(b, 0.5 * r0);
    }
    let mut out = Vec::new();
    for i in 0..na {
        for j in 0..nb {
            if layer_of(i, na).min(layer_of(j, nb)) < n_layers {
                out.push([centre(i, na, sa), centre(j, nb, sb)]);
            }
        }
    }
    out
}

/// Concentric circles of radius r − (l + ½) r0, round(2π ρ / r0) points each.
pub(super) fn disc(r: f64, r0: f64, n_layers: usize) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for l in 0..n_layers {
        let rho = r - (l as f64 + 0.5) * r0;
        if rho <= 0.0 {
            break;
        }
        let n = (2.0 * PI * rho / r0).round() as usize;
        if n <= 1 {
            out.push([0.0, 0.0]);
            continue;
        }
        for i in 0..n {
            let t = 2.0 * PI * i as f64 / n as f64;
            out.push([rho * t.cos(), rho * t.sin()]);
        }
    }
    if out.is_empty() {
        out.push([0.0, 0.0]);
    }
    out
}

/// A stadium: the segment u ∈ [−length/2, length/2] (v = 0) thickened by r. Layer l: straight
/// lines at v = ±ρ on the axial cells, and half circles of radius ρ = r − (l + ½) r0.
pub(super) fn stadium(r: f64, length: f64, r0: f64, n_layers: usize) -> Vec<[f64; 2]> {
    let half = 0.5 * length;
    let nu = (length / r0).round() as usize;
    let su = if nu > 0 { length / nu as f64 } else { 0.0 };
    let mut out = Vec::new();
    for l in 0..n_layers {
        let rho = r - (l as f64 + 0.5) * r0;
        if rho <= 0.0 {
            break;
        }
        for k in 0..nu {
            let u = centre(k, nu, su);
            out.push([u, rho]);
            out.push([u, -rho]);
        }
        let n = ((PI * rho / r0).round() as usize).max(1);
        for i in 0..n {
            let t = -0.5 * PI + (i as f64 + 0.5) * PI / n as f64;
            out.push([half + rho * t.cos(), rho * t.sin()]);
            out.push([-half - rho * t.cos(), rho * t.sin()]);
        }
    }
    if out.is_empty() {
        let (n, s) = cells(length + 2.0 * r, r0);
        for k in 0..n {
            out.push([centre(k, n, s), 0.0]);
        }
    }
    out
}
