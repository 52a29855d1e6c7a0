//! Non-pressure accelerations: gravity, viscosity and XSPH, in one pass over the neighbours.
//!
//! Viscosity is the paper's eq. 6, F_i = (μ m_i/ρ_i) Σ_j (m_j/ρ_j)(u_j − u_i)∇²W_ij, with the
//! kernel Laplacian term replaced by the Brookshaw/Morris form
//! (u_j − u_i)∇²W → 2(d+2) (u_ij·x_ij)/(|x_ij|² + 0.01h²) ∇W_ij, which is always dissipative:
//! the cubic spline's exact Laplacian is negative near r = 0 and would accelerate approaching
//! pairs. Walls take part with volume Ψ_b/ρ0 and the wall's velocity (no-slip in the mean).
//! XSPH (Monaghan 1989): a_i += (ε/Δt) Σ_j V_j (u_j − u_i) W_ij over fluid neighbours, applied as
//! an acceleration (as SPlisHSPlasH does) so that it acts inside the pressure prediction. Walls
//! take no part: XSPH against a wall is a friction no viscosity asks for, and it held the dam
//! break's column up at the back wall by 10–20% (measured against Martin & Moyce).

use super::boundary::CouplingTerms;
use super::fluid::Neighbourhood;
use super::{Real, Vect};
use rayon::prelude::*;

/// Coefficients shared by the fluid side and the wall-reaction side.
pub fn coupling_terms<const D: usize>(
    viscosity: Real,
    xsph: Real,
    h: Real,
    dt: Real,
) -> CouplingTerms {
    CouplingTerms {
        visc: 2.0 * (D as Real + 2.0) * viscosity,
        xsph_over_dt: if dt > 0.0 { xsph / dt } else { 0.0 },
        h2_eps: 0.01 * h * h,
    }
}

/// a_i = g + viscous + XSPH, into `out`.
#[allow(clippy::too_many_arguments)]
pub fn non_pressure_accelerations<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    v: &[Vect<D>],
    density: &[Real],
    mass: Real,
    rho0: Real,
    gravity: Vect<D>,
    t: &CouplingTerms,
    out: &mut [Vect<D>],
) {
    let k = nb.kernel;
    let h2 = k.h() * k.h();
    let walls = nb.walls;
    let with_visc = t.visc > 0.0;
    let with_xsph = t.xsph_over_dt > 0.0;
    if !with_visc && !with_xsph {
        out.par_iter_mut().for_each(|a| *a = gravity);
        return;
    }
    const B: usize = 64;
    // Per particle, not per pair: a division in the pair loop cost more than the kernel.
    let vol: Vec<Real> = density.par_iter().map(|&r| mass / r).collect();
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, ai)| {
            let (xi, vi, rho_i) = (&x[i], &v[i], density[i]);
            let mut visc = Vect::<D>::zeros();
            let mut xsph = Vect::<D>::zeros();
            let mut d = [Vect::<D>::zeros(); B];
            let mut r2 = [0.0 as Real; B];
            let mut w = [0.0 as Real; B];
            // In batches: distances and kernel values first (a loop that vectorises), then
            // the velocity terms. The gradients are the step's (`ff_grad`, same positions).
            // The self pair adds exact zeros (u_ii = 0, x_ii = 0).
            let (js_all, grads) = (nb.ff.of(i), nb.ff.values_of(nb.ff_grad, i));
            for (js, gs) in js_all.chunks(B).zip(grads.chunks(B)) {
                let m = js.len();
                for ((dv, r), &j) in d.iter_mut().zip(r2.iter_mut()).zip(js) {
                    *dv = nb.domain.delta(xi, &x[j as usize]);
                    *r = dv.norm_squared();
                }
                if with_xsph {
                    for (wv, &r) in w.iter_mut().zip(&r2[..m]) {
                        *wv = k.w_of_r2(r);
                    }
                }
                for q in 0..m {
                    let j = js[q] as usize;
                    let vj_vol = vol[j];
                    let vij = vi - v[j];
                    if with_visc {
                        visc += d[q] * (gs[q] * vj_vol * vij.dot(&d[q]) / (r2[q] + t.h2_eps));
                    }
                    if with_xsph {
                        xsph -= vij * (vj_vol * w[q]);
                    }
                }
            }
            // Walls enter the viscosity only (XSPH skips them, see above).
            for &b in nb.fb.of(i).iter().filter(|_| with_visc) {
                let b = b as usize;
                let d = nb.domain.delta(xi, &walls.x[b]);
                let r2 = d.norm_squared();
                if r2 >= h2 {
                    continue;
                }
                let r = r2.sqrt();
                let vb_vol = walls.psi[b] / rho0;
                let vib = vi - walls.v[b];
                visc += k.grad(&d, r) * (vb_vol * vib.dot(&d) / (r2 + t.h2_eps));
            }
            *ai = gravity + visc * (t.visc / rho_i) + xsph * t.xsph_over_dt;
        });
}
