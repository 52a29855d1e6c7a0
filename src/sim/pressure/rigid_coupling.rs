//! Dynamic rigid bodies inside the pressure solve: each PCISPH iteration moves a body's predicted
//! particles with the body's velocity at the end of the step under the iteration's pressure, so
//! the fluid and the body agree on where the body goes before the step is taken.
//!
//! Why: coupled explicitly (the fluid predicted against the body moving at its start-of-step
//! velocity, the body then pushed by the resulting pressure), a body lighter than the water it
//! must push aside (its added mass) overshoots every step, and the next step's pressure pushes it
//! back harder: the partitioned added-mass instability. Measured on the floating block of Qiu et
//! al. 2017 (800 kg/m³, added mass about twice its own) released in deep water: its fluid force
//! alternated by about ±100 N/m from step to step about a mean of 9.2 N/m. With the body one
//! more unknown of the pressure iteration (as Gissler et al. 2019 do for strong fluid–rigid
//! coupling) the same run's force stays within 6–12 N/m, without changing the body's mass.

use super::super::axes::{from_sim, to_sim};
use super::super::neighbourhood::Neighbourhood;
use super::super::{reduce, Real, Vect};
use super::pressure_sum;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::ops::Range;

/// A dynamic rigid body as PCISPH sees it: its particles, its inverse inertia and how it would
/// move over the step without the fluid's pressure.
#[derive(Clone, Debug)]
pub struct RigidMover<const D: usize> {
    /// The body's particles in the boundary arrays.
    pub range: Range<usize>,
    /// Offset of each particle from the centre of mass at the step's start, m.
    pub offset: Vec<Vector3<f64>>,
    /// 1/m and the inverse inertia in the world frame, per unit depth in 2D (1/kg, 1/(kg m²)).
    pub inv_mass: f64,
    pub inv_inertia: Matrix3<f64>,
    /// Velocity and angular velocity at the end of the step without the fluid's pressure
    /// (gravity and the applied wrench only).
    pub base_velocity: Vector3<f64>,
    pub base_angular_velocity: Vector3<f64>,
}

/// Pressure force and torque about the centre of mass on one body (per unit depth in 2D): the
/// pressure part of `boundary::reaction_forces`, f_b = m Ψ_b Σ_i (p_i + p_b)/ρ0² ∇W_ib, summed in
/// fixed chunks (bit-identical for any thread count).
fn pressure_wrench<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    (p, p_wall): (&[Real], &[Real]),
    mass_over_rho02: Real,
    mover: &RigidMover<D>,
) -> (Vector3<f64>, Vector3<f64>) {
    let walls = nb.walls;
    let start = mover.range.start;
    let parts: Vec<[Vector3<f64>; 2]> = mover
        .offset
        .par_chunks(reduce::CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut s = [Vector3::zeros(); 2];
            for (j, r) in chunk.iter().enumerate() {
                let b = start + c * reduce::CHUNK + j;
                let fb = pressure_sum(nb, x, p, p_wall, b);
                let fb = from_sim::<D>(&(fb * (mass_over_rho02 * walls.psi[b])));
                s[0] += fb;
                s[1] += r.cross(&fb);
            }
            s
        })
        .collect();
    parts
        .iter()
        .fold((Vector3::zeros(), Vector3::zeros()), |(f, t), s| {
            (f + s[0], t + s[1])
        })
}

/// Sets the predicted end-of-step positions of every mover's particles: under the pressure
/// (`p`, `p_wall`) when given, else with the base motion alone.
pub fn move_rigid_with_pressure<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    pressure: Option<(&[Real], &[Real])>,
    (mass, rho0, dt): (Real, Real, Real),
    movers: &[RigidMover<D>],
    walls_pred: &mut [Vect<D>],
) {
    let c = mass / (rho0 * rho0);
    for m in movers {
        let (f, t) = match pressure {
            Some(p) => pressure_wrench(nb, x, p, c, m),
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        let dtf = dt as f64;
        let v = m.base_velocity + f * (dtf * m.inv_mass);
        let w = m.base_angular_velocity + m.inv_inertia * t * dtf;
        let walls = nb.walls;
        walls_pred[m.range.clone()]
            .par_iter_mut()
            .zip(m.offset.par_iter())
            .enumerate()
            .for_each(|(j, (y, r))| {
                let u = v + w.cross(r);
                *y = walls.x[m.range.start + j] + to_sim::<D>(&u) * dt;
            });
    }
}
