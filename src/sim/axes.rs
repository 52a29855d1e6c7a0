//! How the simulation's axes sit in 3D space. A 2D scene lives in the x–z plane: its simulation
//! vectors are (x, z), while bodies, URDF links and messages stay in 3D (x, y, z) with y = 0.

use super::{Real, Vect};
use nalgebra::Vector3;

/// The 3D axis (0 = x, 1 = y, 2 = z) of each simulation axis: (x, z) in 2D, (x, y, z) in 3D.
pub fn space_axes<const D: usize>() -> &'static [usize] {
    if D == 2 {
        &[0, 2]
    } else {
        &[0, 1, 2]
    }
}

/// A 3D (world or body-frame) vector in simulation axes: (x, z) in 2D.
pub fn to_sim<const D: usize>(p: &Vector3<f64>) -> Vect<D> {
    let axes = space_axes::<D>();
    Vect::<D>::from_fn(|k, _| p[axes[k]] as Real)
}

/// A simulation vector as (x, y, z), with y = 0 in 2D.
pub fn from_sim<const D: usize>(v: &Vect<D>) -> Vector3<f64> {
    let mut p = Vector3::zeros();
    for (k, &a) in space_axes::<D>().iter().enumerate() {
        p[a] = v[k] as f64;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_2d_vector_lies_in_the_x_z_plane() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(to_sim::<2>(&p), Vect::<2>::new(1.0, 3.0));
        assert_eq!(from_sim::<2>(&to_sim::<2>(&p)), Vector3::new(1.0, 0.0, 3.0));
        assert_eq!(from_sim::<3>(&to_sim::<3>(&p)), p);
    }
}
