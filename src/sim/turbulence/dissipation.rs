//! Artificial vorticity dissipation (Shao et al., Sec. IV-D):
//!
//!   ω(t+Δt) = ω(t) · exp(−β ∫_t^{t+Δt} φ(t') dt'),  φ(t) = t,
//!
//! so the factor over one step is exp(−β((t+Δt)² − t²)/2), t the particle's lifetime: the time
//! since its last production event, or since the start of the run if it never had one
//! (diffusion does not reset it). β in 1/s². Every particle ages by Δt each step, whether the
//! dissipation is on (β > 0) or not.

use super::omega::Omega;
use crate::sim::Real;
use rayon::prelude::*;

/// The factor one step of length `dt` applies at lifetime `t`.
#[inline(always)]
pub fn factor(beta: Real, t: Real, dt: Real) -> Real {
    // (t+Δt)² − t² = Δt (2t + Δt), free of cancellation at large t.
    (-0.5 * beta * dt * (2.0 * t + dt)).exp()
}

/// Damps ω by the step's factor and advances each lifetime by Δt.
pub fn dissipate<W: Omega>(omega: &mut [W], lifetime: &mut [Real], beta: Real, dt: Real) {
    omega
        .par_iter_mut()
        .zip(lifetime.par_iter_mut())
        .with_min_len(2048)
        .for_each(|(w, t)| {
            if beta > 0.0 && *w != W::zero() {
                *w = *w * factor(beta, *t, dt);
            }
            *t += dt;
        });
}
