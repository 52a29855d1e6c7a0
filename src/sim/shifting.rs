//! Particle shifting (Lind, Xu, Stansby & Rogers 2012), optional per scene (`fluid.shifting`,
//! the coefficient C; 0 = off, at no cost): each fluid particle moves down the gradient of the
//! particle concentration, δr_i = −C h² ∇C_i with ∇C_i = Σ_j V_j ∇W_ij over fluid (V = m/ρ0)
//! and walls (V = Ψ_b/ρ0), so that particles do not cluster along streamlines and the pressure
//! does not answer that disorder.
//!
//! Why inside the pressure solve: applied after the update, a shift compresses the fluid behind
//! the solve's back (the settled tanks ended above η). The shifts are computed at the step's
//! positions and enter the solve's predicted positions, as the gradient correction's relaxation
//! does, so the solve corrects the compression they make in the step that makes it.
//!
//! Near a free surface ∇C points into the fluid and −∇C would spread the surface: where the
//! concentration (ρ_i/ρ0 from the density sum, walls included) is below `SURFACE`, a particle is
//! not shifted.
//!
//! C is bounded (`MAX_COEFFICIENT`): with V = m/ρ0, C_i is ρ_i/ρ0, so a shift is an explicit
//! diffusion of the density with coefficient C h² a step, stable only while C h² times the
//! largest eigenvalue of the particle Laplacian (about π²/r0², with h = 2 r0) stays below about
//! 2, and less where the pressure solve pushes the same way. Measured: the Taylor–Green vortex
//! (50 particles per L, η 0.1%) runs at 0.04 and trips the guard within 40 steps at 0.05;
//! `towed_body3d`'s plate in 2D, started at 2 m/s, runs at 0.025 and trips at step 5 at 0.03.

use super::neighbourhood::Neighbourhood;
use super::{Real, Vect};
use rayon::prelude::*;

/// The largest coefficient a scene may set (see the module's note on stability).
pub const MAX_COEFFICIENT: Real = 0.025;
/// Below this concentration a particle is at the free surface and not shifted.
const SURFACE: Real = 0.95;
/// The largest shift in one step, in r0.
const MAX_SHIFT: Real = 0.1;

/// The step's shift of every fluid particle into `out`, from the step's positions `x`,
/// densities `density` and cached kernel gradients (`nb` without a correction).
pub fn shifts<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    density: &[Real],
    (mass, rho0, r0): (Real, Real, Real),
    c: Real,
    out: &mut Vec<Vect<D>>,
) {
    out.resize(x.len(), Vect::zeros());
    let h = nb.kernel.h();
    let (v_f, step, max) = (mass / rho0, c * h * h, MAX_SHIFT * r0);
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, s)| {
            *s = Vect::zeros();
            let conc = density[i] / rho0;
            if conc < SURFACE {
                return;
            }
            let xi = &x[i];
            let mut g = Vect::<D>::zeros();
            for (&j, &f) in nb.ff.of(i).iter().zip(nb.ff.values_of(nb.ff_grad, i)) {
                g += nb.domain.delta(xi, &x[j as usize]) * (f * v_f);
            }
            for (&w, &f) in nb.fb.of(i).iter().zip(nb.fb.values_of(nb.fb_grad, i)) {
                let w = w as usize;
                g += nb.domain.delta(xi, &nb.walls.x[w]) * (f * nb.walls.psi[w] / rho0);
            }
            let dr = -g * step;
            let l = dr.norm();
            *s = if l > max { dr * (max / l) } else { dr };
        });
}
