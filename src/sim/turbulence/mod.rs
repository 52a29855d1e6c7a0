//! Solid-induced turbulence (Shao et al., Sec. IV): vorticity carried by the fluid particles,
//! produced where the boundary layer separates from a body, turned into a fluctuating velocity by
//! a truncated Biot–Savart sum, evolved by stretching and PSE diffusion, and damped by an
//! artificial dissipation. One file per stage, in the order `World::step` runs them (after the
//! coupling, before the position update, the paper's Fig. 2):
//!
//! 1. [`production`]: separation points and shed vorticity (IV-A, eq. 10);
//! 2. [`biot_savart`]: the fluctuating velocity u^v (IV-B, eq. 13);
//! 3. [`evolution`]: stretching (ω·∇)u and PSE diffusion (IV-C, eq. 14-15);
//! 4. [`dissipation`]: ω(t+Δt) = ω(t)·exp(−β∫φ), φ(t) = t (IV-D).
//!
//! **Sign convention.** In 2D (the x–z plane, x right, z up) vorticity is the scalar
//! ω = ∂u_z/∂x − ∂u_x/∂z, counter-clockwise positive; in 3D the vector ∇ × u. The solid normal
//! n points out of the body into the fluid. The physical vorticity of a boundary layer is
//! n × u_tan (a stream along +x above a floor, n = +z, spins clockwise: ω < 0). Eq. 10 as
//! printed, ω = γ (u_tan × n), has the opposite sense for γ > 0, so `gamma` defaults to −1/h,
//! which gives the physical sense; γ = +1/h reproduces the paper as printed.
//!
//! **Velocity.** The particles move with the instantaneous velocity U + u^v, U the PCISPH
//! velocity: x(t+Δt) = x(t) + (U(t+Δt) + u^v(t)) Δt. u^v is recomputed from the vorticity every
//! step and never added into U, so it does not accumulate step after step.
//!
//! **Solids.** Only body particles (URDF links, rigid or deformable, fixed or moving) produce
//! vorticity and make a particle a BLFP; the tank's walls are the edge of the simulated region,
//! not immersed objects, and produce none (the paper's scenes have no walls next to the flow).
//!
//! **Periodic seams.** A particle that wraps across a periodic seam has its ω, lifetime and kind
//! reset, so a wake in a periodic stream does not come round again upstream of the body.

pub mod biot_savart;
pub mod context;
pub mod dissipation;
pub mod evolution;
pub mod kind;
pub mod omega;
pub mod production;

pub use context::StepContext;
pub use kind::Kind;
pub use omega::Omega;

use super::kernel::Gaussian;
use super::stats::StepStats;
use super::{Real, Vect};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::time::Instant;

/// Parameters of the turbulence stages (typed and validated by `scene`).
#[derive(Clone, Debug)]
pub struct TurbulenceParams {
    /// γ of eq. 10, 1/m. Scene default −1/h (the physical sense, see the module doc).
    pub gamma: Real,
    /// ε of the separation test u_diff·n < −ε U_ref (dimensionless; 0: the paper's < 0).
    pub separation_threshold: Real,
    /// A fluid particle with |ω| above this (1/s) and no solid neighbour is a vortex particle.
    pub vp_threshold: Real,
    /// Cut-off radius of the Biot–Savart sum (eq. 13), m; at most h (the neighbour lists' reach).
    pub bs_cutoff: Real,
    /// Kinematic viscosity of PSE diffusion (eq. 15), m²/s. Scene default μ/ρ0.
    pub diffusion_nu: Real,
    /// β of the artificial dissipation, 1/s². Default 0.04 (the paper's Table I).
    pub beta: Real,
    /// Stage switches, for ablations.
    pub production: bool,
    pub biot_savart: bool,
    pub stretching: bool,
    pub diffusion: bool,
    pub dissipation: bool,
}

/// Per-particle vorticity: scalar in 2D, vector in 3D.
#[derive(Clone, Debug)]
pub enum Vorticity {
    Scalar(Vec<Real>),
    Vector(Vec<Vector3<Real>>),
}

impl Vorticity {
    fn zeros<const D: usize>(n: usize) -> Self {
        if D == 2 {
            Vorticity::Scalar(vec![0.0; n])
        } else {
            Vorticity::Vector(vec![Vector3::zeros(); n])
        }
    }

    fn norm(&self, i: usize) -> Real {
        match self {
            Vorticity::Scalar(w) => w[i].abs(),
            Vorticity::Vector(w) => w[i].norm(),
        }
    }
}

/// Applies `$body` with `$w` bound to the typed slice inside a `Vorticity`.
macro_rules! with_omega {
    ($v:expr, $w:ident => $body:expr) => {
        match $v {
            Vorticity::Scalar($w) => $body,
            Vorticity::Vector($w) => $body,
        }
    };
}

/// Turbulence state of the fluid particles (structure of arrays, indexed like `Fluid`) and the
/// per-step work of the production stage on the body particles.
pub struct Turbulence<const D: usize> {
    pub params: TurbulenceParams,
    omega: Vorticity,
    /// Scratch of the evolution stage (ω at the end of the step before swapping).
    omega_next: Vorticity,
    /// Time since the last production event (or since the start), s.
    lifetime: Vec<Real>,
    kind: Vec<u8>,
    /// Fluctuating velocity u^v of eq. 13, m/s.
    uv: Vec<Vect<D>>,
    /// Whether the particle was given vorticity by production this step.
    produced: Vec<bool>,
    /// Whether the particle has a body particle within h (this step's lists).
    near_solid: Vec<bool>,
    /// Set by the position update: the particle wrapped across a periodic seam.
    pub(crate) wrapped: Vec<bool>,
    /// Per body particle (index − first body particle): outward unit normal and SP flag.
    normals: Vec<Vect<D>>,
    separating: Vec<bool>,
    u_diff: Vec<Vect<D>>,
    u_avg: Vec<Vect<D>>,
    gaussian: Gaussian<D>,
}

impl<const D: usize> Turbulence<D> {
    pub fn new(params: TurbulenceParams, n: usize, h: Real) -> Self {
        let gaussian = Gaussian::<D>::new(h, params.bs_cutoff);
        Self {
            params,
            omega: Vorticity::zeros::<D>(n),
            omega_next: Vorticity::zeros::<D>(n),
            lifetime: vec![0.0; n],
            kind: vec![Kind::Fluid as u8; n],
            uv: vec![Vect::zeros(); n],
            produced: vec![false; n],
            near_solid: vec![false; n],
            wrapped: vec![false; n],
            normals: Vec::new(),
            separating: Vec::new(),
            u_diff: Vec::new(),
            u_avg: Vec::new(),
            gaussian,
        }
    }

    pub fn len(&self) -> usize {
        self.lifetime.len()
    }

    pub fn is_empty(&self) -> bool {
        self.lifetime.is_empty()
    }

    /// |ω| of fluid particle i, 1/s.
    pub fn vorticity_magnitude(&self, i: usize) -> Real {
        self.omega.norm(i)
    }

    /// 2D: the scalar ω of particle i (counter-clockwise positive), 1/s; None in 3D.
    pub fn vorticity_scalar(&self, i: usize) -> Option<Real> {
        match &self.omega {
            Vorticity::Scalar(w) => Some(w[i]),
            Vorticity::Vector(_) => None,
        }
    }

    /// 3D: the vorticity vector of particle i, 1/s; None in 2D.
    pub fn vorticity_vector(&self, i: usize) -> Option<Vector3<Real>> {
        match &self.omega {
            Vorticity::Vector(w) => Some(w[i]),
            Vorticity::Scalar(_) => None,
        }
    }

    /// Sets particle i's vorticity: one component in 2D, three in 3D (for tests and set-ups).
    pub fn set_vorticity(&mut self, i: usize, w: &[Real]) {
        match &mut self.omega {
            Vorticity::Scalar(o) => o[i] = w[0],
            Vorticity::Vector(o) => o[i] = Vector3::new(w[0], w[1], w[2]),
        }
    }

    /// Time since particle i's last production event (or the start of the run), s.
    pub fn lifetime(&self, i: usize) -> Real {
        self.lifetime[i]
    }

    pub fn set_lifetime(&mut self, i: usize, t: Real) {
        self.lifetime[i] = t;
    }

    /// 0 fluid, 1 boundary-layer (BLFP), 2 vortex particle (see [`Kind`]).
    pub fn kind(&self, i: usize) -> u8 {
        self.kind[i]
    }

    /// u^v of particle i (eq. 13), m/s, from the last step.
    pub fn fluctuating_velocity(&self, i: usize) -> Vect<D> {
        self.uv[i]
    }

    /// Whether production gave particle i vorticity in the last step.
    pub fn produced(&self, i: usize) -> bool {
        self.produced[i]
    }

    /// Outward unit normal of body particle k (k counted from the first body particle), from
    /// the last step; zero when undefined.
    pub fn solid_normal(&self, k: usize) -> Vect<D> {
        self.normals.get(k).copied().unwrap_or_else(Vect::zeros)
    }

    /// The time-smoothed u_diff of body particle k (the SP test's ū_diff), m/s.
    pub fn smoothed_u_diff(&self, k: usize) -> Vect<D> {
        self.u_avg.get(k).copied().unwrap_or_else(Vect::zeros)
    }

    /// Whether body particle k was a separation point in the last step.
    pub fn separation_point(&self, k: usize) -> bool {
        self.separating.get(k).copied().unwrap_or(false)
    }

    /// Number of vortex particles.
    pub fn vortex_count(&self) -> usize {
        self.kind
            .iter()
            .filter(|&&k| k == Kind::Vortex as u8)
            .count()
    }

    /// Reorders with the fluid: new index k holds the particle that was at perm[k].
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy + Send + Sync>(v: &mut Vec<T>, perm: &[u32]) {
            let out: Vec<T> = perm.par_iter().map(|&i| v[i as usize]).collect();
            *v = out;
        }
        with_omega!(&mut self.omega, w => apply(w, perm));
        apply(&mut self.lifetime, perm);
        apply(&mut self.kind, perm);
        apply(&mut self.uv, perm);
        apply(&mut self.produced, perm);
        apply(&mut self.near_solid, perm);
    }

    /// The four stages of one step, with their timings into `st`.
    pub fn step(&mut self, ctx: &StepContext<D>, st: &mut StepStats) {
        let t0 = Instant::now();
        production::near_solid(ctx, &mut self.near_solid);
        self.produced.iter_mut().for_each(|p| *p = false);
        if self.params.production {
            production::solid_normals(ctx, &mut self.normals);
            production::separation_points(
                ctx,
                &self.normals,
                self.params.separation_threshold,
                &mut self.u_diff,
                &mut self.u_avg,
                &mut self.separating,
            );
            let gamma = self.params.gamma;
            let (sep, nrm) = (&self.separating, &self.normals);
            let (lt, pr) = (&mut self.lifetime, &mut self.produced);
            with_omega!(&mut self.omega, w => production::shed(ctx, nrm, sep, gamma, w, lt, pr));
        } else {
            self.separating.iter_mut().for_each(|s| *s = false);
        }
        self.classify();
        st.production_ms = ms(t0);

        let t0 = Instant::now();
        if self.params.biot_savart {
            let (g, k) = (&self.gaussian, &self.kind);
            let uv = &mut self.uv;
            with_omega!(&self.omega, w => biot_savart::fluctuating_velocity(
                g, ctx.domain, ctx.ff, ctx.x, ctx.density, ctx.mass, w, k, uv));
        }
        st.biot_savart_ms = ms(t0);

        let t0 = Instant::now();
        let p = &self.params;
        if p.diffusion || p.stretching {
            let e = evolution::Evolution {
                kernel: ctx.kernel,
                domain: ctx.domain,
                ff: ctx.ff,
                ff_grad: ctx.ff_grad,
                x: ctx.x,
                v: ctx.v,
                uv: &self.uv,
                density: ctx.density,
                mass: ctx.mass,
                nu: if p.diffusion { p.diffusion_nu } else { 0.0 },
                stretching: p.stretching,
                dt: ctx.dt,
                flush: 1e-3 * p.vp_threshold,
            };
            match (&self.omega, &mut self.omega_next) {
                (Vorticity::Scalar(w), Vorticity::Scalar(o)) => e.evolve(w, o),
                (Vorticity::Vector(w), Vorticity::Vector(o)) => e.evolve(w, o),
                _ => unreachable!("vorticity buffers share a dimension"),
            }
            std::mem::swap(&mut self.omega, &mut self.omega_next);
        }
        st.evolution_ms = ms(t0);

        let t0 = Instant::now();
        let beta = if self.params.dissipation {
            self.params.beta
        } else {
            0.0
        };
        let lt = &mut self.lifetime;
        with_omega!(&mut self.omega, w => dissipation::dissipate(w, lt, beta, ctx.dt));
        self.classify();
        st.dissipation_ms = ms(t0);
    }

    /// Kinds from the solid neighbourhood and |ω|.
    fn classify(&mut self) {
        let thr = self.params.vp_threshold;
        let near = &self.near_solid;
        let omega = &self.omega;
        self.kind
            .par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, k)| {
                *k = if near[i] {
                    Kind::BoundaryLayer as u8
                } else if omega.norm(i) > thr {
                    Kind::Vortex as u8
                } else {
                    Kind::Fluid as u8
                };
            });
    }

    /// Resets ω, lifetime and kind of the particles that wrapped across a periodic seam in the
    /// last position update.
    pub(crate) fn reset_wrapped(&mut self) {
        let wr = &self.wrapped;
        with_omega!(&mut self.omega, w => w.par_iter_mut().zip(wr.par_iter()).with_min_len(1024)
            .for_each(|(o, &c)| if c { *o = Omega::zero() }));
        self.lifetime
            .par_iter_mut()
            .zip(self.kind.par_iter_mut())
            .zip(self.uv.par_iter_mut())
            .zip(wr.par_iter())
            .with_min_len(1024)
            .for_each(|(((l, k), u), &c)| {
                if c {
                    *l = 0.0;
                    *k = Kind::Fluid as u8;
                    *u = Vect::zeros();
                }
            });
    }

    /// The fluctuating velocity u^v of eq. 13 per fluid particle, m/s: the instantaneous-velocity
    /// addition for the position update.
    pub fn uv(&self) -> &[Vect<D>] {
        &self.uv
    }
}

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}
