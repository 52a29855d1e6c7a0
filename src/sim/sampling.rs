//! Boundary particles of URDF links (Akinci et al. 2012, "Versatile rigid-fluid coupling for
//! incompressible SPH", §3), sampled the way the tank walls are: layers at depth (l + ½)·r0 below
//! the geometric surface, so the outermost layer sits r0/2 inside the solid and the volume the
//! particles displace equals the geometric volume.
//!
//! - Primitives are sampled by exact layered surfaces (`layers_primitive`): a box by a lattice
//!   aligned to its own axes, a sphere by Fibonacci points on concentric spheres, a cylinder and
//!   a capsule by rings. In 2D (the vertical x–z plane) the y = 0 cross-section is sampled
//!   exactly where it is a rectangle, a disc or a stadium (`section`).
//! - Triangle meshes, and any cross-section not covered exactly, by a lattice of spacing ≈ r0
//!   keeping the points whose depth (−signed distance) lies in the band (`lattice_solid`).
//! - Mass properties and volumes of the same geometry (`mass_properties`).
//!
//! Everything here is in the link frame, in metres; output order is deterministic.

use nalgebra::{Isometry3, Point3, Vector3};

use super::geometry::{Part, Shape};

mod checks;
mod dedup_grid;
mod lattice_solid;
mod layers_primitive;
mod mass_properties;
mod notes;
mod section;
#[cfg(test)]
mod tests;

pub use checks::is_closed;
use checks::validate_part;
use dedup_grid::DedupGrid;
pub use mass_properties::{mass_properties, volume};

use lattice_solid::{MeshSolid, Solid};
use section::Section;

/// Boundary particles of one link.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sampled {
    /// Particle positions in the link frame (m). In 2D every point has y = 0 exactly.
    pub points: Vec<Point3<f64>>,
    /// Things the user should know (thin parts, open meshes), each naming the link.
    pub warnings: Vec<String>,
}

/// Why a link could not be sampled. Every message names the link.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    #[error("link '{link}': sampling gave no particles (the body is smaller than one particle, or in 2D it misses the y = 0 plane)")]
    Empty { link: String },
    #[error("link '{link}': part {part}: {reason}")]
    InvalidShape {
        link: String,
        part: usize,
        reason: String,
    },
    #[error("link '{link}': {reason}")]
    InvalidParameter { link: String, reason: String },
}

/// Boundary particles of a rigid link: layers at depth (l + ½)·r0 below the geometric surface,
/// l = 0, 1, … while the depth is below `band` (a band of thickness `band` inward, as for the
/// tank walls; band = h typically). `r0`, `band` in metres; `dim` is 2 (the y = 0 section in
/// the x–z plane) or 3.
///
/// Guarantees: primitives are sampled exactly (see the module doc); lattice-sampled meshes keep
/// depths in (0, band). Points of one part lying deeper than r0/2 inside another part are
/// dropped, and so is any point closer than r0/2 to one already kept. A part thinner than r0
/// gets a single closed layer and a warning; an open mesh gets points on its triangles and a
/// warning. Same input, same points in the same order.
pub fn sample_surface(
    parts: &[Part],
    r0: f64,
    band: f64,
    dim: usize,
    link: &str,
) -> Result<Sampled, SampleError> {
    if !(band.is_finite() && band > 0.0) {
        return Err(SampleError::InvalidParameter {
            link: link.to_owned(),
            reason: format!("band must be positive and finite, got {band}"),
        });
    }
    sample(parts, r0, Some(band), dim, link)
}

/// Particles through the whole volume of a deformable link (all depths), with the same
/// outermost layer at r0/2 below the surface as [`sample_surface`].
pub fn sample_volume(
    parts: &[Part],
    r0: f64,
    dim: usize,
    link: &str,
) -> Result<Sampled, SampleError> {
    sample(parts, r0, None, dim, link)
}

/// Signed distance (m) from a link-frame point to the union of the parts' surfaces; negative
/// inside. Exact for primitives outside the union and inside a single part; inside overlapping
/// parts it is the minimum of the parts' distances. Open meshes give an unsigned distance (they
/// have no inside). This is the 3D distance: for a 2D scene pass y = 0 points, or use
/// [`LinkSdf`] with dim = 2 for the distance within the cross-section. Builds the meshes'
/// acceleration structures on every call: for many points, build a [`LinkSdf`] once.
pub fn signed_distance(parts: &[Part], p: &Point3<f64>) -> f64 {
    LinkSdf::new(parts, 3).distance(p)
}

/// Signed distance to a link's geometry, prepared once for many queries.
pub struct LinkSdf {
    parts: Vec<PartSdf>,
}

enum PartSdf {
    Primitive {
        origin: Isometry3<f64>,
        shape: Shape,
    },
    Mesh {
        origin: Isometry3<f64>,
        mesh: Box<MeshSolid>,
    },
    Section(Section),
}

impl LinkSdf {
    /// `dim` = 3: the solid union; `dim` = 2: the union of the y = 0 cross-sections, with the
    /// distance measured within the x–z plane (the y coordinate of a query is ignored).
    /// Invalid parts (degenerate meshes, non-positive sizes) are skipped.
    pub fn new(parts: &[Part], dim: usize) -> Self {
        let parts = parts
            .iter()
            .filter(|p| validate_part(p).is_ok())
            .map(|p| PartSdf::new(p, dim))
            .collect();
        Self { parts }
    }

    /// Signed distance (m); negative inside; +∞ with no valid part.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        (0..self.parts.len())
            .map(|i| self.part_distance(i, p))
            .fold(f64::INFINITY, f64::min)
    }

    fn part_distance(&self, i: usize, p: &Point3<f64>) -> f64 {
        match &self.parts[i] {
            PartSdf::Primitive { origin, shape } => {
                primitive_distance(shape, &origin.inverse_transform_point(p))
            }
            PartSdf::Mesh { origin, mesh } => mesh.distance(&origin.inverse_transform_point(p)),
            PartSdf::Section(s) => s.distance(p),
        }
    }
}

impl PartSdf {
    fn new(part: &Part, dim: usize) -> Self {
        if dim == 2 {
            return PartSdf::Section(Section::of(part));
        }
        match &part.shape {
            Shape::Mesh {
                vertices,
                triangles,
            } => PartSdf::Mesh {
                origin: part.origin,
                mesh: Box::new(MeshSolid::new(vertices, triangles)),
            },
            shape => PartSdf::Primitive {
                origin: part.origin,
                shape: shape.clone(),
            },
        }
    }
}

/// Exact signed distance to a primitive, in its own frame. Meshes are not handled here.
fn primitive_distance(shape: &Shape, q: &Point3<f64>) -> f64 {
    match shape {
        Shape::Box { size } => box_distance(&(size * 0.5), &q.coords),
        Shape::Sphere { radius } => q.coords.norm() - radius,
        Shape::Cylinder { radius, length } => {
            let d = [q.xy().coords.norm() - radius, q.z.abs() - 0.5 * length];
            let outside = (d[0].max(0.0).powi(2) + d[1].max(0.0).powi(2)).sqrt();
            outside + d[0].max(d[1]).min(0.0)
        }
        Shape::Capsule { radius, length } => {
            let z = q.z.clamp(-0.5 * length, 0.5 * length);
            (q.coords - Vector3::new(0.0, 0.0, z)).norm() - radius
        }
        Shape::Mesh { .. } => f64::INFINITY,
    }
}

fn box_distance(half: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let d = q.abs() - half;
    d.map(|x| x.max(0.0)).norm() + d.max().min(0.0)
}

/// Number of layers l = 0, 1, … with (l + ½)·r0 < band (at least one).
fn layer_count(r0: f64, band: f64) -> usize {
    ((band / r0 - 0.5 - 1e-9).ceil().max(1.0)) as usize
}

fn sample(
    parts: &[Part],
    r0: f64,
    band: Option<f64>,
    dim: usize,
    link: &str,
) -> Result<Sampled, SampleError> {
    let bad = |reason: String| SampleError::InvalidParameter {
        link: link.to_owned(),
        reason,
    };
    if !(r0.is_finite() && r0 > 0.0) {
        return Err(bad(format!(
            "particle spacing r0 must be positive, got {r0}"
        )));
    }
    if dim != 2 && dim != 3 {
        return Err(bad(format!("dim must be 2 or 3, got {dim}")));
    }
    for (i, part) in parts.iter().enumerate() {
        validate_part(part).map_err(|reason| SampleError::InvalidShape {
            link: link.to_owned(),
            part: i,
            reason,
        })?;
    }
    let n_layers = band.map_or(usize::MAX, |b| layer_count(r0, b));
    // Lattice-sampled parts keep depths below the last layer's cell boundary, and below band.
    let cutoff = band.map_or(f64::INFINITY, |b| b.min(n_layers as f64 * r0));

    let sdf = LinkSdf::new(parts, dim);
    let mut warnings = Vec::new();
    let mut per_part = Vec::with_capacity(parts.len());
    for (i, part) in parts.iter().enumerate() {
        let (points, notes) = match &sdf.parts[i] {
            PartSdf::Section(s) => s.sample(r0, n_layers, cutoff),
            PartSdf::Mesh { origin, mesh } => {
                let (pts, notes) = mesh.sample(r0, cutoff);
                (pts.iter().map(|p| origin * p).collect(), notes)
            }
            PartSdf::Primitive { origin, shape } => {
                let (pts, notes) = layers_primitive::sample_3d(shape, r0, n_layers);
                (pts.iter().map(|p| origin * p).collect(), notes)
            }
        };
        let kind = shape_name(&part.shape);
        if let Some(t) = notes.thin {
            warnings.push(format!(
                "link '{link}': part {i} ({kind}) is {t:.4e} m thick, thinner than r0 = {r0:.4e} m; sampled as a single layer"
            ));
        }
        if notes.thin_region_added > 0 {
            warnings.push(format!(
                "link '{link}': part {i} ({kind}) has regions thinner than r0 = {r0:.4e} m; {} particles added there as a single layer",
                notes.thin_region_added
            ));
        }
        if notes.open {
            warnings.push(format!(
                "link '{link}': part {i} ({kind}) is not closed; sampled on its surface only (one layer on its triangles, depth 0)"
            ));
        }
        per_part.push(points);
    }

    // The union: drop what lies deeper than r0/2 inside another part, then near-duplicates (closer than 0.4 r0).
    // 0.4 r0, below the r0/2 in-plane spacing of single-layer plates.
    let mut grid = DedupGrid::new(0.4 * r0);
    let mut points = Vec::new();
    for (i, pts) in per_part.iter().enumerate() {
        for p in pts {
            let interior = (0..parts.len())
                .any(|j| j != i && sdf.part_distance(j, p) < -0.5 * r0 * (1.0 + 1e-9));
            if !interior && grid.insert_if_far(p) {
                points.push(*p);
            }
        }
    }
    if points.is_empty() {
        return Err(SampleError::Empty {
            link: link.to_owned(),
        });
    }
    Ok(Sampled { points, warnings })
}

fn shape_name(shape: &Shape) -> &'static str {
    match shape {
        Shape::Box { .. } => "box",
        Shape::Sphere { .. } => "sphere",
        Shape::Cylinder { .. } => "cylinder",
        Shape::Capsule { .. } => "capsule",
        Shape::Mesh { .. } => "mesh",
    }
}
