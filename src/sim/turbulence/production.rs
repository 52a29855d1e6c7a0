//! Vorticity production (Shao et al., Sec. IV-A, eq. 10).
//!
//! - BLFP: a fluid particle within d_T = h of a solid (body) particle (the paper's choice d_T = h,
//!   so the fluid neighbours of the solid particles form the boundary layer).
//! - n_i: outward unit normal of solid particle i from the gradient of the solid's colour field,
//!   n_i = −∇C_i/|∇C_i|, C(x) = Σ_b V_b W(x − x_b) over body particles. The paper takes the
//!   colour-field gradient of [37] without saying over which particles; the solid's own field
//!   depends on its geometry only, not on how the fluid happens to be arranged around it.
//! - u_diff_i = Σ_j (u_i − u_j) W_ij / Σ_j W_ij over i's fluid neighbours; i is a separation point
//!   (SP) when u_diff_i·n_i < 0 (the fluid next to it moves away from the surface).
//! - A BLFP j next to an SP i with x_ji·u_ji > 0 is shed: ω_j = γ (u_ji_tan × n_i) (eq. 10),
//!   u_ji_tan the part of u_j − u_i tangent to the surface. With several such SPs, the W-weighted
//!   mean. Assigned, not accumulated; the shedding resets the particle's lifetime.
//!
//! The fluid velocity used here is the PCISPH velocity U (the production precedes the Biot–Savart
//! stage in the step). Every pass gathers per particle (fluid j reads its solid neighbours, solid
//! i its fluid neighbours), so there are no write races.

use super::{Omega, StepContext};
use crate::sim::{Real, Vect};
use rayon::prelude::*;

/// Marks the fluid particles that have a body particle within h.
pub fn near_solid<const D: usize>(ctx: &StepContext<D>, out: &mut [bool]) {
    let first = ctx.first_body as u32;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(j, o)| *o = ctx.fb.of(j).iter().any(|&b| b >= first));
}

/// Outward normals of the body particles from their colour-field gradient.
pub fn solid_normals<const D: usize>(
    ctx: &StepContext<D>,
    bb: &mut crate::sim::neighbours::NeighbourLists,
    out: &mut Vec<Vect<D>>,
) {
    let from = ctx.first_body;
    let walls = ctx.walls;
    let nb = walls.len() - from;
    out.resize(nb, Vect::zeros());
    if nb == 0 {
        return;
    }
    bb.build(&walls.x[from..], ctx.wall_grid, ctx.domain, ctx.h);
    let (k, dom) = (ctx.kernel, ctx.domain);
    out.par_iter_mut().enumerate().for_each(|(i, n)| {
        let xi = &walls.x[from + i];
        let mut g = Vect::<D>::zeros();
        for &b in bb.of(i) {
            let b = b as usize;
            if b < from || b == from + i {
                continue;
            }
            let d = dom.delta(xi, &walls.x[b]);
            // Ψ_b = ρ0 V_b: a constant factor does not change the direction.
            g += k.grad(&d, d.norm()) * walls.psi[b];
        }
        let l = g.norm();
        *n = if l > 0.0 { -g / l } else { Vect::zeros() };
    });
}

/// SP flags of the body particles: u_diff_i·n_i < 0.
pub fn separation_points<const D: usize>(
    ctx: &StepContext<D>,
    normals: &[Vect<D>],
    out: &mut Vec<bool>,
) {
    let from = ctx.first_body;
    out.resize(normals.len(), false);
    let (k, dom, walls) = (ctx.kernel, ctx.domain, ctx.walls);
    out.par_iter_mut().enumerate().for_each(|(i, sp)| {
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
        *sp = sw > 0.0 && normals[i] != Vect::<D>::zeros() && sum.dot(&normals[i]) / sw < 0.0;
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
