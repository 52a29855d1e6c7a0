//! Fluctuating velocity from the vorticity (Shao et al., Sec. IV-B, eq. 13): the SPH-like
//! summation of the Biot–Savart law,
//!
//!   u^v_i = Σ_j (m_j/ρ_j) (ω_j × r_ij) W_G(|r_ij|, h),  r_ij = x_i − x_j,
//!
//! over the vortex particles j within the cut-off radius, W_G the isotropic Gaussian of width h
//! (`kernel::Gaussian`). As in the paper the cut-off defaults to h, which lets the sum reuse the
//! fluid–fluid neighbour lists; a cut-off above h is rejected by the scene (it would need a
//! coarser search). The self term vanishes (r_ii = 0). Gathered per particle: no write races.

use super::kind::Kind;
use super::omega::Omega;
use crate::sim::domain::Domain;
use crate::sim::kernel::Gaussian;
use crate::sim::neighbours::NeighbourLists;
use crate::sim::{Real, Vect};
use rayon::prelude::*;

/// Eq. 13 for every particle into `out`. `ff` must list every pair within the cut-off; `kind`
/// marks the vortex particles (`Kind::Vortex`), the only sources.
#[allow(clippy::too_many_arguments)]
pub fn fluctuating_velocity<const D: usize, W: Omega>(
    gaussian: &Gaussian<D>,
    domain: &Domain<D>,
    ff: &NeighbourLists,
    x: &[Vect<D>],
    density: &[Real],
    mass: Real,
    omega: &[W],
    kind: &[u8],
    out: &mut [Vect<D>],
) {
    let vp = Kind::Vortex as u8;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(512)
        .for_each(|(i, u)| {
            let xi = &x[i];
            let mut s = Vect::<D>::zeros();
            for &j in ff.of(i) {
                let j = j as usize;
                if kind[j] != vp {
                    continue;
                }
                let r = domain.delta(xi, &x[j]);
                let wg = gaussian.w_r2(r.norm_squared());
                // eq. 13: (m_j/ρ_j)(ω_j × r_ij) W_G(r_ij, h)
                s += omega[j].cross_r(&r) * (mass / density[j] * wg);
            }
            *u = s;
        });
}
