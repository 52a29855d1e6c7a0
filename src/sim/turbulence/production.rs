//! Vorticity production (Shao et al., Sec. IV-A, eq. 10).
//!
//! - BLFP: a fluid particle within d_T = h of a solid (body) particle (the paper's choice d_T = h,
//!   so the fluid neighbours of the solid particles form the boundary layer).
//! - n_i: outward unit normal of solid particle i from the gradient of the fluid's smoothed colour
//!   field at it (the interface normal of the paper's ref. [37]), n_i = ∇C_i/|∇C_i|,
//!   C(x) = Σ_j (m_j/ρ_j) W(x − x_j). The solid's own colour field would not do: bodies are
//!   sampled as a shell two layers deep, and at the inner layer its gradient points inwards.
//! - u_diff_i = Σ_j (u_i − u_j) W_ij / Σ_j W_ij over i's fluid neighbours; i is a separation point
//!   (SP) when u_diff_i·n_i < 0 (the fluid next to it moves away from the surface).
//!   Deviation: the comparison is made against a noise floor, u_diff_i·n_i < −ε U_ref, U_ref the
//!   RMS of |u_diff| over the wetted body particles and ε = `separation_threshold`. PCISPH
//!   particle velocities at a stagnation face jitter by about 10% of the stream (measured on the
//!   1 m/s square: fluid next to the front face moving upstream at 0.05-0.1 m/s from step to
//!   step), and with ε = 0 that jitter alone makes front-face SPs. For the same reason u_diff is
//!   smoothed in time, an exponential average over τ = h/U_ref (the time the flow takes to cross
//!   one support radius). ε = 0 is the paper's sign test, on the smoothed u_diff. Measured on
//!   the 1 m/s square and cube after 3 body lengths (scenes without XSPH), wake_fraction
//!   0.866 / 0.935 at ε = 0.2, 0.880 / 0.983 at ε = 0.5 (the default), 0.926 / 1.000 at ε = 0.7;
//!   with the cube_flow scenes' XSPH 0.1 and ε = 0.5, 0.888 / 0.987.
//! - A BLFP j next to an SP i with x_ji·u_ji > 0 is shed: ω_j = γ (u_ji_tan × n_i) (eq. 10),
//!   u_ji_tan the part of u_j − u_i tangent to the surface. With several such SPs, the W-weighted
//!   mean. Assigned, not accumulated; the shedding resets the particle's lifetime.
//!
//! The fluid velocity used here is the PCISPH velocity U (the production precedes the Biot–Savart
//! stage in the step). Every pass gathers per particle (fluid j reads its solid neighbours, solid
//! i its fluid neighbours), so there are no write races.

use super::{Omega, StepContext};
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

/// Outward normals of the body particles: the gradient of the fluid's smoothed colour field
/// C(x) = Σ_j (m_j/ρ_j) W(x − x_j) at each body particle, n_i = ∇C_i/|∇C_i| (it points from the
/// solid into the fluid); zero where no fluid is within h.
pub fn solid_normals<const D: usize>(ctx: &StepContext<D>, out: &mut Vec<Vect<D>>) {
    let from = ctx.first_body;
    let walls = ctx.walls;
    out.resize(walls.len() - from, Vect::zeros());
    let (k, dom) = (ctx.kernel, ctx.domain);
    out.par_iter_mut().enumerate().for_each(|(i, n)| {
        let xi = &walls.x[from + i];
        let mut g = Vect::<D>::zeros();
        for &j in ctx.bf.of(from + i) {
            let j = j as usize;
            let d = dom.delta(xi, &ctx.x[j]);
            g += k.grad(&d, d.norm()) * (ctx.mass / ctx.density[j]);
        }
        let l = g.norm();
        // ∇W(x_i − x_j) points from i towards j: the sum points into the fluid.
        *n = if l > 0.0 { g / l } else { Vect::zeros() };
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
    out.par_iter_mut().enumerate().for_each(|(i, sp)| {
        let n = &normals[i];
        *sp = *n != Vect::<D>::zeros()
            && !ctx.bf.of(from + i).is_empty()
            && u_diff[i].dot(n) < -floor;
    });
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
