//! The algebra a vorticity needs, for the scalar of 2D and the vector of 3D (see the module doc
//! of `turbulence` for the sign convention).

use crate::sim::{Real, Vect};
use nalgebra::Vector3;
use std::ops::{Add, AddAssign, Mul, Sub};

/// The algebra a vorticity needs: a scalar in 2D (the out-of-plane component; stretching
/// vanishes), a 3-vector in 3D. Each stage is written once, generic over it, and instantiated
/// with `Real` or `Vector3<Real>`, so 2D stores and moves one number per particle, not a 3D
/// vector with zeros.
pub trait Omega:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Real, Output = Self>
    + AddAssign
    + PartialEq
    + std::fmt::Debug
{
    /// Whether (ω·∇)u can be non-zero (3D only).
    const STRETCHES: bool;
    fn zero() -> Self;
    fn norm(&self) -> Real;
    /// a × b of two in-plane (2D) or space (3D) vectors.
    fn cross_of<const D: usize>(a: &Vect<D>, b: &Vect<D>) -> Self;
    /// ω × r.
    fn cross_r<const D: usize>(&self, r: &Vect<D>) -> Vect<D>;
    /// (ω·g) du: one neighbour's share of the stretching term (ω·∇)u (zero in 2D).
    fn stretch_term<const D: usize>(&self, du: &Vect<D>, g: &Vect<D>) -> Self;
}

impl Omega for Real {
    const STRETCHES: bool = false;
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn norm(&self) -> Real {
        self.abs()
    }
    /// The out-of-plane component of a × b for (x, z) vectors: x × z points along −y, and this
    /// scalar is its component along the axis that makes (x, z, ω) right-handed, so that
    /// ω = ∂u_z/∂x − ∂u_x/∂z is counter-clockwise positive.
    #[inline(always)]
    fn cross_of<const D: usize>(a: &Vect<D>, b: &Vect<D>) -> Self {
        a[0] * b[1] - a[1] * b[0]
    }
    /// ω ê × (r_x, r_z) = ω (−r_z, r_x).
    #[inline(always)]
    fn cross_r<const D: usize>(&self, r: &Vect<D>) -> Vect<D> {
        let mut o = Vect::<D>::zeros();
        o[0] = -self * r[1];
        o[1] = self * r[0];
        o
    }
    #[inline(always)]
    fn stretch_term<const D: usize>(&self, _du: &Vect<D>, _g: &Vect<D>) -> Self {
        0.0
    }
}

#[inline(always)]
fn v3<const D: usize>(a: &Vect<D>) -> Vector3<Real> {
    Vector3::new(a[0], a[1], a[2])
}

impl Omega for Vector3<Real> {
    const STRETCHES: bool = true;
    #[inline(always)]
    fn zero() -> Self {
        Vector3::zeros()
    }
    #[inline(always)]
    fn norm(&self) -> Real {
        self.norm()
    }
    #[inline(always)]
    fn cross_of<const D: usize>(a: &Vect<D>, b: &Vect<D>) -> Self {
        v3(a).cross(&v3(b))
    }
    #[inline(always)]
    fn cross_r<const D: usize>(&self, r: &Vect<D>) -> Vect<D> {
        let c = self.cross(&v3(r));
        Vect::<D>::from_fn(|k, _| c[k])
    }
    #[inline(always)]
    fn stretch_term<const D: usize>(&self, du: &Vect<D>, g: &Vect<D>) -> Self {
        v3(du) * self.dot(&v3(g))
    }
}
