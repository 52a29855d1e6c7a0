//! Link geometry in the link frame, as a URDF describes it (f64, metres). The loaders in
//! `crate::robot` produce it; `sampling` turns it into boundary particles.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Full edge lengths along the part's x, y, z.
    Box {
        size: Vector3<f64>,
    },
    Sphere {
        radius: f64,
    },
    /// Axis along the part's z (URDF convention), centred on the origin.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// Axis along z; `length` is the cylindrical part between the two hemisphere centres.
    Capsule {
        radius: f64,
        length: f64,
    },
    /// Triangle mesh, already scaled; triangles counter-clockwise seen from outside.
    Mesh {
        vertices: Vec<Point3<f64>>,
        triangles: Vec<[u32; 3]>,
    },
}

/// One piece of a link's geometry: a shape placed in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub shape: Shape,
    pub origin: Isometry3<f64>,
}

/// Mass, centre of mass (link frame) and inertia tensor about the centre of mass (link axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProps {
    pub mass: f64,
    pub com: Point3<f64>,
    pub inertia: Matrix3<f64>,
}
