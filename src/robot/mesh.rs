//! Triangle meshes from STL, OBJ and COLLADA files (through `mesh-loader`), as [`Shape::Mesh`].

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Point3, Vector3};

use crate::sim::geometry::Shape;

/// Mesh file formats the loader reads, by lower-case file extension.
pub const SUPPORTED_EXTENSIONS: [&str; 3] = ["stl", "obj", "dae"];

/// Whether `path`'s extension names a supported format (case-insensitive).
pub fn is_supported(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SUPPORTED_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Loads every mesh in the file as one triangle mesh, scaled per axis by `scale`.
///
/// Vertices at the same position are merged (STL stores three per triangle) and triangles that
/// become degenerate are dropped, so a closed surface comes out as a closed indexed mesh. A
/// scale that mirrors (odd number of negative factors) reverses the winding so triangles stay
/// counter-clockwise seen from outside. COLLADA units (`<unit meter>`) are applied by the
/// reader; the error is a description for the caller to place.
pub fn load(path: &Path, scale: Vector3<f64>) -> Result<Shape, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let loader = mesh_loader::Loader::default();
    let scene = match ext.as_deref() {
        Some("stl") => loader.load_stl(path),
        Some("obj") => loader.load_obj(path),
        Some("dae") => loader.load_collada(path),
        _ => return Err("unsupported mesh format".into()),
    }
    .map_err(|e| e.to_string())?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    for mesh in &scene.meshes {
        let mut local = Vec::with_capacity(mesh.vertices.len());
        for v in &mesh.vertices {
            let p = Point3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(format!("vertex {:?} is not finite", v));
            }
            // +0.0 folds -0.0 so the two weld.
            let key = [
                (p.x + 0.0).to_bits(),
                (p.y + 0.0).to_bits(),
                (p.z + 0.0).to_bits(),
            ];
            let id = *index.entry(key).or_insert_with(|| {
                vertices.push(p);
                (vertices.len() - 1) as u32
            });
            local.push(id);
        }
        for f in &mesh.faces {
            let get = |k: usize| {
                local
                    .get(f[k] as usize)
                    .copied()
                    .ok_or_else(|| format!("a face refers to vertex {} of {}", f[k], local.len()))
            };
            let t = [get(0)?, get(1)?, get(2)?];
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                triangles.push(t);
            }
        }
    }
    if triangles.is_empty() {
        return Err("the mesh has no triangles".into());
    }
    for p in &mut vertices {
        p.coords.component_mul_assign(&scale);
    }
    if scale.x * scale.y * scale.z < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    Ok(Shape::Mesh {
        vertices,
        triangles,
    })
}
