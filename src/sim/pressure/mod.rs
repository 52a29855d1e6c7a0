//! Pressure solvers: PCISPH (Solenthaler & Pajarola 2009, the paper's choice), DFSPH (Bender &
//! Koschier 2015, 2017) and WCSPH (Becker & Teschner 2007, the baseline of the stability study),
//! sharing the pressure force.

pub mod coupled_solids;
pub mod deformable_coupling;
pub mod dfsph;
pub mod gradient_correction;
pub mod pcisph;
pub mod rigid_coupling;
pub mod solver;
pub mod wcsph;

use super::fluid::Fluid;
use super::neighbourhood::Neighbourhood;
use super::{Real, Vect};
use rayon::prelude::*;

/// Which pressure solver a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Pcisph,
    Dfsph,
    Wcsph,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Pcisph => "pcisph",
            Method::Dfsph => "dfsph",
            Method::Wcsph => "wcsph",
        }
    }
}

/// Symmetric pressure acceleration at the step's positions (their kernel gradients are cached in
/// `nb`):
/// a_i = −Σ_j m (p_i + p_j)/ρ0² ∇W_ij − Σ_b Ψ_b (p_i + p_b)/ρ0² ∇W_ib.
///
/// This is the paper's eq. 5 with ρ_i ≈ ρ_j ≈ ρ0 (as SPlisHSPlasH evaluates it) and without its
/// factor ½: eq. 5 as printed gives −∇p/(2ρ), so its p would be twice the thermodynamic pressure
/// (and its PCISPH δ twice ours). We keep p physical so that pressures and wall forces read
/// directly: this is Solenthaler's p/ρ² form.
///
/// Walls enter the same symmetric form with Akinci's volumes Ψ_b and a wall pressure p_b
/// extrapolated from the fluid (Adami, Hu & Adams 2012; see `boundary::wall_pressure`).
/// Akinci's own term, −Ψ_b p_i/ρ0² ∇W, makes a wall resist half as hard as fluid at the same
/// pressure: measured +58% pressure in the bottom layer of a settled tank and a dam-break column
/// draining 15–20% slow. Mirroring p_b = p_i into both halves fixes those but ties each
/// particle to its own pressure twice over, and a settled tank shook itself apart at Δt = 2 ms.
///
/// With `nb.correction` (scene `solver.gradient_correction`) the fluid pair term is RKGC's
/// (p_i B_j + p_j B_i) ∇W_ij instead (see `gradient_correction`); the wall term stays as it is,
/// so that the walls' and bodies' reaction is unchanged.
///
/// `packed` is scratch: positions and pressure side by side in one 16-byte record per particle,
/// so that each pair reads one record and does its arithmetic in one 4-lane vector (measured on
/// the dam break: the pressure solve 8% faster at 24k particles, 4% at 98k; packing the
/// predicted positions of the density pass the same way gained nothing, so it reads them as
/// they are).
#[allow(clippy::too_many_arguments)]
pub fn pressure_accelerations<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    p: &[Real],
    p_wall: &[Real],
    mass: Real,
    rho0: Real,
    packed: &mut Vec<[Real; 4]>,
    out: &mut [Vect<D>],
) {
    let inv_rho02 = 1.0 / (rho0 * rho0);
    let walls = nb.walls;
    packed.resize(x.len(), [0.0; 4]);
    packed
        .par_iter_mut()
        .zip(x.par_iter().zip(p.par_iter()))
        .with_min_len(4096)
        .for_each(|(q, (x, &p))| {
            *q = [0.0; 4];
            q[..D].copy_from_slice(x.as_slice());
            q[3] = p;
        });
    let packed = &packed[..];
    let periodic = nb.domain.any_periodic();
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, ai)| {
            let pi = p[i];
            // Gradients at the step's positions x: their factors cached once per step, the
            // differences rebuilt here (∇W_ii = 0).
            let xi = &x[i];
            let (js, fs) = (nb.ff.of(i), nb.ff.values_of(nb.ff_grad, i));
            let mut a = Vect::<D>::zeros();
            if !nb.correction.is_empty() {
                // RKGC: Σ_j f (p_i B_j + p_j B_i) d = p_i Σ_j f B_j d + B_i Σ_j f p_j d.
                let (mut sb, mut sp) = (Vect::<D>::zeros(), Vect::<D>::zeros());
                for (&j, &f) in js.iter().zip(fs) {
                    let j = j as usize;
                    let d = nb.domain.delta(xi, &x[j]) * f;
                    sb += nb.correction[j] * d;
                    sp += d * p[j];
                }
                a = sb * pi + nb.correction[i] * sp;
            } else if periodic {
                for (&j, &f) in js.iter().zip(fs) {
                    let j = j as usize;
                    a += nb.domain.delta(xi, &x[j]) * (f * (pi + p[j]));
                }
            } else {
                // Lane 3 carries p_i − p_j, unused.
                let qi = packed[i];
                let mut acc = [0.0 as Real; 4];
                for (&j, &f) in js.iter().zip(fs) {
                    let qj = &packed[j as usize];
                    let s = f * (pi + qj[3]);
                    for k in 0..4 {
                        acc[k] += (qi[k] - qj[k]) * s;
                    }
                }
                a = Vect::<D>::from_fn(|k, _| acc[k]);
            }
            let mut ab = Vect::<D>::zeros();
            for (&b, &f) in nb.fb.of(i).iter().zip(nb.fb.values_of(nb.fb_grad, i)) {
                let b = b as usize;
                ab += nb.domain.delta(xi, &walls.x[b]) * (f * walls.psi[b] * (pi + p_wall[b]));
            }
            *ai = -(a * mass + ab) * inv_rho02;
        });
}

/// The fluid's pressure as it stands, extrapolated to the walls (`p_wall`) and turned into its
/// acceleration (`fluid.pressure_accel`).
pub fn apply_pressure<const D: usize>(
    nb: &Neighbourhood<D>,
    fluid: &mut Fluid<D>,
    p_wall: &mut [Real],
    packed: &mut Vec<[Real; 4]>,
) {
    wall_pressure(nb, &fluid.pressure, p_wall);
    let (mass, rho0) = (fluid.mass, fluid.rest_density);
    let (x, p, out) = (&fluid.x, &fluid.pressure, &mut fluid.pressure_accel);
    pressure_accelerations(nb, x, p, p_wall, mass, rho0, packed, out);
}

/// Wall pressure from the fluid pressure `p` (see `boundary::WallPressureTerms`).
pub fn wall_pressure<const D: usize>(nb: &Neighbourhood<D>, p: &[Real], out: &mut [Real]) {
    nb.wall_p.extrapolate(nb.bf, p, out);
}

/// Σ_i (p_i + p_b) ∇W_ib over boundary particle b's fluid neighbours: its pressure force is
/// m Ψ_b / ρ0² times this.
pub fn pressure_sum<const D: usize>(
    nb: &Neighbourhood<D>,
    x: &[Vect<D>],
    p: &[Real],
    p_wall: &[Real],
    b: usize,
) -> Vect<D> {
    let xb = &nb.walls.x[b];
    let mut f = Vect::<D>::zeros();
    for &i in nb.bf.of(b) {
        let i = i as usize;
        let d = nb.domain.delta(&x[i], xb);
        f += nb.kernel.grad(&d, d.norm()) * (p[i] + p_wall[b]);
    }
    f
}
