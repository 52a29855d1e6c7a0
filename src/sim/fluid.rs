//! Fluid particle state as flat arrays, one per field.

use super::{Real, Vect};
use rayon::prelude::*;

#[derive(Clone, Debug, Default)]
pub struct Fluid<const D: usize> {
    /// Positions, m.
    pub x: Vec<Vect<D>>,
    /// Velocities (the PCISPH field U), m/s.
    pub v: Vec<Vect<D>>,
    /// Density at the start of the step, kg/m^D.
    pub density: Vec<Real>,
    /// Pressure from the last solve, Pa (2D: N/m).
    pub pressure: Vec<Real>,
    /// DFSPH: the divergence solve's part of `pressure`, Pa, kept for its warm start; empty for
    /// the other methods.
    pub divergence_pressure: Vec<Real>,
    /// Non-pressure acceleration (gravity, viscosity, XSPH), m/s².
    pub accel: Vec<Vect<D>>,
    /// Pressure acceleration, m/s².
    pub pressure_accel: Vec<Vect<D>>,
    /// Stable particle identity (index at creation), kept through reordering.
    pub id: Vec<u32>,
    /// Mass of every particle, kg (2D: kg/m).
    pub mass: Real,
    /// ρ0, kg/m^D.
    pub rest_density: Real,
}

impl<const D: usize> Fluid<D> {
    pub fn new(x: Vec<Vect<D>>, mass: Real, rest_density: Real) -> Self {
        let n = x.len();
        Self {
            v: vec![Vect::zeros(); n],
            density: vec![rest_density; n],
            pressure: vec![0.0; n],
            divergence_pressure: Vec::new(),
            accel: vec![Vect::zeros(); n],
            pressure_accel: vec![Vect::zeros(); n],
            id: (0..n as u32).collect(),
            x,
            mass,
            rest_density,
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Reorders every field: new index k holds the particle that was at perm[k].
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy + Send + Sync>(v: &mut Vec<T>, perm: &[u32]) {
            let out: Vec<T> = perm.par_iter().map(|&i| v[i as usize]).collect();
            *v = out;
        }
        apply(&mut self.x, perm);
        apply(&mut self.v, perm);
        apply(&mut self.density, perm);
        apply(&mut self.pressure, perm);
        if !self.divergence_pressure.is_empty() {
            apply(&mut self.divergence_pressure, perm);
        }
        apply(&mut self.accel, perm);
        apply(&mut self.pressure_accel, perm);
        apply(&mut self.id, perm);
    }
}
