//! Vorticity production (Shao et al., Sec. IV-A, eq. 10).
//!
//! - BLFP: a fluid particle within d_T = h of a solid (body) particle (the paper's choice d_T = h,
//!   so the fluid neighbours of the solid particles form the boundary layer).
//! - n_i: outward unit normal of solid particle i from the gradient of the smoothed colour field
//!   at it (the interface normal of the paper's ref. [37], Müller et al. 2005: colour +½ on fluid
//!   and −½ on solid particles), n_i = ∇C_i/|∇C_i|. With both phases in it the normal stays the
//!   surface's where the fluid beside a face is uneven: the fluid's half alone, measured on the
//!   1 m/s square, tilted top-face normals by up to 70° towards upstream where the separated
//!   region behind the front corners had opened gaps (PCISPH holds no tension). The body's inner
//!   layer is not on the interface and has no normal.
//! - u_diff_i = Σ_j (u_i − u_j) W_ij / Σ_j W_ij over i's fluid neighbours; i is a separation point
//!   (SP) when u_diff_i·n_i < 0 (the fluid next to it moves away from the surface).
//!   Deviation: the comparison is made against a noise floor, u_diff_i·n_i < −ε U_ref, U_ref the
//!   RMS of |u_diff| over the wetted body particles and ε = `separation_threshold`. PCISPH
//!   particle velocities at a stagnation face jitter by about 10% of the stream (measured on the
//!   1 m/s square: fluid next to the front face moving upstream at 0.05-0.1 m/s from step to
//!   step), and with ε = 0 that jitter alone makes front-face SPs. For the same reason u_diff is
//!   smoothed in time, an exponential average over τ = h/U_ref (the time the flow takes to cross
//!   one support radius). ε = 0 is the paper's sign test, on the smoothed u_diff.
//!   Deviation: no SP on a windward surface, one whose normal faces within 60° into the stream it
//!   meets, n_i·u_s < −½|u_s| with u_s the fluid's mean velocity less the particle's own (a body
//!   in a stream, or moving through still water), where that stream is at least half the noise
//!   floor. At a convex corner the colour-field normal bisects the two faces, and fluid rounding a
//!   windward corner, tangent to either face, has a component along it: measured on the 1 m/s
//!   square with a background pressure of 4ρU², the front corners' ū_diff·n reached −0.2 m/s
//!   (the rear corners' −0.37 m/s) and made 9 front-face and 7 ahead-of-centre SP-steps in 150
//!   steps, all at the two corner particles. A boundary layer held
//!   against the windward side by the stagnation pressure does not separate.
//! - A BLFP j next to an SP i with x_ji·u_ji > 0 is shed: ω_j = γ (u_ji_tan × n_i) (eq. 10),
//!   u_ji_tan the part of u_j − u_i tangent to the surface. With several such SPs, the W-weighted
//!   mean. Assigned, not accumulated; the shedding resets the particle's lifetime.
//!
//! The fluid velocity used here is the PCISPH velocity U (the production precedes the Biot–Savart
//! stage in the step). Every pass gathers per particle (fluid j reads its solid neighbours, solid
//! i its fluid neighbours), so there are no write races.

use super::context::StepContext;
use super::omega::Omega;
use crate::sim::{reduce, Real, Vect};
use rayon::prelude::*;

/// Marks the fluid particles that have a body particle within h.
pub fn near_solid<const D: usize>(ctx: &StepContext<D>, out: &mut [bool]) {
    let first = ctx.first_body as u32;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(j, o)| *o = ctx.fb.of(j).iter().any(|&b| b >= first));
}

/// Outward normals of the body particles on the solid–fluid interface, from the gradient of the
/// two-phase colour field of the paper's ref. [37] (Müller et al. 2005), colour +½ for fluid and
/// −½ for solid: ∇C_i = ½ Σ_j V_j ∇W_ij − ½ Σ_k V_k ∇W_ik, j over fluid, k over solid (tank
/// and body) particles, V = m/ρ or Ψ/ρ0; n_i = ∇C_i/|∇C_i| points from the solid into the
/// fluid. Zero (not an interface particle) where no fluid is within h, or where the fluid's half
/// of the gradient points against n_i: the body's inner layer, whose solid neighbours lie
/// outward of it.
pub fn solid_normals<const D: usize>(ctx: &StepContext<D>, out: &mut Vec<Vect<D>>) {
    let from = ctx.first_body;
    let walls = ctx.walls;
    out.resize(walls.len() - from, Vect::zeros());
    let (k, dom) = (ctx.kernel, ctx.domain);
    out.par_iter_mut().enumerate().for_each(|(i, n)| {
        let xi = &walls.x[from + i];
        let mut gf = Vect::<D>::zeros();
        for &j in ctx.bf.of(from + i) {
            let j = j as usize;
            let d = dom.delta(xi, &ctx.x[j]);
            gf += k.grad(&d, d.norm()) * (ctx.mass / ctx.density[j]);
        }
        let mut gs = Vect::<D>::zeros();
        for &b in ctx.bb.of(i) {
            let b = b as usize;
            let d = dom.delta(xi, &walls.x[b]);
            gs += k.grad(&d, d.norm()) * (walls.psi[b] / ctx.rest_density);
        }
        // ∇W(x_i − x_j) points from i towards j: the fluid half points into the fluid, the
        // solid half (with its minus sign) away from the solid.
        let g = (gf - gs) * 0.5;
        let l = g.norm();
        *n = if l > 0.0 && gf.dot(&g) > 0.0 {
            g / l
        } else {
            Vect::zeros()
        };
    });
}

/// SP flags of the body particles: ū_diff_i·n_i < −ε U_ref, with U_ref the RMS of |u_diff| over
/// the body particles that have fluid neighbours, ε = `separation_threshold` (0: the paper's
/// u_diff·n < 0) and ū_diff the exponential time average of u_diff over τ = h/U_ref (kept in
/// `u_avg` between steps). `u_diff` is scratch; both hold one value per body particle.
pub fn separation_points<const D: usize>(
    ctx: &StepContext<D>,
    normals: &[Vect<D>],
    threshold: Real,
    u_diff: &mut Vec<Vect<D>>,
    u_avg: &mut Vec<Vect<D>>,
    out: &mut Vec<bool>,
) {
    let from = ctx.first_body;
    out.resize(normals.len(), false);
    u_diff.resize(normals.len(), Vect::zeros());
    let fresh = u_avg.len() != normals.len();
    u_avg.resize(normals.len(), Vect::zeros());
    let (k, dom, walls) = (ctx.kernel, ctx.domain, ctx.walls);
    u_diff.par_iter_mut().enumerate().for_each(|(i, ud)| {
        let b = from + i;
        let (xi, ui) = (&walls.x[b], &walls.v[b]);
        let mut sum = Vect::<D>::zeros();
        let mut sw = 0.0 as Real;
        for &j in ctx.bf.of(b) {
            let j = j as usize;
            let w = k.w(dom.delta(xi, &ctx.x[j]).norm());
            sum += (ui - ctx.v[j]) * w;
            sw += w;
        }
        *ud = if sw > 0.0 { sum / sw } else { Vect::zeros() };
    });
    let wet = reduce::sum(u_diff, |i, _| f64::from(!ctx.bf.of(from + i).is_empty()));
    let u_ref = (reduce::sum(u_diff, |_, u| u.norm_squared() as f64) / wet.max(1.0)).sqrt() as Real;
    let floor = threshold * u_ref;
    // Smoothed in time over the time the flow takes to cross one support radius, τ = h/U_ref.
    let a = if fresh || u_ref <= 0.0 {
        1.0
    } else {
        (ctx.dt * u_ref / ctx.h).min(1.0)
    };
    u_avg
        .par_iter_mut()
        .zip(u_diff.par_iter())
        .for_each(|(m, u)| *m += (u - *m) * a);
    let u_diff = &*u_avg;
    // The stream each body particle meets: the fluid's mean velocity (its ambient motion) less
    // the particle's own.
    let n_fluid = ctx.v.len().max(1) as f64;
    let ambient =
        Vect::<D>::from_fn(|k, _| (reduce::sum(ctx.v, |_, u| u[k] as f64) / n_fluid) as Real);
    out.par_iter_mut().enumerate().for_each(|(i, sp)| {
        let n = &normals[i];
        *sp = *n != Vect::<D>::zeros()
            && !ctx.bf.of(from + i).is_empty()
            && u_diff[i].dot(n) < -floor
            && !windward(n, &(ambient - walls.v[from + i]), floor);
    });
}

/// Whether a surface with outward normal `n` faces within 60° into the stream `u` it meets
/// (n·u < −½|u|), where there is one (|u| at least half the SP test's noise floor).
fn windward<const D: usize>(n: &Vect<D>, u: &Vect<D>, floor: Real) -> bool {
    let s = u.norm();
    s >= 0.5 * floor && n.dot(u) < -0.5 * s
}

/// Eq. 10 for every shed BLFP: ω_j = W-weighted mean over its separating SPs i (with
/// x_ji·u_ji > 0) of γ (u_ji_tan × n_i). Resets the lifetime and flags the particle.
pub fn shed<const D: usize, W: Omega>(
    ctx: &StepContext<D>,
    normals: &[Vect<D>],
    separating: &[bool],
    gamma: Real,
    omega: &mut [W],
    lifetime: &mut [Real],
    produced: &mut [bool],
) {
    let from = ctx.first_body;
    let (k, dom, walls) = (ctx.kernel, ctx.domain, ctx.walls);
    omega
        .par_iter_mut()
        .zip(lifetime.par_iter_mut())
        .zip(produced.par_iter_mut())
        .enumerate()
        .with_min_len(512)
        .for_each(|(j, ((w, life), pr))| {
            let (xj, uj) = (&ctx.x[j], &ctx.v[j]);
            let mut acc = W::zero();
            let mut sw = 0.0 as Real;
            for &b in ctx.fb.of(j) {
                let b = b as usize;
                if b < from || !separating[b - from] {
                    continue;
                }
                let x_ji = dom.delta(xj, &walls.x[b]);
                let u_ji = uj - walls.v[b];
                if x_ji.dot(&u_ji) <= 0.0 {
                    continue;
                }
                let n = &normals[b - from];
                let u_tan = u_ji - n * u_ji.dot(n);
                let wk = k.w(x_ji.norm());
                // eq. 10: ω_j = γ (u_ji_tan × n_i), weighted by W_ij for the mean.
                acc += W::cross_of(&u_tan, n) * (gamma * wk);
                sw += wk;
            }
            if sw > 0.0 {
                *w = acc * (1.0 / sw);
                *life = 0.0;
                *pr = true;
            }
        });
}
