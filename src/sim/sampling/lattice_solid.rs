//! Lattice sampling of a solid known only by its signed distance (triangle meshes in 3D, sliced
//! cross-sections in 2D): a lattice of spacing ≈ r0 fitted to the solid's bounding box (so a
//! box-shaped mesh is sampled like the box primitive), keeping the points whose depth lies in
//! (0, cutoff). Then a thinness check: the surface is sampled at spacing ≈ r0, and where the
//! solid is locally thinner than 1.5 lattice spacings (a ray cast inward) particles are added half
//! the local thickness (at most r0/2) below the surface, from surface samples at r0/4, wherever no
//! particle lies within [`THIN_SPACING`]: a thin region is a single layer (or two) sampled at about
//! r0/2, as a one-cell box primitive is, because at r0 a fluid particle pushed against it squeezes
//! through its holes.

use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::{TriMesh, TriMeshFlags, TrianglePointLocation};
use rayon::prelude::*;

use super::checks::is_closed;
use super::dedup_grid::DedupGrid;
use super::layers_primitive::{cells, thin};
use super::notes::PartNotes;

/// Least distance, in r0, between the particles added in thin regions: the greedy pass over surface
/// samples at r0/4 leaves every point of the mid-surface within this of a particle.
const THIN_SPACING: f64 = 0.45;

/// What the lattice sampler needs to know about a solid. Points are 3D; a 2D solid ignores y
/// and answers with y = 0.
pub(super) trait Solid: Sync {
    /// Signed distance (m), negative inside; unsigned for an open surface.
    fn distance(&self, p: &Point3<f64>) -> f64;
    /// Distance signed by the surface's orientation, also for an open surface.
    fn oriented_distance(&self, p: &Point3<f64>) -> f64;
    /// Nearest surface point, the outward unit normal there, and whether that point lies
    /// well inside a face (not on an edge, where an inward ray would graze the next face).
    fn closest(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>, bool);
    /// From surface point `p`, how far along `dir` (inward) the other side lies.
    fn thickness(&self, p: &Point3<f64>, dir: &Vector3<f64>) -> Option<f64>;
    fn closed(&self) -> bool;
    /// Axis-aligned bounds (lo, hi).
    fn bounds(&self) -> (Point3<f64>, Point3<f64>);
}

/// Lattice points over [lo, hi]: along x, z and (in 3D) y. `fit`: n = round(extent / r0) cells
/// per axis, points at the cell centres; otherwise spacing r0 from lo − r0 to hi + r0.
/// Returns the points (x fastest varies last: deterministic order) and the largest spacing.
fn lattice(
    lo: &Point3<f64>,
    hi: &Point3<f64>,
    r0: f64,
    dim: usize,
    fit: bool,
) -> (Vec<Point3<f64>>, f64) {
    let axis = |k: usize| -> Vec<f64> {
        if dim == 2 && k == 1 {
            return vec![0.0];
        }
        let ext = hi[k] - lo[k];
        if fit {
            let (n, s) = cells(ext, r0);
            (0..n).map(|i| lo[k] + (i as f64 + 0.5) * s).collect()
        } else {
            let n = ((ext + 2.0 * r0) / r0).ceil() as usize + 1;
            (0..n).map(|i| lo[k] - r0 + i as f64 * r0).collect()
        }
    };
    let (xs, ys, zs) = (axis(0), axis(1), axis(2));
    let spacing = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 0.0 };
    let smax = spacing(&xs).max(spacing(&ys)).max(spacing(&zs)).max(r0);
    let mut pts = Vec::with_capacity(xs.len() * ys.len() * zs.len());
    for &x in &xs {
        for &y in &ys {
            for &z in &zs {
                pts.push(Point3::new(x, y, z));
            }
        }
    }
    (pts, smax)
}

/// Surface samples at spacing ≈ `r`, over the box [lo, hi]: lattice points within a slab of
/// thickness r around the surface, projected onto it. A slab of thickness r holds on average one
/// lattice point per r² of surface, whatever the surface's orientation. The slab is shifted by
/// 0.1 r so that a face lying exactly between two lattice planes gets one sheet of samples, not
/// zero or two.
fn surface_samples<S: Solid>(
    s: &S,
    r: f64,
    (lo, hi): (Point3<f64>, Point3<f64>),
    dim: usize,
) -> Vec<(Point3<f64>, Vector3<f64>, bool)> {
    let (grid, _) = lattice(&lo, &hi, r, dim, false);
    grid.par_iter()
        .filter_map(|p| {
            let d = s.oriented_distance(p);
            (d > -0.4 * r && d <= 0.6 * r).then(|| s.closest(p))
        })
        .collect()
}

/// Lattice particles of a solid in its own frame (see the module doc).
pub(super) fn sample_solid<S: Solid>(
    s: &S,
    r0: f64,
    cutoff: f64,
    dim: usize,
) -> (Vec<Point3<f64>>, PartNotes) {
    let surface = surface_samples(s, r0, s.bounds(), dim);
    if !s.closed() {
        let pts = surface.iter().map(|(p, _, _)| *p).collect();
        let notes = PartNotes {
            open: true,
            ..Default::default()
        };
        return (pts, notes);
    }
    let (lo, hi) = s.bounds();
    let (grid, smax) = lattice(&lo, &hi, r0, dim, true);
    let depth: Vec<f64> = grid.par_iter().map(|p| -s.distance(p)).collect();
    let mut pts: Vec<Point3<f64>> = grid
        .iter()
        .zip(&depth)
        .filter(|(_, &d)| d > 0.0 && d < cutoff)
        .map(|(p, _)| *p)
        .collect();

    let mut near = DedupGrid::new(r0);
    for p in &pts {
        near.insert(p);
    }
    let mut thinnest = f64::INFINITY;
    let mut thin_lo = Point3::from(Vector3::repeat(f64::INFINITY));
    let mut thin_hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
    for (p, n, on_face) in &surface {
        // Only where the solid is locally thin: thick regions are closed by the lattice, and
        // the gap test alone would flag a lattice that merely sits askew to a face.
        let Some(t) = s.thickness(p, &-n) else {
            continue;
        };
        if *on_face {
            thinnest = thinnest.min(t);
        }
        if t < 1.5 * smax {
            thin_lo = thin_lo.inf(p);
            thin_hi = thin_hi.sup(p);
        }
    }
    let mut added = 0;
    if thin_lo.x <= thin_hi.x {
        let margin = Vector3::repeat(r0);
        let fine = surface_samples(s, 0.25 * r0, (thin_lo - margin, thin_hi + margin), dim);
        for (p, n, _) in &fine {
            let inward = -n;
            let Some(t) = s.thickness(p, &inward) else {
                continue;
            };
            if t >= 1.5 * smax {
                continue;
            }
            let mut q = p + inward * (0.5 * t).min(0.5 * r0);
            if dim == 2 {
                q.y = 0.0;
            }
            if !near.near(&q, THIN_SPACING * r0) {
                near.insert(&q);
                pts.push(q);
                added += 1;
            }
        }
    }
    let notes = PartNotes {
        thin: thin(thinnest, r0),
        thin_region_added: added,
        ..Default::default()
    };
    (pts, notes)
}

/// A triangle mesh in its part frame, with oriented pseudo-normals for inside/outside.
pub(super) struct MeshSolid {
    mesh: TriMesh,
    closed: bool,
    lo: Point3<f64>,
    hi: Point3<f64>,
}

impl MeshSolid {
    /// The mesh must be valid (non-empty, indices in range): see `validate_part`.
    pub(super) fn new(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let closed = is_closed(vertices, triangles);
        let mesh = TriMesh::with_flags(
            vertices.to_vec(),
            triangles.to_vec(),
            TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES,
        );
        let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for t in triangles {
            for &i in t {
                let v = &vertices[i as usize];
                lo = lo.inf(v);
                hi = hi.sup(v);
            }
        }
        Self {
            mesh,
            closed,
            lo,
            hi,
        }
    }

    /// Boundary particles in the part frame: lattice for a closed mesh, surface for an open one.
    pub(super) fn sample(&self, r0: f64, cutoff: f64) -> (Vec<Point3<f64>>, PartNotes) {
        sample_solid(self, r0, cutoff, 3)
    }
}

impl Solid for MeshSolid {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let d = self.oriented_distance(p);
        if self.closed {
            d
        } else {
            d.abs()
        }
    }

    fn oriented_distance(&self, p: &Point3<f64>) -> f64 {
        let proj = self.mesh.project_local_point(p, false);
        let d = (p - proj.point).norm();
        if proj.is_inside {
            -d
        } else {
            d
        }
    }

    fn closest(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>, bool) {
        let (proj, (tri, loc)) = self.mesh.project_local_point_and_get_location(p, false);
        let on_face =
            matches!(loc, TrianglePointLocation::OnFace(_, w) if w.iter().all(|&x| x > 1e-6));
        let n = self
            .mesh
            .triangle(tri)
            .normal()
            .map(|n| n.into_inner())
            .unwrap_or_else(Vector3::z);
        (proj.point, n, on_face)
    }

    fn thickness(&self, p: &Point3<f64>, dir: &Vector3<f64>) -> Option<f64> {
        let eps = 1e-9 * (self.hi - self.lo).norm().max(1e-12);
        let ray = Ray::new(p + dir * eps, *dir);
        self.mesh
            .cast_local_ray(&ray, f64::MAX, false)
            .map(|t| t + eps)
    }

    fn closed(&self) -> bool {
        self.closed
    }

    fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        (self.lo, self.hi)
    }
}
