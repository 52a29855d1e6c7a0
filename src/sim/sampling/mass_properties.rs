//! Mass properties and volumes of a link's geometry, consistent with its sampling.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Point3, Vector3};
use parry3d_f64::mass_properties::MassProperties;

use super::checks::{is_closed, validate_part};
use super::section::Section;
use crate::sim::geometry::{MassProps, Part, Shape};

/// Mass (kg), centre of mass (link frame, m) and inertia about the centre of mass (link axes,
/// kg·m²) of a solid of uniform `density` (kg/m³ in 3D).
///
/// - dim = 3: closed forms for primitives, parry's `from_trimesh` for closed meshes, combined
///   by the parallel-axis theorem. Overlaps between parts are counted twice (ignored), and open
///   meshes (no volume) and invalid parts count zero.
/// - dim = 2: the y = 0 cross-section as a body of unit depth, `density` per unit depth times
///   area: mass = density·area, com in the plane (y = 0). The inertia is that of the lamina:
///   `inertia[(1,1)]` = I_yy = ∫(x² + z²) dm per unit depth, I_xx = ∫z² dm, I_zz = ∫x² dm,
///   I_xz = −∫xz dm (about the com). Exact for rectangles, discs, stadiums and sliced meshes;
///   a tilted cylinder or capsule is tessellated (256 segments around). Overlaps are ignored.
///
/// With no mass at all, mass = 0, com = origin and inertia = 0.
pub fn mass_properties(parts: &[Part], density: f64, dim: usize) -> MassProps {
    let pieces: Vec<(f64, Point3<f64>, Matrix3<f64>)> = if dim == 2 {
        parts
            .iter()
            .filter(|p| validate_part(p).is_ok())
            .filter_map(|p| Section::of(p).moments())
            .map(|(area, c, [jxx, jzz, jxz])| {
                let m = density * area;
                let i = Matrix3::new(jzz, 0.0, -jxz, 0.0, jxx + jzz, 0.0, -jxz, 0.0, jxx) * density;
                (m, Point3::new(c.x, 0.0, c.y), i)
            })
            .collect()
    } else {
        parts
            .iter()
            .filter(|p| validate_part(p).is_ok())
            .map(|p| {
                let (m, c, i) = part_3d(&p.shape, density);
                let r = p.origin.rotation.to_rotation_matrix();
                (m, p.origin * c, r.matrix() * i * r.matrix().transpose())
            })
            .collect()
    };
    combine(&pieces)
}

/// Geometric volume (m³, dim = 3) or cross-section area (m², dim = 2) of the parts, overlaps
/// counted twice; open meshes count zero.
pub fn volume(parts: &[Part], dim: usize) -> f64 {
    mass_properties(parts, 1.0, dim).mass
}

/// Mass, com and inertia about the com of one part in its own frame.
fn part_3d(shape: &Shape, density: f64) -> (f64, Point3<f64>, Matrix3<f64>) {
    let diag = |x: f64, y: f64, z: f64| Matrix3::from_diagonal(&Vector3::new(x, y, z));
    let o = Point3::origin();
    match shape {
        Shape::Box { size } => {
            let m = density * size.x * size.y * size.z;
            let s = size.component_mul(size);
            (m, o, diag(s.y + s.z, s.x + s.z, s.x + s.y) * (m / 12.0))
        }
        Shape::Sphere { radius } => {
            let m = density * 4.0 / 3.0 * PI * radius.powi(3);
            let i = 0.4 * m * radius * radius;
            (m, o, diag(i, i, i))
        }
        Shape::Cylinder { radius, length } => {
            let (r2, l2) = (radius * radius, length * length);
            let m = density * PI * r2 * length;
            let side = m * (3.0 * r2 + l2) / 12.0;
            (m, o, diag(side, side, 0.5 * m * r2))
        }
        Shape::Capsule { radius, length } => {
            let (r, l) = (*radius, *length);
            let mc = density * PI * r * r * l;
            // One hemisphere; about its centroid (3r/8 above its flat face) moved to the
            // capsule's centre it gives m (2r²/5 + l²/4 + 3lr/8) about a transverse axis.
            let mh = density * 2.0 / 3.0 * PI * r.powi(3);
            let side = mc * (r * r / 4.0 + l * l / 12.0)
                + 2.0 * mh * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
            let axial = 0.5 * mc * r * r + 2.0 * 0.4 * mh * r * r;
            (mc + 2.0 * mh, o, diag(side, side, axial))
        }
        Shape::Mesh {
            vertices,
            triangles,
        } => {
            if !is_closed(vertices, triangles) {
                return (0.0, o, Matrix3::zeros());
            }
            let mp = MassProperties::from_trimesh(density, vertices, triangles);
            (mp.mass(), mp.local_com, mp.reconstruct_inertia_matrix())
        }
    }
}

/// Sum pieces (mass, com, inertia about own com) about their common com.
fn combine(pieces: &[(f64, Point3<f64>, Matrix3<f64>)]) -> MassProps {
    let mass: f64 = pieces.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return MassProps {
            mass: 0.0,
            com: Point3::origin(),
            inertia: Matrix3::zeros(),
        };
    }
    let com = Point3::from(
        pieces
            .iter()
            .map(|(m, c, _)| c.coords * *m)
            .sum::<Vector3<f64>>()
            / mass,
    );
    let inertia = pieces
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    MassProps { mass, com, inertia }
}
