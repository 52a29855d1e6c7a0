//! The y = 0 cross-section of a part, for 2D scenes (the vertical x–z plane). The common cases
//! are exact: a box with one axis along y (a rectangle), a sphere (a disc), a cylinder or a
//! capsule with its axis along y (a disc) or in the x–z plane (a rectangle, a stadium). Anything
//! else becomes a polygon: the triangle mesh (tessellated for a tilted primitive) sliced by the
//! plane y = 0, kept as oriented segments, with an exact signed distance in the plane.
//! Plane points are `Vector2` (x, z).

use std::f64::consts::PI;

use nalgebra::{Point3, Vector2, Vector3};

use super::checks::is_closed;
use super::lattice_solid::{sample_solid, Solid};
use super::layers_primitive::{disc, rectangle, stadium, thin};
use super::notes::PartNotes;
use crate::sim::geometry::{Part, Shape};

/// Tolerance on direction cosines for "along y" and "in the x–z plane".
const ALIGN: f64 = 1e-9;
/// Segments around the axis of a tessellated tilted cylinder or capsule.
const TESSELLATION: usize = 256;

pub(super) enum Section {
    /// The part misses the plane y = 0.
    Empty,
    /// Centre `c`, unit edge directions `u`, `v`, full edges `a` (along u) and `b` (along v).
    Rect {
        c: Vector2<f64>,
        u: Vector2<f64>,
        v: Vector2<f64>,
        a: f64,
        b: f64,
    },
    Circle {
        c: Vector2<f64>,
        r: f64,
    },
    /// The segment c ± (l/2) u thickened by r.
    Stadium {
        c: Vector2<f64>,
        u: Vector2<f64>,
        l: f64,
        r: f64,
    },
    Polygon(Polygon),
}

fn plane(v: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v.x, v.z)
}

fn perp(u: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-u.y, u.x)
}

impl Section {
    /// The cross-section of a valid part.
    pub(super) fn of(part: &Part) -> Self {
        let rot = part.origin.rotation.to_rotation_matrix();
        let axis = |k: usize| -> Vector3<f64> { rot.matrix().column(k).into() };
        let t = part.origin.translation.vector;
        let (c, cy) = (plane(&t), t.y);
        let polygon = |(vertices, triangles): (Vec<Point3<f64>>, Vec<[u32; 3]>)| {
            let v: Vec<_> = vertices.iter().map(|p| part.origin * p).collect();
            Polygon::slice(&v, &triangles)
        };
        match &part.shape {
            Shape::Box { size } => {
                for k in 0..3 {
                    if axis(k).y.abs() > 1.0 - ALIGN {
                        if cy.abs() > 0.5 * size[k] {
                            return Section::Empty;
                        }
                        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                        return Section::Rect {
                            c,
                            u: plane(&axis(i)).normalize(),
                            v: plane(&axis(j)).normalize(),
                            a: size[i],
                            b: size[j],
                        };
                    }
                }
                polygon(box_mesh(size))
            }
            Shape::Sphere { radius } => {
                if cy.abs() < *radius {
                    Section::Circle {
                        c,
                        r: (radius * radius - cy * cy).sqrt(),
                    }
                } else {
                    Section::Empty
                }
            }
            Shape::Cylinder { radius, length } => {
                let w = axis(2);
                if w.y.abs() > 1.0 - ALIGN {
                    if cy.abs() <= 0.5 * length {
                        Section::Circle { c, r: *radius }
                    } else {
                        Section::Empty
                    }
                } else if w.y.abs() < ALIGN {
                    if cy.abs() < *radius {
                        let u = plane(&w).normalize();
                        Section::Rect {
                            c,
                            u,
                            v: perp(&u),
                            a: *length,
                            b: 2.0 * (radius * radius - cy * cy).sqrt(),
                        }
                    } else {
                        Section::Empty
                    }
                } else {
                    polygon(cylinder_mesh(*radius, *length))
                }
            }
            Shape::Capsule { radius, length } => {
                let w = axis(2);
                if w.y.abs() > 1.0 - ALIGN {
                    let off = (cy.abs() - 0.5 * length).max(0.0);
                    if off < *radius {
                        Section::Circle {
                            c,
                            r: (radius * radius - off * off).sqrt(),
                        }
                    } else {
                        Section::Empty
                    }
                } else if w.y.abs() < ALIGN {
                    if cy.abs() < *radius {
                        Section::Stadium {
                            c,
                            u: plane(&w).normalize(),
                            l: *length,
                            r: (radius * radius - cy * cy).sqrt(),
                        }
                    } else {
                        Section::Empty
                    }
                } else {
                    polygon(capsule_mesh(*radius, *length))
                }
            }
            Shape::Mesh {
                vertices,
                triangles,
            } => {
                let v: Vec<_> = vertices.iter().map(|p| part.origin * p).collect();
                Polygon::slice(&v, triangles)
            }
        }
    }

    /// Signed distance within the plane from (p.x, p.z); +∞ for an empty section.
    pub(super) fn distance(&self, p: &Point3<f64>) -> f64 {
        let q = Vector2::new(p.x, p.z);
        match self {
            Section::Empty => f64::INFINITY,
            Section::Rect { c, u, v, a, b } => {
                let d = q - c;
                let e = Vector2::new(d.dot(u).abs() - 0.5 * a, d.dot(v).abs() - 0.5 * b);
                e.map(|x| x.max(0.0)).norm() + e.max().min(0.0)
            }
            Section::Circle { c, r } => (q - c).norm() - r,
            Section::Stadium { c, u, l, r } => {
                let d = q - c;
                let s = d.dot(u).clamp(-0.5 * l, 0.5 * l);
                (d - u * s).norm() - r
            }
            Section::Polygon(poly) => poly.distance(p),
        }
    }

    /// Boundary particles of the section (y = 0), `n_layers` layers (usize::MAX: all).
    pub(super) fn sample(
        &self,
        r0: f64,
        n_layers: usize,
        cutoff: f64,
    ) -> (Vec<Point3<f64>>, PartNotes) {
        let place = |c: &Vector2<f64>, u: &Vector2<f64>, v: &Vector2<f64>, pts: Vec<[f64; 2]>| {
            pts.iter()
                .map(|[s, t]| {
                    let q = c + u * *s + v * *t;
                    Point3::new(q.x, 0.0, q.y)
                })
                .collect::<Vec<_>>()
        };
        let layered = |pts: Vec<Point3<f64>>, thickness: f64| {
            let notes = PartNotes {
                thin: thin(thickness, r0),
                ..Default::default()
            };
            (pts, notes)
        };
        match self {
            Section::Empty => (Vec::new(), PartNotes::default()),
            Section::Rect { c, u, v, a, b } => {
                layered(place(c, u, v, rectangle(*a, *b, r0, n_layers)), a.min(*b))
            }
            Section::Circle { c, r } => layered(
                place(c, &Vector2::x(), &Vector2::y(), disc(*r, r0, n_layers)),
                2.0 * r,
            ),
            Section::Stadium { c, u, l, r } => layered(
                place(c, u, &perp(u), stadium(*r, *l, r0, n_layers)),
                2.0 * r,
            ),
            Section::Polygon(poly) => sample_solid(poly, r0, cutoff, 2),
        }
    }

    /// Area (m²), centroid (x, z) and second moments about the centroid
    /// [∫(x−cx)² dA, ∫(z−cz)² dA, ∫(x−cx)(z−cz) dA]; None when empty or open.
    pub(super) fn moments(&self) -> Option<(f64, Vector2<f64>, [f64; 3])> {
        // Rotate moments Iuu, Ivv (principal, along unit u, v) into x, z.
        let rotate = |u: &Vector2<f64>, v: &Vector2<f64>, iuu: f64, ivv: f64| {
            [
                u.x * u.x * iuu + v.x * v.x * ivv,
                u.y * u.y * iuu + v.y * v.y * ivv,
                u.x * u.y * iuu + v.x * v.y * ivv,
            ]
        };
        match self {
            Section::Empty => None,
            Section::Rect { c, u, v, a, b } => {
                let area = a * b;
                Some((
                    area,
                    *c,
                    rotate(u, v, area * a * a / 12.0, area * b * b / 12.0),
                ))
            }
            Section::Circle { c, r } => {
                let area = PI * r * r;
                let i = area * r * r / 4.0;
                Some((area, *c, [i, i, 0.0]))
            }
            Section::Stadium { c, u, l, r } => {
                let (ar, ac) = (2.0 * r * l, PI * r * r);
                // Two half discs at ±l/2: each half disc's centroid is 4r/(3π) beyond its end.
                let iuu = ar * l * l / 12.0
                    + ac * l * l / 4.0
                    + l * ac * 4.0 * r / (3.0 * PI)
                    + ac * r * r / 4.0;
                let ivv = ar * 4.0 * r * r / 12.0 + ac * r * r / 4.0;
                Some((ar + ac, *c, rotate(u, &perp(u), iuu, ivv)))
            }
            Section::Polygon(poly) => poly.moments(),
        }
    }
}

/// A cross-section as oriented segments (outward normal on the right of a → b, so that a
/// closed section runs counter-clockwise in the (x, z) axes).
pub(super) struct Polygon {
    segs: Vec<[Vector2<f64>; 2]>,
    closed: bool,
    lo: Vector2<f64>,
    hi: Vector2<f64>,
}

impl Polygon {
    /// Slice a link-frame triangle mesh by the plane y = 0.
    fn slice(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Section {
        // Both triangles of an edge cut it with the same arithmetic (endpoints in a canonical
        // order), so shared segment ends coincide bit for bit and the parity test is robust.
        let cut = |p: &Point3<f64>, q: &Point3<f64>| {
            let (p, q) = if (p.x, p.y, p.z) <= (q.x, q.y, q.z) {
                (p, q)
            } else {
                (q, p)
            };
            let t = p.y / (p.y - q.y);
            Vector2::new(p.x + t * (q.x - p.x), p.z + t * (q.z - p.z))
        };
        let mut segs = Vec::new();
        for tri in triangles {
            let v = tri.map(|i| &vertices[i as usize]);
            let above = v.map(|p| p.y >= 0.0);
            if above[0] == above[1] && above[1] == above[2] {
                continue;
            }
            let n = (v[1] - v[0]).cross(&(v[2] - v[0]));
            let n2 = Vector2::new(n.x, n.z);
            if n2 == Vector2::zeros() {
                continue;
            }
            let ends: Vec<Vector2<f64>> = (0..3)
                .filter(|&e| above[e] != above[(e + 1) % 3])
                .map(|e| cut(v[e], v[(e + 1) % 3]))
                .collect();
            let (mut a, mut b) = (ends[0], ends[1]);
            let d = b - a;
            if d == Vector2::zeros() {
                continue;
            }
            if d.y * n2.x - d.x * n2.y < 0.0 {
                std::mem::swap(&mut a, &mut b);
            }
            segs.push([a, b]);
        }
        if segs.is_empty() {
            return Section::Empty;
        }
        let mut lo = Vector2::repeat(f64::INFINITY);
        let mut hi = Vector2::repeat(f64::NEG_INFINITY);
        for s in &segs {
            for p in s {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        }
        Section::Polygon(Polygon {
            segs,
            closed: is_closed(vertices, triangles),
            lo,
            hi,
        })
    }

    /// Nearest segment: (distance, closest point, segment index).
    fn nearest(&self, q: &Vector2<f64>) -> (f64, Vector2<f64>, usize) {
        let mut best = (f64::INFINITY, *q, 0);
        for (i, [a, b]) in self.segs.iter().enumerate() {
            let d = b - a;
            let t = ((q - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            let c = a + d * t;
            let dist = (q - c).norm();
            if dist < best.0 {
                best = (dist, c, i);
            }
        }
        best
    }

    /// Ray-crossing parity: inside a closed section.
    fn contains(&self, q: &Vector2<f64>) -> bool {
        let mut inside = false;
        for [a, b] in &self.segs {
            if (a.y > q.y) != (b.y > q.y) {
                let x = a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if x > q.x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    fn moments(&self) -> Option<(f64, Vector2<f64>, [f64; 3])> {
        if !self.closed {
            return None;
        }
        // A fan of signed triangles (o, a, b) from the box centre o.
        let o = 0.5 * (self.lo + self.hi);
        let (mut area, mut cx, mut cz, mut sxx, mut szz, mut sxz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for [a, b] in &self.segs {
            let (a, b) = (a - o, b - o);
            let cr = a.x * b.y - a.y * b.x;
            area += cr / 2.0;
            cx += cr * (a.x + b.x) / 6.0;
            cz += cr * (a.y + b.y) / 6.0;
            sxx += cr * (a.x * a.x + a.x * b.x + b.x * b.x) / 12.0;
            szz += cr * (a.y * a.y + a.y * b.y + b.y * b.y) / 12.0;
            sxz += cr * (2.0 * a.x * a.y + a.x * b.y + b.x * a.y + 2.0 * b.x * b.y) / 24.0;
        }
        if area.abs() <= 1e-300 {
            return None;
        }
        if area < 0.0 {
            // An inside-out mesh: its triangles wound clockwise seen from outside.
            (area, cx, cz, sxx, szz, sxz) = (-area, -cx, -cz, -sxx, -szz, -sxz);
        }
        let c = Vector2::new(cx / area, cz / area);
        let j = [
            sxx - area * c.x * c.x,
            szz - area * c.y * c.y,
            sxz - area * c.x * c.y,
        ];
        Some((area, o + c, j))
    }
}

impl Solid for Polygon {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let q = Vector2::new(p.x, p.z);
        let (d, _, _) = self.nearest(&q);
        if self.closed && self.contains(&q) {
            -d
        } else {
            d
        }
    }

    fn oriented_distance(&self, p: &Point3<f64>) -> f64 {
        if self.closed {
            return self.distance(p);
        }
        let q = Vector2::new(p.x, p.z);
        let (d, _, i) = self.nearest(&q);
        let [a, b] = self.segs[i];
        let e = b - a;
        // Left of a → b is inside.
        if e.x * (q.y - a.y) - e.y * (q.x - a.x) > 0.0 {
            -d
        } else {
            d
        }
    }

    fn closest(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>, bool) {
        let (_, c, i) = self.nearest(&Vector2::new(p.x, p.z));
        let [a, b] = self.segs[i];
        let e = b - a;
        let t = (c - a).dot(&e) / e.norm_squared();
        let e = e.normalize();
        let on_face = t > 1e-6 && t < 1.0 - 1e-6;
        (
            Point3::new(c.x, 0.0, c.y),
            Vector3::new(e.y, 0.0, -e.x),
            on_face,
        )
    }

    fn thickness(&self, p: &Point3<f64>, dir: &Vector3<f64>) -> Option<f64> {
        let (q, d) = (Vector2::new(p.x, p.z), Vector2::new(dir.x, dir.z));
        let eps = 1e-9 * (self.hi - self.lo).norm().max(1e-12);
        let mut best: Option<f64> = None;
        for [a, b] in &self.segs {
            // q + t d = a + s (b − a)
            let e = b - a;
            let den = d.x * (-e.y) - d.y * (-e.x);
            if den.abs() < 1e-300 {
                continue;
            }
            let r = a - q;
            let t = (r.x * (-e.y) - r.y * (-e.x)) / den;
            let s = (d.x * r.y - d.y * r.x) / den;
            if t > eps && (0.0..=1.0).contains(&s) && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
        best
    }

    fn closed(&self) -> bool {
        self.closed
    }

    fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        (
            Point3::new(self.lo.x, 0.0, self.lo.y),
            Point3::new(self.hi.x, 0.0, self.hi.y),
        )
    }
}

type Mesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// Wind every triangle of a convex mesh centred on the origin outward.
fn outward(mut mesh: Mesh) -> Mesh {
    for t in &mut mesh.1 {
        let v = t.map(|i| mesh.0[i as usize]);
        let n = (v[1] - v[0]).cross(&(v[2] - v[0]));
        let centroid = (v[0].coords + v[1].coords + v[2].coords) / 3.0;
        if n.dot(&centroid) < 0.0 {
            t.swap(1, 2);
        }
    }
    mesh
}

fn box_mesh(size: &Vector3<f64>) -> Mesh {
    let h = size * 0.5;
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let mut triangles = Vec::new();
    for k in 0..3 {
        let (a, b) = (1u32 << ((k + 1) % 3), 1u32 << ((k + 2) % 3));
        for side in [0, 1u32 << k] {
            let quad = [side, side | a, side | a | b, side | b];
            triangles.push([quad[0], quad[1], quad[2]]);
            triangles.push([quad[0], quad[2], quad[3]]);
        }
    }
    outward((vertices, triangles))
}

/// A solid of revolution about z from a profile (r, z) that starts and ends on the axis.
fn lathe(profile: &[(f64, f64)], n: usize) -> Mesh {
    let mut vertices = Vec::new();
    let mut rings: Vec<Vec<u32>> = Vec::new();
    for &(r, z) in profile {
        let start = vertices.len() as u32;
        if r == 0.0 {
            vertices.push(Point3::new(0.0, 0.0, z));
            rings.push(vec![start]);
        } else {
            for j in 0..n {
                let t = 2.0 * PI * j as f64 / n as f64;
                vertices.push(Point3::new(r * t.cos(), r * t.sin(), z));
            }
            rings.push((start..start + n as u32).collect());
        }
    }
    let mut triangles = Vec::new();
    for w in rings.windows(2) {
        let (lo, up) = (&w[0], &w[1]);
        for j in 0..n {
            let j1 = (j + 1) % n;
            let (a, b) = (lo[j % lo.len()], lo[j1 % lo.len()]);
            let (c, d) = (up[j1 % up.len()], up[j % up.len()]);
            if a != b {
                triangles.push([a, b, c]);
            }
            if c != d {
                triangles.push([a, c, d]);
            }
        }
    }
    outward((vertices, triangles))
}

fn cylinder_mesh(radius: f64, length: f64) -> Mesh {
    let h = 0.5 * length;
    lathe(
        &[(0.0, -h), (radius, -h), (radius, h), (0.0, h)],
        TESSELLATION,
    )
}

fn capsule_mesh(radius: f64, length: f64) -> Mesh {
    let h = 0.5 * length;
    let n_lat = TESSELLATION / 4;
    let mut profile = vec![(0.0, -h - radius)];
    for i in 1..=n_lat {
        let phi = -0.5 * PI + 0.5 * PI * i as f64 / n_lat as f64;
        profile.push((radius * phi.cos(), -h + radius * phi.sin()));
    }
    for i in 0..n_lat {
        let phi = 0.5 * PI * i as f64 / n_lat as f64;
        profile.push((radius * phi.cos(), h + radius * phi.sin()));
    }
    profile.push((0.0, h + radius));
    lathe(&profile, TESSELLATION)
}
