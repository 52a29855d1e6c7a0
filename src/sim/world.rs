//! The world and its time step. `step` runs the paper's pipeline (Fig. 2) in order; each stage is
//! a call into the file named for it. Stages a scene does not use cost nothing.

use super::bodies::Bodies;
use super::boundary::{band_weight, reaction_forces, Boundary, WallPressureTerms};
use super::domain::Domain;
use super::drive::FlowDrive;
use super::fluid::Fluid;
use super::grid::{Grid, GridError};
use super::kernel::CubicSpline;
use super::neighbourhood::Neighbourhood;
use super::neighbours::{NeighbourLists, PairValues};
use super::pressure::deformable_coupling::Movable;
use super::pressure::gradient_correction::{correction_matrices, relaxation_shifts};
use super::pressure::pcisph::{lattice_w_sum, Pcisph, PcisphParams, SolveReport};
use super::pressure::rigid_coupling::RigidMover;
use super::pressure::{wcsph, Method};
use super::stats::StepStats;
use super::timestep::{cfl_dt, GuardError};
use super::turbulence::{StepContext, Turbulence, TurbulenceParams};
use super::viscosity::{coupling_terms, non_pressure_accelerations};
use super::{reduce, Mat, Real, Vect};
use rayon::prelude::*;
use std::time::Instant;

/// Everything the physics needs, typed and validated (built by `scene` from a scene file).
#[derive(Clone, Debug)]
pub struct WorldParams<const D: usize> {
    /// Particle spacing r0, m.
    pub spacing: Real,
    /// Support radius h, m.
    pub support: Real,
    /// ρ0, kg/m^D.
    pub rest_density: Real,
    /// Dynamic viscosity μ, Pa·s.
    pub viscosity: Real,
    /// XSPH ε (0 = off).
    pub xsph: Real,
    pub method: Method,
    pub pcisph: PcisphParams,
    /// WCSPH speed of sound, m/s.
    pub speed_of_sound: Real,
    /// Largest (or fixed) Δt, s.
    pub dt_max: Real,
    /// CFL number λ: Δt ≤ λ h / v_max.
    pub cfl: Option<Real>,
    /// Guard: speeds above this stop the run, m/s.
    pub max_speed: Real,
    pub gravity: Vect<D>,
    /// 2D: forces are per unit depth times this, m.
    pub depth_2d: Real,
    /// Velocities are damped at rate `settle_damping` (1/s) while t < `settle_time` (s).
    pub settle_time: f64,
    pub settle_damping: Real,
    /// Compute the force on every boundary particle each step (for walls' and bodies' wrenches).
    pub wall_forces: bool,
    /// Solid-induced turbulence; None: the scene has none, and no pass or buffer exists for it.
    pub turbulence: Option<TurbulenceParams>,
    /// Pressure level added to every fluid particle's pressure, Pa (0 = none). A fluid with no
    /// free surface has no pressure datum; with pressure clamped at 0 its low-pressure regions
    /// (a wake) would open voids instead of pulling. See `pressure`.
    pub background_pressure: Real,
    /// The pressure force with the reverse kernel gradient correction (see
    /// `pressure::gradient_correction`); off: eq. 5 as it stands.
    pub gradient_correction: bool,
    /// A relaxation zone holding a periodic stream at a set velocity; None: no pass.
    pub drive: Option<FlowDrive<D>>,
}

/// Why a world cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error("no fluid particles remain inside the tank")]
    NoFluid,
}

pub struct World<const D: usize> {
    pub params: WorldParams<D>,
    pub kernel: CubicSpline<D>,
    pub domain: Domain<D>,
    pub fluid: Fluid<D>,
    /// Boundary particles: the tank's walls, then each body's particles.
    pub walls: Boundary<D>,
    pub bodies: Bodies,
    /// γ of the boundary volumes (see `band_weight`).
    gamma: Real,
    /// Body particles' boundary neighbours, for their volumes as bodies move.
    body_bb: NeighbourLists,
    fluid_grid: Grid<D>,
    wall_grid: Grid<D>,
    ff: NeighbourLists,
    fb: NeighbourLists,
    bf: NeighbourLists,
    /// Wall pressure of the current solve (kept apart from `walls` so the solver can write it
    /// while reading the walls).
    wall_pressure: Vec<Real>,
    wall_p_terms: WallPressureTerms,
    /// B_i of the corrected pressure force; empty when the scene does not use it.
    grad_correction: Vec<Mat<D>>,
    /// Whether B_i is the full correction (the particle is relaxed).
    grad_full: Vec<bool>,
    /// The step's relaxation shifts (see `pressure::gradient_correction`).
    shifts: Vec<Vect<D>>,
    /// Boundary positions at the end of the step, `x_b + v_b Δt`, where PCISPH's predicted
    /// fluid positions meet the walls (shape-matched particles: `movable`); empty while no body
    /// moves.
    walls_x_pred: Vec<Vect<D>>,
    /// Σ_b Ψ_b W_ib per fluid particle, scratch of the step's density.
    wall_density: Vec<Real>,
    /// Shape-matched particles, which PCISPH moves with its pressure (see
    /// `Bodies::deformable_predictions`).
    movable: Vec<Movable<D>>,
    /// Released dynamic rigid bodies, which PCISPH moves with its pressure (see
    /// `pressure::rigid_coupling`).
    rigid_movers: Vec<RigidMover<D>>,
    /// ∇W of each fluid–fluid and fluid–wall pair at the step's positions.
    ff_grad: PairValues<Real>,
    fb_grad: PairValues<Real>,
    /// W of each fluid–fluid pair, stored only for XSPH without viscosity (whose pass reads
    /// them; see `viscosity::xsph_alone`).
    ff_w: PairValues<Real>,
    /// Scratch of the non-pressure pass.
    np_packed: Vec<[Real; 4]>,
    pcisph: Pcisph<D>,
    time: f64,
    steps: u64,
    last_max_speed: Real,
    /// Fluid particles removed at build time because they lay inside a wall.
    pub removed_at_spawn: usize,
    /// What the set-up warns about (thin parts, open meshes), for the user to see.
    pub warnings: Vec<String>,
    pub last: StepStats,
    /// Solid-induced turbulence state, when the scene has it.
    turbulence: Option<Turbulence<D>>,
    /// Force of the flow drive on the fluid in the last step, per unit depth in 2D.
    drive_force: [f64; D],
    /// The fluid's force on the solids (bodies, and walls when their forces are on) in the last
    /// step, per unit depth in 2D: what the drive gives back.
    solid_force: Vect<D>,
}

/// Steps between Morton reorderings of the fluid arrays.
const REORDER_EVERY: u64 = 25;

impl<const D: usize> World<D> {
    pub fn new(
        params: WorldParams<D>,
        domain: Domain<D>,
        fluid_positions: Vec<Vect<D>>,
        mut walls: Boundary<D>,
        mut bodies: Bodies,
    ) -> Result<Self, WorldError> {
        let kernel = CubicSpline::<D>::new(params.support);
        let h = params.support;
        // Fluid spawned inside a wall (outside the tank's inner faces) is removed.
        let total = fluid_positions.len();
        let inside: Vec<Vect<D>> = fluid_positions
            .into_iter()
            .filter(|p| {
                (0..D).all(|k| domain.periodic[k] || (p[k] > domain.lo[k] && p[k] < domain.hi[k]))
            })
            .map(|mut p| {
                domain.wrap(&mut p);
                p
            })
            .collect();
        if inside.is_empty() {
            return Err(WorldError::NoFluid);
        }
        let removed = total - inside.len();
        // Mass so that a full lattice neighbourhood has exactly ρ0.
        let mass = params.rest_density / lattice_w_sum(&kernel, params.spacing);
        let layers = (h / params.spacing).ceil() as usize;
        let gamma = band_weight(&kernel, params.spacing, layers);
        bodies.attach_dim(&mut walls, &domain);
        walls.compute_volumes(&kernel, &domain, params.rest_density, gamma);
        let margin = 4.0 * h;
        let fluid_grid = Grid::new(&domain, h, margin)?;
        let mut wall_grid = Grid::new(&domain, h, margin)?;
        wall_grid.rebuild(&walls.x);
        wall_grid.mark_reach();
        let fluid = Fluid::new(inside, mass, params.rest_density);
        let turbulence = params
            .turbulence
            .clone()
            .map(|p| Turbulence::new(p, fluid.len(), h));
        Ok(Self {
            turbulence,
            pcisph: Pcisph::new(&kernel, params.spacing),
            params,
            kernel,
            domain,
            fluid,
            walls,
            bodies,
            gamma,
            body_bb: NeighbourLists::default(),
            fluid_grid,
            wall_grid,
            ff: NeighbourLists::default(),
            fb: NeighbourLists::default(),
            bf: NeighbourLists::default(),
            wall_pressure: Vec::new(),
            wall_p_terms: WallPressureTerms::default(),
            grad_correction: Vec::new(),
            grad_full: Vec::new(),
            shifts: Vec::new(),
            walls_x_pred: Vec::new(),
            wall_density: Vec::new(),
            movable: Vec::new(),
            rigid_movers: Vec::new(),
            ff_grad: PairValues::default(),
            fb_grad: PairValues::default(),
            ff_w: PairValues::default(),
            np_packed: Vec::new(),
            time: 0.0,
            steps: 0,
            last_max_speed: 0.0,
            removed_at_spawn: removed,
            warnings: Vec::new(),
            last: StepStats::default(),
            drive_force: [0.0; D],
            solid_force: Vect::zeros(),
        })
    }

    /// The turbulence state (per fluid particle |ω|, lifetime, kind, u^v), if the scene has it.
    pub fn turbulence(&self) -> Option<&Turbulence<D>> {
        self.turbulence.as_ref()
    }

    /// Mutable turbulence state: switches and per-particle values, for set-ups and tests.
    pub fn turbulence_mut(&mut self) -> Option<&mut Turbulence<D>> {
        self.turbulence.as_mut()
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Fluid neighbours of particle i (itself included) within h, from the last step's lists.
    pub fn fluid_neighbour_count(&self, i: usize) -> usize {
        if i < self.ff.len() {
            self.ff.of(i).len()
        } else {
            0
        }
    }

    /// The Δt the next step will take.
    pub fn next_dt(&self) -> Real {
        // The background pressure pushes particles towards an even arrangement with a stiffness
        // that grows with p_b: its signal speed √(p_b/ρ0) joins the CFL limit (measured on the
        // 20 m/s square, p_b = 1.6 MPa, √(p_b/ρ0) = 40 m/s: Δt·(v + √(p_b/ρ0))/h = 0.6 blew up
        // within 2 steps, 0.3 ran through).
        let c_b = (self.params.background_pressure / self.fluid.rest_density).sqrt();
        let c = c_b
            + match self.params.method {
                Method::Wcsph => self.params.speed_of_sound,
                Method::Pcisph => 0.0,
            };
        cfl_dt(
            self.params.dt_max,
            self.params.cfl,
            self.params.support,
            self.last_max_speed,
            c,
        )
    }

    /// 2D forces are per unit depth; this makes them N (depth_2d), 1 in 3D.
    pub fn depth_scale(&self) -> f64 {
        if D == 2 {
            self.params.depth_2d as f64
        } else {
            1.0
        }
    }

    /// Index of the first body particle in `walls` (its length when there are no bodies).
    pub fn first_body_particle(&self) -> usize {
        self.bodies
            .list
            .first()
            .map_or(self.walls.len(), |b| b.range.start)
    }

    /// Akinci volumes of the body particles at their current positions (walls do not move).
    fn update_body_volumes(&mut self) {
        let from = self.first_body_particle();
        let h = self.params.support;
        let (k, dom) = (&self.kernel, &self.domain);
        self.body_bb
            .build(&self.walls.x[from..], &self.wall_grid, dom, h);
        let x = &self.walls.x;
        let nl = &self.body_bb;
        let c = self.gamma * self.params.rest_density;
        self.walls.psi[from..]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, psi)| {
                let xb = &x[from + i];
                let s: Real = nl
                    .of(i)
                    .iter()
                    .map(|&j| k.w(dom.delta(xb, &x[j as usize]).norm()))
                    .sum();
                *psi = c / s;
            });
    }

    /// Force by the fluid on each wall group (tank face), N; in 2D per unit depth × `depth_2d`.
    /// Valid when `wall_forces` is on; from the last step.
    pub fn wall_group_forces(&self) -> Vec<[f64; D]> {
        let s = if D == 2 {
            self.params.depth_2d as f64
        } else {
            1.0
        };
        self.walls
            .group_forces()
            .into_iter()
            .map(|f| f.map(|c| c * s))
            .collect()
    }

    /// Force the flow drive applied to the fluid in the last step, N (2D: × depth_2d); None
    /// without a drive.
    pub fn drive_force(&self) -> Option<[f64; D]> {
        let s = self.depth_scale();
        self.params
            .drive
            .as_ref()
            .map(|_| self.drive_force.map(|c| c * s))
    }

    /// Total fluid mass, kg (2D: × depth_2d).
    pub fn fluid_mass(&self) -> f64 {
        let s = if D == 2 {
            self.params.depth_2d as f64
        } else {
            1.0
        };
        self.fluid.mass as f64 * self.fluid.len() as f64 * s
    }

    /// One time step of the pipeline.
    pub fn step(&mut self) -> Result<&StepStats, GuardError> {
        let dt = self.next_dt();
        let mut st = StepStats {
            step: self.steps,
            dt,
            ..Default::default()
        };

        // Neighbourhoods (and, every few steps, a memory reorder along a Morton curve).
        // 2a. Bodies place their particles for this step (coupling time).
        let t0 = Instant::now();
        let moving = !self.bodies.is_empty() && self.bodies.any_moving();
        if moving {
            self.bodies
                .place(&mut self.walls, &self.domain, self.time, dt as f64);
            self.wall_grid.rebuild(&self.walls.x);
            self.update_body_volumes();
            let (x, v) = (&self.walls.x, &self.walls.v);
            self.walls_x_pred.resize(x.len(), Vect::zeros());
            self.walls_x_pred
                .par_iter_mut()
                .enumerate()
                .for_each(|(b, y)| *y = x[b] + v[b] * dt);
            self.bodies.deformable_predictions(
                &self.walls,
                &self.params.gravity,
                dt as f64,
                self.depth_scale(),
                &mut self.movable,
            );
            self.bodies.rigid_predictions(
                &self.params.gravity,
                self.time,
                dt as f64,
                self.depth_scale(),
                &mut self.rigid_movers,
            );
        } else {
            self.walls_x_pred.clear();
            self.movable.clear();
            self.rigid_movers.clear();
        }
        let place_ms = ms(t0);
        let t0 = Instant::now();
        if self.steps.is_multiple_of(REORDER_EVERY) {
            let perm = self.fluid_grid.morton_permutation(&self.fluid.x);
            self.fluid.permute(&perm);
            if let Some(t) = &mut self.turbulence {
                t.permute(&perm);
            }
        }
        self.fluid_grid.rebuild(&self.fluid.x);
        let h = self.params.support;
        // Kernel gradients at the step's positions, reused by every pressure iteration, come
        // with the search, and so does the step's density: ρ_i = m Σ_j W_ij + Σ_b Ψ_b W_ib.
        {
            let (x, dom, k) = (&self.fluid.x, &self.domain, &self.kernel);
            let n = x.len();
            self.fluid.density.resize(n, 0.0);
            self.wall_density.resize(n, 0.0);
            let rho = &mut self.fluid.density;
            let (ff, fb) = (&mut self.ff_grad, &mut self.fb_grad);
            let xsph_alone = self.params.xsph > 0.0 && self.params.viscosity == 0.0;
            let ff_w = xsph_alone.then_some(&mut self.ff_w);
            self.ff
                .build_with_kernel(x, &self.fluid_grid, dom, k, None, ff, rho, ff_w);
            let psi = Some(&self.walls.psi[..]);
            let rho_b = &mut self.wall_density;
            self.fb
                .build_with_kernel(x, &self.wall_grid, dom, k, psi, fb, rho_b, None);
            self.fb.transpose_into(self.walls.len(), &mut self.bf);
            let (g, rho0) = (&self.params.gravity, self.fluid.rest_density);
            self.wall_p_terms
                .update(&self.bf, &self.walls.x, x, dom, k, g, rho0);
            let mass = self.fluid.mass;
            rho.par_iter_mut()
                .zip(self.wall_density.par_iter())
                .for_each(|(r, &sb)| *r = mass * *r + sb);
        }
        self.wall_pressure.resize(self.walls.len(), 0.0);
        st.neighbours_ms = ms(t0);

        // 1. Fluid: density, non-pressure forces, pressure solve.
        let t0 = Instant::now();
        let (mass, rho0) = (self.fluid.mass, self.fluid.rest_density);
        let mut nb = Neighbourhood {
            kernel: &self.kernel,
            domain: &self.domain,
            ff: &self.ff,
            fb: &self.fb,
            bf: &self.bf,
            ff_grad: &self.ff_grad,
            fb_grad: &self.fb_grad,
            ff_w: &self.ff_w,
            walls: &self.walls,
            wall_p: &self.wall_p_terms,
            correction: &[],
        };
        if self.params.gradient_correction {
            let (b, full) = (&mut self.grad_correction, &mut self.grad_full);
            correction_matrices(&nb, &self.fluid.x, (mass, rho0), b, full);
            let r0 = self.params.spacing;
            let corr = (&self.grad_correction[..], &self.grad_full[..]);
            relaxation_shifts(&nb, &self.fluid.x, corr, (mass, rho0, r0), &mut self.shifts);
            nb.correction = &self.grad_correction;
        }
        let n = self.fluid.len();
        st.density_error_avg =
            (reduce::sum(&self.fluid.density, |_, &r| (r - rho0).max(0.0) as f64)
                / (n as f64 * rho0 as f64)) as Real;
        st.density_error_max =
            (reduce::max(&self.fluid.density, |_, &r| r as f64) / rho0 as f64 - 1.0) as Real;
        let terms = coupling_terms::<D>(self.params.viscosity, self.params.xsph, h, dt);
        non_pressure_accelerations(
            &nb,
            &self.fluid.x,
            &self.fluid.v,
            &self.fluid.density,
            mass,
            rho0,
            self.params.gravity,
            &terms,
            &mut self.np_packed,
            &mut self.fluid.accel,
        );
        if let Some(drive) = &self.params.drive {
            self.drive_force = drive.apply(
                &self.fluid.x,
                &self.fluid.v,
                mass,
                &self.solid_force,
                &mut self.fluid.accel,
            );
        }
        st.forces_ms = ms(t0);

        let t0 = Instant::now();
        let report = match self.params.method {
            Method::Pcisph => self.pcisph.solve(
                &nb,
                &mut self.fluid,
                &mut self.wall_pressure,
                dt,
                &self.params.pcisph,
                self.params.background_pressure,
                &mut self.walls_x_pred,
                &self.movable,
                &self.rigid_movers,
                if self.params.gradient_correction {
                    &self.shifts
                } else {
                    &[]
                },
            ),
            Method::Wcsph => {
                wcsph::solve(
                    &nb,
                    &mut self.fluid,
                    &mut self.wall_pressure,
                    self.params.speed_of_sound,
                    self.params.background_pressure,
                );
                SolveReport {
                    iterations: 1,
                    ..Default::default()
                }
            }
        };
        st.iterations = report.iterations;
        st.predicted_error = report.predicted_error;
        st.hit_max_iterations = report.hit_max_iterations;
        st.pressure_ms = ms(t0);

        // 2. Coupling: forces back onto the walls and bodies.
        let t0 = Instant::now();
        let first_body = self.first_body_particle();
        if self.params.wall_forces || first_body < self.walls.len() {
            self.walls.pressure.copy_from_slice(&self.wall_pressure);
            let from = if self.params.wall_forces {
                0
            } else {
                first_body
            };
            reaction_forces(
                &mut self.walls,
                from,
                &self.fluid,
                &self.bf,
                &self.kernel,
                &self.domain,
                &terms,
            );
        }
        if self.params.drive.is_some() {
            let f = &self.walls.force[first_body.min(self.walls.len())..];
            let from_walls = if self.params.wall_forces {
                first_body
            } else {
                0
            };
            let walls = &self.walls.force[..from_walls];
            self.solid_force = Vect::<D>::from_fn(|k, _| {
                (reduce::sum(f, |_, v| v[k] as f64) + reduce::sum(walls, |_, v| v[k] as f64))
                    as Real
            });
        }
        let depth = self.depth_scale();
        if !self.bodies.is_empty() {
            self.bodies.wrenches(&self.walls, depth);
        }
        st.coupling_ms = ms(t0) + place_ms;

        if let Some(turb) = &mut self.turbulence {
            // The solid side of the colour-field normals needs the body particles' solid
            // neighbours; moving bodies rebuilt them above, fixed ones get them once.
            if self.body_bb.len() != self.walls.len() - first_body {
                self.body_bb.build(
                    &self.walls.x[first_body..],
                    &self.wall_grid,
                    &self.domain,
                    h,
                );
            }
            // 3-6. Turbulence (Sec. IV): after the coupling, before the position update.
            let ctx = StepContext {
                kernel: &self.kernel,
                domain: &self.domain,
                x: &self.fluid.x,
                v: &self.fluid.v,
                density: &self.fluid.density,
                mass: self.fluid.mass,
                ff: &self.ff,
                fb: &self.fb,
                bf: &self.bf,
                bb: &self.body_bb,
                ff_grad: &self.ff_grad,
                walls: &self.walls,
                rest_density: self.fluid.rest_density,
                first_body,
                h,
                dt,
            };
            turb.step(&ctx, &mut st);
        }

        // 7. Velocities and positions (symplectic Euler).
        let t0 = Instant::now();
        let damp = if self.time < self.params.settle_time {
            (-self.params.settle_damping * dt).exp()
        } else {
            1.0
        };
        let f = &mut self.fluid;
        let domain = &self.domain;
        if self.params.gradient_correction {
            // The relaxation, as the pressure solve predicted it.
            f.x.par_iter_mut()
                .zip(self.shifts.par_iter())
                .for_each(|(x, s)| *x += s);
        }
        match &mut self.turbulence {
            None => {
                f.v.par_iter_mut()
                    .zip(f.x.par_iter_mut())
                    .zip(f.accel.par_iter().zip(f.pressure_accel.par_iter()))
                    .with_min_len(1024)
                    .for_each(|((v, x), (a, ap))| {
                        *v = (*v + (a + ap) * dt) * damp;
                        *x += *v * dt;
                        domain.wrap(x);
                    });
            }
            Some(turb) => {
                // The instantaneous velocity U + u^v moves the particle; U alone is kept, so
                // u^v never accumulates into it (Sec. IV-B).
                let mut wrapped = std::mem::take(&mut turb.wrapped);
                wrapped.resize(f.x.len(), false);
                f.v.par_iter_mut()
                    .zip(f.x.par_iter_mut())
                    .zip(f.accel.par_iter().zip(f.pressure_accel.par_iter()))
                    .zip(turb.uv().par_iter().zip(wrapped.par_iter_mut()))
                    .with_min_len(1024)
                    .for_each(|(((v, x), (a, ap)), (uv, w))| {
                        *v = (*v + (a + ap) * dt) * damp;
                        *x += (*v + uv) * dt;
                        *w = domain.wrap(x);
                    });
                turb.wrapped = wrapped;
                if domain.any_periodic() {
                    turb.reset_wrapped();
                }
            }
        }
        let vmax2 = reduce::max(&self.fluid.v, |_, v| {
            let s = v.norm_squared() as f64;
            if s.is_finite() {
                s
            } else {
                f64::INFINITY
            }
        });
        let finite = reduce::max(&self.fluid.x, |_, x| {
            if x.iter().all(|c| c.is_finite()) {
                0.0
            } else {
                1.0
            }
        }) == 0.0;
        st.max_speed = vmax2.sqrt() as Real;
        st.integrate_ms = ms(t0);
        let t0 = Instant::now();
        if !self.bodies.is_empty() {
            self.bodies.advance(
                &self.walls,
                &self.domain,
                &self.params.gravity,
                self.params.spacing as f64,
                self.time,
                dt as f64,
                depth,
            );
            st.coupling_ms += ms(t0);
        }

        self.time += dt as f64;
        self.steps += 1;
        self.last_max_speed = st.max_speed;
        st.time = self.time;
        self.last = st;
        if !finite || !vmax2.is_finite() {
            return Err(self.guard("non-finite position or velocity".into()));
        }
        if st.max_speed > self.params.max_speed {
            return Err(self.guard(format!(
                "speed {:.3} m/s exceeds the limit {:.3} m/s",
                st.max_speed, self.params.max_speed
            )));
        }
        Ok(&self.last)
    }

    fn guard(&self, reason: String) -> GuardError {
        GuardError {
            step: self.steps,
            time: self.time,
            particles: self.fluid.len(),
            reason,
        }
    }
}

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}
