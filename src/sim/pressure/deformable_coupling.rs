//! Deformable (shape-matched) bodies inside the pressure solve: each PCISPH iteration moves their
//! free particles' predicted positions with the iteration's pressure, as it moves the fluid's own.

use super::super::neighbourhood::Neighbourhood;
use super::super::{Real, Vect};
use super::pressure_sum;

/// A boundary particle that PCISPH moves with its pressure: a shape-matched particle, whose
/// motion over the step is its own (eq. 9) plus Δt² f/m with f the fluid's pressure force on it.
#[derive(Clone, Copy, Debug)]
pub struct Movable<const D: usize> {
    /// Index in the boundary arrays.
    pub index: u32,
    /// 1/m in the simulation's units (2D: per unit depth), 1/kg.
    pub inv_mass: Real,
    /// Where the particle ends the step without the pressure force.
    pub base: Vect<D>,
}

/// Predicted positions of the movable boundary particles under the pressure `p`: base + Δt²
/// f/m, f = Σ_i m Ψ_b (p_i + p_b) ∇W_ib / ρ0², the reaction of eq. 5's wall term (the pressure
/// part of `boundary::reaction_forces`).
pub fn move_with_pressure<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    p: &[Real],
    p_wall: &[Real],
    (mass, rho0, dt): (Real, Real, Real),
    movable: &[Movable<D>],
    walls_pred: &mut [Vect<D>],
) {
    let (walls, c) = (nb.walls, mass / (rho0 * rho0) * dt * dt);
    for mv in movable {
        let b = mv.index as usize;
        let f = pressure_sum(nb, x, p, p_wall, b);
        walls_pred[b] = mv.base + f * (c * walls.psi[b] * mv.inv_mass);
    }
}
