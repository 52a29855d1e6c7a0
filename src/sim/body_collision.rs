//! Fluid kept out of rigid links: a geometric backstop behind the pressure solve. At the end of a
//! step, a fluid particle whose path over the step, taken in the link's frame (so that the link's
//! own motion counts), enters a kinematic or dynamic link's geometry is put back at the point of
//! its tangent plane where it would have slid, on the side it came from, and loses the velocity
//! with which it approached the link there.
//!
//! Why: boundary particles hold the fluid off by pressure alone, and where the pressure solve
//! cannot (a part thinner than the spacing, whose single layer a particle can pass between; a
//! splash driven into the corner between two links), a particle that gets inside a body sits among
//! boundary particles at several times the rest density, and the next pressure solve throws it
//! (the default scene's arm, blade in the water, tripped the guard at 54 m/s inside its base). The
//! path is marched by sphere tracing on the link's signed distance, so a part of any thickness is
//! found however far the particle moved. Deformable links have no rigid geometry and are left to
//! the pressure; the moved particle gives no reaction to a dynamic body (it is rare: a particle
//! the solve kept outside never reaches here).

use super::axes::{from_sim, to_sim};
use super::body::{Body, BodyKind};
use super::domain::Domain;
use super::sampling::LinkSdf;
use super::Vect;
use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;

/// Sphere-tracing steps before a path counts as having reached its end.
const MAX_MARCH: usize = 64;

/// A rigid link as the backstop sees it over one step.
struct Link<'a> {
    /// Index of the body in the world's list.
    body: usize,
    sdf: &'a LinkSdf,
    /// Link frame at the start and at the end of the step.
    start: Isometry3<f64>,
    end: Isometry3<f64>,
    /// Bounding sphere of the geometry in the link frame.
    centre: Point3<f64>,
    radius: f64,
}

/// Moves fluid particles that entered a rigid link over the step back out (see the module doc).
/// `x_start`: the fluid's positions at the start of the step; `x`, `v`: at its end. `start_poses`:
/// each body's pose at the start of the step. `mass`: of one fluid particle. Returns how many
/// particles were moved and, per body, the force and the torque about its link origin that take
/// up the momentum the fluid lost (world axes; per unit depth in 2D), so that momentum is kept.
pub struct KeptOut {
    pub moved: usize,
    pub wrenches: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
}

#[allow(clippy::too_many_arguments)]
pub fn keep_fluid_out<const D: usize>(
    bodies: &[Body],
    start_poses: &[Isometry3<f64>],
    domain: &Domain<D>,
    x_start: &[Vect<D>],
    x: &mut [Vect<D>],
    v: &mut [Vect<D>],
    dt: f64,
    r0: f64,
    mass: f64,
) -> KeptOut {
    let links: Vec<Link> = bodies
        .iter()
        .zip(start_poses)
        .enumerate()
        .filter(|(_, (b, _))| b.kind != BodyKind::Deformable)
        .filter_map(|(i, (b, p0))| {
            let sdf = b.shape.as_deref()?;
            let (lo, hi) = b.aabb;
            Some(Link {
                body: i,
                sdf,
                start: *p0,
                end: b.pose,
                centre: Point3::from((lo + hi) * 0.5),
                radius: (hi - lo).norm() * 0.5,
            })
        })
        .collect();
    let n = links.len();
    if n == 0 {
        return KeptOut {
            moved: 0,
            wrenches: Vec::new(),
        };
    }
    let eps = 1e-4 * r0;
    let zero = || (0usize, vec![(Vector3::zeros(), Vector3::zeros()); n]);
    let (moved, sums) = x
        .par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(x_start.par_iter())
        .with_min_len(512)
        .fold(zero, |(mut count, mut acc), ((x, v), x0)| {
            let mut moved = false;
            for (k, link) in links.iter().enumerate() {
                let before = from_sim::<D>(v);
                if keep_out_of(link, domain, x0, x, v, dt, eps) {
                    moved = true;
                    let f = (before - from_sim::<D>(v)) * (mass / dt);
                    let arm = from_sim::<D>(x) - link.end.translation.vector;
                    acc[k].0 += f;
                    acc[k].1 += arm.cross(&f);
                }
            }
            // Out of a link lying on a tank face may mean through that face: then out along it.
            if moved && domain.confine(x, v) {
                out_along_face(&links, domain, x, v, 0.25 * r0, eps);
            }
            count += usize::from(moved);
            (count, acc)
        })
        .reduce(zero, |(ca, mut a), (cb, b)| {
            for (p, q) in a.iter_mut().zip(b) {
                p.0 += q.0;
                p.1 += q.1;
            }
            (ca + cb, a)
        });
    KeptOut {
        moved,
        wrenches: links
            .iter()
            .zip(sums)
            .map(|(l, (f, t))| (l.body, f, t))
            .collect(),
    }
}

fn keep_out_of<const D: usize>(
    link: &Link,
    domain: &Domain<D>,
    x0: &Vect<D>,
    x: &mut Vect<D>,
    v: &mut Vect<D>,
    dt: f64,
    eps: f64,
) -> bool {
    // The particle's image nearest the link, and its path over the step (periodic tanks wrap).
    let c_world = to_sim::<D>(&(link.end * link.centre).coords);
    let rel = from_sim::<D>(&domain.delta(x, &c_world));
    let p1w = (link.end * link.centre).coords + rel;
    let disp = from_sim::<D>(&domain.delta(x, x0));
    let reach = link.radius + disp.norm();
    if rel.norm() > reach {
        return false;
    }
    let p1 = link.end.inverse_transform_point(&Point3::from(p1w));
    let p0 = link
        .start
        .inverse_transform_point(&Point3::from(p1w - disp));
    let d0 = link.sdf.distance(&p0);
    let (out, normal) = if d0 < 0.0 {
        // Already inside at the start (the link swept over it last step): out the nearest way.
        let n = gradient(link.sdf, &p0, eps);
        (p0 - n * (d0 - eps), n)
    } else {
        let Some(hit) = march(link.sdf, &p0, &p1, d0, eps) else {
            return false;
        };
        // The normal on the approach side: a single layer has one on each.
        let back = (p0 - hit).try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        let n = gradient(link.sdf, &(hit + back * (2.0 * eps)), eps);
        // Slide: the end point projected onto the tangent plane at the hit, where the path there
        // stays outside; else the hit itself.
        let slid = p1 - n * ((p1 - hit).dot(&n) - eps);
        if march(link.sdf, &p0, &slid, d0, eps).is_none() {
            (slid, n)
        } else {
            (hit + n * eps, n)
        }
    };
    let out_w = link.end * out;
    let mut xn = to_sim::<D>(&(out_w.coords - p1w)) + *x;
    domain.wrap(&mut xn);
    *x = xn;
    // The link's velocity at that point, and the approach taken off.
    let at_start = link.start * out;
    let v_link = (out_w - at_start) / dt;
    let n_w = link.end.rotation * normal;
    let v3 = from_sim::<D>(v);
    let vn = (v3 - v_link).dot(&n_w);
    if vn < 0.0 {
        *v -= to_sim::<D>(&(n_w * vn));
    }
    true
}

/// A particle that a link put back through a closed tank face, and that the face put back
/// inside the link (a body resting on the floor, the film under it squeezed to nothing), leaves
/// the link along the face: to the nearest point outside every link, searched in steps of `step`
/// along the axes in the face's plane, within the tank. Without this it stays trapped between
/// the two at tens of percent over rest density until the pressure throws it (measured: a
/// 2120 kg/m³ box landing at 0.4 m/s, a particle thrown at 18 m/s from under its edge). The
/// velocity back towards the link is taken off. Left where it is when no such point is found.
fn out_along_face<const D: usize>(
    links: &[Link],
    domain: &Domain<D>,
    x: &mut Vect<D>,
    v: &mut Vect<D>,
    step: f64,
    eps: f64,
) {
    let inside = |p: &Vect<D>| {
        links.iter().any(|l| {
            let c = to_sim::<D>(&(l.end * l.centre).coords);
            let w = (l.end * l.centre).coords + from_sim::<D>(&domain.delta(p, &c));
            l.sdf
                .distance(&l.end.inverse_transform_point(&Point3::from(w)))
                < eps
        })
    };
    if !inside(x) {
        return;
    }
    let reach = links.iter().map(|l| 2.0 * l.radius).fold(0.0, f64::max) + step;
    let in_tank = |p: &Vect<D>| {
        (0..D).all(|k| domain.periodic[k] || (p[k] >= domain.lo[k] && p[k] <= domain.hi[k]))
    };
    // Axes along which the particle is not pinned to a closed face.
    let free = |k: usize| domain.periodic[k] || (x[k] > domain.lo[k] && x[k] < domain.hi[k]);
    let mut best: Option<(f64, Vect<D>, Vect<D>)> = None;
    for k in (0..D).filter(|&k| free(k)) {
        for sign in [-1.0, 1.0] {
            let mut dir = Vect::<D>::zeros();
            dir[k] = sign;
            let mut s = step;
            while s <= reach && best.as_ref().is_none_or(|b| s < b.0) {
                let mut p = *x + dir * (s as super::Real);
                if !in_tank(&p) {
                    break;
                }
                if !inside(&p) {
                    domain.wrap(&mut p);
                    best = Some((s, p, dir));
                    break;
                }
                s += step;
            }
        }
    }
    if let Some((_, p, dir)) = best {
        *x = p;
        let back = v.dot(&dir);
        if back < 0.0 {
            *v -= dir * back;
        }
    }
}

/// First point of the segment a → b within `eps` of the surface, by sphere tracing from `a`
/// (whose distance `da` ≥ 0); None when the segment stays outside. The signed distance outside
/// is exact (or, for overlapping parts, a lower bound), so each step is safe.
fn march(
    sdf: &LinkSdf,
    a: &Point3<f64>,
    b: &Point3<f64>,
    da: f64,
    eps: f64,
) -> Option<Point3<f64>> {
    let seg = b - a;
    let len = seg.norm();
    let dir = if len > 0.0 {
        seg / len
    } else {
        Vector3::zeros()
    };
    let (mut s, mut d) = (0.0, da);
    for _ in 0..MAX_MARCH {
        if d < eps {
            return Some(a + dir * s);
        }
        if s + d >= len {
            return None;
        }
        s += d;
        d = sdf.distance(&(a + dir * s));
    }
    None
}

/// Outward unit normal from central differences of the signed distance (in the x–z plane for a
/// 2D link, whose distance ignores y).
fn gradient(sdf: &LinkSdf, p: &Point3<f64>, eps: f64) -> Vector3<f64> {
    let h = 10.0 * eps;
    let mut g = Vector3::zeros();
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = h;
        g[k] = sdf.distance(&(p + e)) - sdf.distance(&(p - e));
    }
    g.try_normalize(0.0).unwrap_or_else(Vector3::z)
}
