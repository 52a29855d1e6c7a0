//! Checks of a part before it is sampled or weighed: sizes, mesh indices, and whether a mesh is
//! closed.

use crate::sim::geometry::{Part, Shape};
use nalgebra::Point3;

/// True when the mesh is closed: every edge is shared by exactly two triangles. Vertices at the
/// same position count as one (mesh files often repeat them per triangle).
pub fn is_closed(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> bool {
    use std::collections::HashMap;
    if triangles.is_empty() {
        return false;
    }
    let mut canon: HashMap<[u64; 3], u32> = HashMap::new();
    let ids: Vec<u32> = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
            *canon.entry(key).or_insert(i as u32)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles {
        if t.iter().any(|&i| i as usize >= vertices.len()) {
            return false;
        }
        for e in 0..3 {
            let (a, b) = (ids[t[e] as usize], ids[t[(e + 1) % 3] as usize]);
            if a == b {
                continue; // degenerate edge
            }
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().all(|&n| n == 2)
}

/// Whether a part can be sampled: positive, finite sizes; a mesh with triangles, finite
/// vertices and indices in range.
pub(super) fn validate_part(part: &Part) -> Result<(), String> {
    let positive = |name: &str, x: f64| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(format!("{name} must be positive and finite, got {x}"))
        }
    };
    match &part.shape {
        Shape::Box { size } => {
            positive("box size x", size.x)?;
            positive("box size y", size.y)?;
            positive("box size z", size.z)
        }
        Shape::Sphere { radius } => positive("sphere radius", *radius),
        Shape::Cylinder { radius, length } => {
            positive("cylinder radius", *radius)?;
            positive("cylinder length", *length)
        }
        Shape::Capsule { radius, length } => {
            positive("capsule radius", *radius)?;
            if length.is_finite() && *length >= 0.0 {
                Ok(())
            } else {
                Err(format!("capsule length must be ≥ 0, got {length}"))
            }
        }
        Shape::Mesh {
            vertices,
            triangles,
        } => {
            if triangles.is_empty() {
                return Err("mesh has no triangles".into());
            }
            if vertices
                .iter()
                .any(|v| !v.coords.iter().all(|x| x.is_finite()))
            {
                return Err("mesh has a non-finite vertex".into());
            }
            if triangles
                .iter()
                .flatten()
                .any(|&i| i as usize >= vertices.len())
            {
                return Err(format!(
                    "mesh triangle index out of range ({} vertices)",
                    vertices.len()
                ));
            }
            Ok(())
        }
    }
}
