//! Fluid particle state as flat arrays, one per field, and the summation density (Solenthaler &
//! Pajarola 2008, the paper's eq. 4 with its typo fixed, plus the wall term of Akinci et al. 2012):
//! ρ_i = m Σ_j W_ij + Σ_b Ψ_b W_ib.

use super::boundary::{Boundary, WallPressureTerms};
use super::neighbours::{NeighbourLists, PairValues};
use super::pressure::gradient_correction::Mat;
use super::{domain::Domain, kernel::CubicSpline, Real, Vect};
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
        apply(&mut self.accel, perm);
        apply(&mut self.pressure_accel, perm);
        apply(&mut self.id, perm);
    }
}

/// The neighbourhood of the fluid for one step: kernel, domain, lists and walls.
pub struct Neighbourhood<'a, const D: usize> {
    pub kernel: &'a CubicSpline<D>,
    pub domain: &'a Domain<D>,
    /// Fluid → fluid lists (self included).
    pub ff: &'a NeighbourLists,
    /// Fluid → boundary lists.
    pub fb: &'a NeighbourLists,
    /// Boundary → fluid lists (the transpose of `fb`).
    pub bf: &'a NeighbourLists,
    /// The kernel gradients' factors W'(r)/r at the step's positions, laid out like `ff` and
    /// `fb`: ∇W_ij = (x_i − x_j)·F_ij (see `NeighbourLists::kernel_factors`).
    pub ff_grad: &'a PairValues<Real>,
    pub fb_grad: &'a PairValues<Real>,
    /// W(r_ij) per fluid pair, laid out like `ff`, where the step stored them (XSPH on);
    /// empty otherwise.
    pub ff_w: &'a PairValues<Real>,
    pub walls: &'a Boundary<D>,
    /// The wall pressure's weights at the step's positions.
    pub wall_p: &'a WallPressureTerms,
    /// Per fluid particle, the kernel gradient correction B_i of the pressure force; empty:
    /// eq. 5 as it stands (see `pressure::gradient_correction`).
    pub correction: &'a [Mat<D>],
}

/// Summation density at positions `x` (current or predicted) into `out`, against the walls
/// at `wall_x` (`nb.walls.x` now, their predicted positions with predicted fluid positions).
pub fn compute_density<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    wall_x: &[Vect<D>],
    mass: Real,
    out: &mut [Real],
) {
    let k = nb.kernel;
    // Distances are gathered into a batch first (the gathers stay scalar), then the kernel is
    // summed over the batch in a loop that vectorises (`CubicSpline::sum_w`).
    const B: usize = 64;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, rho)| {
            let xi = &x[i];
            let mut r2 = [0.0 as Real; B];
            let mut psi = [0.0 as Real; B];
            let mut sw = 0.0;
            for js in nb.ff.of(i).chunks(B) {
                for (r, &j) in r2.iter_mut().zip(js) {
                    *r = nb.domain.delta(xi, &x[j as usize]).norm_squared();
                }
                sw += k.sum_w(&r2[..js.len()], None);
            }
            let mut sb = 0.0;
            for bs in nb.fb.of(i).chunks(B) {
                for ((r, c), &b) in r2.iter_mut().zip(psi.iter_mut()).zip(bs) {
                    let b = b as usize;
                    *r = nb.domain.delta(xi, &wall_x[b]).norm_squared();
                    *c = nb.walls.psi[b];
                }
                sb += k.sum_w(&r2[..bs.len()], Some(&psi[..bs.len()]));
            }
            *rho = mass * sw + sb;
        });
}
