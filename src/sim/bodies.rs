//! Solid bodies in the fluid (the paper's Sec. III-C/D): kinematic, dynamic rigid and deformable
//! (shape matching) bodies, each a contiguous range of boundary particles. Each step the bodies
//! place their particles (positions and the velocity of the body at each particle), the fluid
//! pushes back on them (`boundary::reaction_forces`), [`Bodies::wrenches`] sums that per body, and
//! [`Bodies::advance`] integrates the motion, with contact against the tank and each other.
//!
//! Body state is 3D and f64 in both dimensions (a 2D scene lives in the x–z plane: positions
//! (x, 0, z), rotations about y only); particles are converted to the simulation's `Vect<D>`.

use super::axes::space_axes;
use super::axes::{from_sim, to_sim};
use super::body::point;
pub use super::body::{Body, BodyKind, ContactParams, Deformable, Drive, Wrench};
use super::boundary::Boundary;
use super::domain::Domain;
use super::pressure::deformable_coupling::Movable;
use super::pressure::rigid_coupling::RigidMover;
use super::{Real, Vect};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

/// Sub-steps of the rigid-body integration per fluid step: contact springs need about ten steps
/// per period, and the period is set to ten fluid steps (see `contact_spring`).
const SUBSTEPS: usize = 10;

/// All bodies of a world.
#[derive(Default)]
pub struct Bodies {
    pub list: Vec<Body>,
    /// The robots that pose the kinematic bodies (one per scene body).
    pub rigs: Vec<super::rig::Rig>,
    /// Boundary groups below this index are the tank's faces.
    pub first_group: u16,
}

impl Bodies {
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// True when some body's particles move, so the boundary grid and volumes need rebuilding.
    pub fn any_moving(&self) -> bool {
        self.list.iter().any(|b| {
            b.kind != BodyKind::Kinematic
                || !matches!(b.drive, Drive::Fixed)
                || b.velocity != Vector3::zeros()
        })
    }

    /// Appends each body's particles to `boundary` (one group per body) and records the ranges.
    pub fn attach_dim<const D: usize>(&mut self, boundary: &mut Boundary<D>, domain: &Domain<D>) {
        self.first_group = boundary.group_names.len() as u16;
        for (i, b) in self.list.iter_mut().enumerate() {
            let start = boundary.len();
            let pos = b.particle_positions();
            for p in &pos {
                let mut x = to_sim::<D>(p);
                domain.wrap(&mut x);
                boundary.x.push(x);
                boundary.v.push(Vect::zeros());
                boundary.psi.push(0.0);
                boundary.force.push(Vect::zeros());
                boundary.pressure.push(0.0);
                boundary.group.push(self.first_group + i as u16);
            }
            boundary.group_names.push(b.name.clone());
            b.range = start..boundary.len();
        }
    }

    /// Places every body's particles for the step from t to t + dt: positions at t, and the
    /// velocity of the body at each particle (kinematic bodies: the motion their drive commands
    /// over the step).
    pub fn place<const D: usize>(
        &mut self,
        boundary: &mut Boundary<D>,
        domain: &Domain<D>,
        t: f64,
        dt: f64,
    ) {
        for b in &mut self.list {
            let r = b.range.clone();
            match b.kind {
                BodyKind::Kinematic => {
                    b.next_pose = b.pose_at_end_of_step(t, dt);
                    for (k, p) in b.local.iter().enumerate() {
                        let a = b.pose * point(p);
                        let e = b.next_pose * point(p);
                        let mut x = to_sim::<D>(&a.coords);
                        domain.wrap(&mut x);
                        boundary.x[r.start + k] = x;
                        boundary.v[r.start + k] = to_sim::<D>(&((e - a) / dt));
                    }
                }
                BodyKind::Dynamic => {
                    let c = b.com_world();
                    for (k, p) in b.local.iter().enumerate() {
                        let a = (b.pose * point(p)).coords;
                        let mut x = to_sim::<D>(&a);
                        domain.wrap(&mut x);
                        boundary.x[r.start + k] = x;
                        let v = b.velocity + b.angular_velocity.cross(&(a - c));
                        boundary.v[r.start + k] = to_sim::<D>(&v);
                    }
                }
                BodyKind::Deformable => {
                    let d = b.deformable.as_ref().expect("deformable state");
                    for k in 0..d.x.len() {
                        let mut x = to_sim::<D>(&d.x[k]);
                        domain.wrap(&mut x);
                        boundary.x[r.start + k] = x;
                        boundary.v[r.start + k] = to_sim::<D>(&d.u[k]);
                    }
                }
            }
        }
    }

    /// The shape-matched particles PCISPH moves with its pressure ([`Movable`]): where each
    /// free particle ends the step under eq. 9 without the fluid's force (its velocity, the pull
    /// to its goal and gravity), and 1/m per unit depth (`depth`: depth_2d in 2D, else 1).
    /// Pinned particles follow their drive and are left out.
    pub fn deformable_predictions<const D: usize>(
        &self,
        boundary: &Boundary<D>,
        gravity: &Vect<D>,
        dt: f64,
        depth: f64,
        out: &mut Vec<Movable<D>>,
    ) {
        out.clear();
        let g = from_sim::<D>(gravity);
        for b in &self.list {
            let Some(d) = &b.deformable else { continue };
            let mut goal = vec![Vector3::zeros(); d.x.len()];
            d.model.goals(&d.x, &d.params, &mut goal);
            let pinned = d.model.pinned();
            for k in 0..d.x.len() {
                if pinned[k] {
                    continue;
                }
                let step = d.u[k] * dt + (goal[k] - d.x[k]) * d.params.alpha + g * (dt * dt);
                let index = b.range.start + k;
                out.push(Movable {
                    index: index as u32,
                    inv_mass: (depth / d.mass[k]) as Real,
                    base: boundary.x[index] + to_sim::<D>(&step),
                });
            }
        }
    }

    /// The released dynamic rigid bodies as PCISPH moves them ([`RigidMover`]): how each would
    /// move over the step from t under gravity and its applied wrench alone, and its inverse
    /// mass and inertia per unit depth (`depth`: depth_2d in 2D, else 1). Contact is left to
    /// [`Bodies::advance`]: it acts in sub-steps the pressure solve does not see.
    pub fn rigid_predictions<const D: usize>(
        &self,
        gravity: &Vect<D>,
        t: f64,
        dt: f64,
        depth: f64,
        out: &mut Vec<RigidMover<D>>,
    ) {
        // Movers are rebuilt every step in place, so their offset buffers are not reallocated.
        let mut k = 0;
        let g = from_sim::<D>(gravity);
        for b in &self.list {
            if b.kind != BodyKind::Dynamic || t < b.hold_until {
                continue;
            }
            let c = b.com_world();
            let rot = b.pose.rotation.to_rotation_matrix();
            let inertia = rot * b.inertia * rot.transpose();
            let mut inv_inertia = if D == 2 {
                let mut m = Matrix3::zeros();
                m[(1, 1)] = 1.0 / inertia[(1, 1)].max(1e-12);
                m
            } else {
                inertia.try_inverse().unwrap_or_else(Matrix3::zeros)
            };
            inv_inertia *= depth;
            let mut w = b.angular_velocity + inv_inertia * b.applied_torque * (dt / depth);
            let mut v = b.velocity + (g + b.applied_force / b.mass) * dt;
            if D == 2 {
                v.y = 0.0;
                w.x = 0.0;
                w.z = 0.0;
            }
            let mut offset = out
                .get_mut(k)
                .map(|m| std::mem::take(&mut m.offset))
                .unwrap_or_default();
            offset.clear();
            offset.extend(b.local.iter().map(|p| (b.pose * point(p)).coords - c));
            let mover = RigidMover {
                range: b.range.clone(),
                offset,
                inv_mass: depth / b.mass,
                inv_inertia,
                base_velocity: v,
                base_angular_velocity: w,
            };
            if k < out.len() {
                out[k] = mover;
            } else {
                out.push(mover);
            }
            k += 1;
        }
        out.truncate(k);
    }

    /// Sums the fluid's force on each body's particles into its wrench, in fixed chunks so the
    /// result does not depend on the thread count. `scale`: depth_2d in 2D, else 1.
    pub fn wrenches<const D: usize>(&mut self, boundary: &Boundary<D>, scale: f64) {
        for b in &mut self.list {
            let r = b.range.clone();
            let rel: Vec<Vector3<f64>> = match &b.deformable {
                Some(d) => d.x.iter().map(|x| x - b.pose.translation.vector).collect(),
                None => b.local.iter().map(|p| b.pose.rotation * p).collect(),
            };
            let mut f = Vector3::zeros();
            let mut t = Vector3::zeros();
            for (k, fb) in boundary.force[r].iter().enumerate() {
                let fk = from_sim::<D>(fb) * scale;
                f += fk;
                t += rel[k].cross(&fk);
            }
            let inv = b.pose.rotation.inverse();
            b.wrench = Wrench {
                force: f,
                torque: t,
                force_link: inv * f,
                torque_link: inv * t,
            };
        }
    }

    /// Moves every body from t to t + dt. `forces` are the fluid's forces on the boundary
    /// particles (per unit depth in 2D; `scale` = depth_2d makes them N).
    #[allow(clippy::too_many_arguments)]
    pub fn advance<const D: usize>(
        &mut self,
        boundary: &Boundary<D>,
        domain: &Domain<D>,
        gravity: &Vect<D>,
        r0: f64,
        t: f64,
        dt: f64,
        scale: f64,
    ) {
        let g = from_sim::<D>(gravity);
        let planar = D == 2;
        // Positions of every body's particles at the start of the step, for body–body contact.
        let others: Vec<Vec<Vector3<f64>>> =
            self.list.iter().map(|b| b.particle_positions()).collect();
        let n = self.list.len();
        for i in 0..n {
            let (kind, hold) = (self.list[i].kind, self.list[i].hold_until);
            match kind {
                BodyKind::Kinematic => {
                    let b = &mut self.list[i];
                    let (p0, p1) = (b.pose, b.next_pose);
                    let c0 = b.com_world();
                    b.pose = p1;
                    b.velocity = (b.com_world() - c0) / dt;
                    b.angular_velocity = (p1.rotation * p0.rotation.inverse()).scaled_axis() / dt;
                }
                BodyKind::Dynamic => {
                    if t < hold {
                        let b = &mut self.list[i];
                        b.velocity = Vector3::zeros();
                        b.angular_velocity = Vector3::zeros();
                        continue;
                    }
                    let obstacles = obstacle_points(&others, i, r0);
                    let b = &mut self.list[i];
                    let fluid_f = b.wrench.force;
                    // Fluid torque about the centre of mass.
                    let lever = b.com_world() - b.pose.translation.vector;
                    let fluid_t = b.wrench.torque - lever.cross(&fluid_f);
                    let _ = (boundary, scale);
                    integrate_rigid(b, fluid_f, fluid_t, g, domain, &obstacles, r0, dt, planar);
                }
                BodyKind::Deformable => {
                    let frame = {
                        let b = &self.list[i];
                        b.drive_from(&b.drive_pose, t, dt)
                    };
                    self.list[i].drive_pose = frame;
                    let obstacles = obstacle_points(&others, i, r0);
                    let b = &mut self.list[i];
                    let r = b.range.clone();
                    let d = b.deformable.as_mut().expect("deformable state");
                    let mut f: Vec<Vector3<f64>> = boundary.force[r]
                        .iter()
                        .zip(&d.mass)
                        .map(|(fb, &m)| from_sim::<D>(fb) * scale + g * m)
                        .collect();
                    // Contact per particle, as if each were a body of its own mass.
                    for k in 0..d.x.len() {
                        let w = spring_omega(dt);
                        let (kc, cc) = contact_spring(d.mass[k], w, b.contact.restitution);
                        f[k] += contact_force(
                            &d.x[k],
                            &d.u[k],
                            kc,
                            cc,
                            b.contact.friction,
                            domain,
                            &obstacles,
                            r0,
                        );
                    }
                    d.model.step(&mut d.x, &mut d.u, &f, &frame, dt, &d.params);
                    if planar {
                        for (x, u) in d.x.iter_mut().zip(d.u.iter_mut()) {
                            x.y = 0.0;
                            u.y = 0.0;
                        }
                    }
                    b.pose = d.model.best_fit(&d.x);
                    let m: f64 = d.mass.iter().sum();
                    b.velocity =
                        d.u.iter()
                            .zip(&d.mass)
                            .map(|(u, &mi)| u * mi)
                            .sum::<Vector3<f64>>()
                            / m;
                }
            }
        }
    }
}

/// Particles of the other bodies that can touch body `me` (bounding spheres within r0), for
/// contact.
fn obstacle_points(all: &[Vec<Vector3<f64>>], me: usize, r0: f64) -> Vec<Vector3<f64>> {
    let sphere = |p: &[Vector3<f64>]| -> (Vector3<f64>, f64) {
        if p.is_empty() {
            return (Vector3::zeros(), -1.0);
        }
        let c = p.iter().sum::<Vector3<f64>>() / p.len() as f64;
        let r = p.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
        (c, r)
    };
    let (c0, r_me) = sphere(&all[me]);
    let mut v = Vec::new();
    for (j, p) in all.iter().enumerate() {
        if j == me || p.is_empty() || r_me < 0.0 {
            continue;
        }
        let (c, r) = sphere(p);
        if (c - c0).norm() < r + r_me + 2.0 * r0 {
            v.extend_from_slice(p);
        }
    }
    v
}

/// Angular frequency of contact springs: a period of ten fluid steps, resolved by the sub-steps.
fn spring_omega(dt: f64) -> f64 {
    2.0 * std::f64::consts::PI / (10.0 * dt)
}

/// Stiffness and damping of a contact spring for mass m: ω² m and 2ζωm, ζ from the restitution.
fn contact_spring(m: f64, omega: f64, restitution: f64) -> (f64, f64) {
    let e = restitution.clamp(1e-4, 1.0);
    let le = e.ln();
    let zeta = -le / (std::f64::consts::PI.powi(2) + le * le).sqrt();
    (m * omega * omega, 2.0 * zeta * omega * m)
}

/// Contact force on one particle at x with velocity v: penalty against the tank's faces (a body
/// particle must stay r0/2 from a face, as the outermost layer is r0/2 inside the body's surface)
/// and against other bodies' particles (closer than r0), with Coulomb friction.
#[allow(clippy::too_many_arguments)]
fn contact_force<const D: usize>(
    x: &Vector3<f64>,
    v: &Vector3<f64>,
    k: f64,
    c: f64,
    mu: f64,
    domain: &Domain<D>,
    obstacles: &[Vector3<f64>],
    r0: f64,
) -> Vector3<f64> {
    let mut f = Vector3::zeros();
    let mut add = |n: Vector3<f64>, depth: f64, vrel: Vector3<f64>| {
        let vn = vrel.dot(&n);
        let fn_ = (k * depth - c * vn).max(0.0);
        let vt = vrel - n * vn;
        let vt_norm = vt.norm();
        let mut ft = Vector3::zeros();
        if vt_norm > 1e-9 {
            // Regularised Coulomb friction: viscous below a small slip speed.
            let slip = 1e-3;
            ft = -vt / vt_norm * (mu * fn_) * (vt_norm / slip).min(1.0);
        }
        f += n * fn_ + ft;
    };
    let axes = space_axes::<D>();
    for (k_sim, &a) in axes.iter().enumerate() {
        if domain.periodic[k_sim] {
            continue;
        }
        let lo = domain.lo[k_sim] as f64 + 0.5 * r0;
        let hi = domain.hi[k_sim] as f64 - 0.5 * r0;
        let mut n = Vector3::zeros();
        if x[a] < lo {
            n[a] = 1.0;
            add(n, lo - x[a], *v);
        } else if x[a] > hi {
            n[a] = -1.0;
            add(n, x[a] - hi, *v);
        }
    }
    for o in obstacles {
        let d = x - o;
        let r = d.norm();
        if r < r0 && r > 1e-12 {
            // Obstacles are treated as at rest over the step (their own motion enters theirs).
            add(d / r, r0 - r, *v);
        }
    }
    f
}

/// Integrates one dynamic rigid body over dt in sub-steps: fluid force and torque (constant over
/// the step), gravity, the applied wrench and contact; the orientation quaternion is
/// renormalised each sub-step. Planar (2D) bodies translate in x–z and rotate about y only.
#[allow(clippy::too_many_arguments)]
fn integrate_rigid<const D: usize>(
    b: &mut Body,
    fluid_f: Vector3<f64>,
    fluid_t: Vector3<f64>,
    g: Vector3<f64>,
    domain: &Domain<D>,
    obstacles: &[Vector3<f64>],
    r0: f64,
    dt: f64,
    planar: bool,
) {
    let h = dt / SUBSTEPS as f64;
    let omega_c = spring_omega(dt);
    for _ in 0..SUBSTEPS {
        let c = b.com_world();
        let rot = b.pose.rotation;
        // Contact: springs split over the particles in contact, so the body's contact period
        // does not depend on how many touch.
        let pos: Vec<Vector3<f64>> = b.local.iter().map(|p| (b.pose * point(p)).coords).collect();
        let touching = pos
            .iter()
            .filter(|x| in_contact(x, domain, obstacles, r0))
            .count();
        let mut fc = Vector3::zeros();
        let mut tc = Vector3::zeros();
        if touching > 0 {
            let (k, cd) = contact_spring(b.mass / touching as f64, omega_c, b.contact.restitution);
            for x in &pos {
                let v = b.velocity + b.angular_velocity.cross(&(x - c));
                let f = contact_force(x, &v, k, cd, b.contact.friction, domain, obstacles, r0);
                fc += f;
                tc += (x - c).cross(&f);
            }
        }
        let mut force = fluid_f + g * b.mass + b.applied_force + fc;
        let mut torque = fluid_t + b.applied_torque + tc;
        let inertia_w = rot.to_rotation_matrix() * b.inertia * rot.to_rotation_matrix().transpose();
        let alpha = if planar {
            force.y = 0.0;
            torque.x = 0.0;
            torque.z = 0.0;
            let iyy = inertia_w[(1, 1)].max(1e-12);
            Vector3::new(0.0, torque.y / iyy, 0.0)
        } else {
            let w = b.angular_velocity;
            let iw = inertia_w * w;
            inertia_w
                .try_inverse()
                .map(|inv| inv * (torque - w.cross(&iw)))
                .unwrap_or_else(Vector3::zeros)
        };
        b.velocity += force / b.mass * h;
        b.angular_velocity += alpha * h;
        if planar {
            b.velocity.y = 0.0;
            b.angular_velocity.x = 0.0;
            b.angular_velocity.z = 0.0;
        }
        let c_new = c + b.velocity * h;
        let dq = UnitQuaternion::from_scaled_axis(b.angular_velocity * h);
        let mut q = dq * rot;
        q.renormalize();
        // The link origin follows the centre of mass: origin = c − R·com.
        let origin = c_new - (q * b.com);
        b.pose = Isometry3::from_parts(Translation3::from(origin), q);
    }
}

fn in_contact<const D: usize>(
    x: &Vector3<f64>,
    domain: &Domain<D>,
    obstacles: &[Vector3<f64>],
    r0: f64,
) -> bool {
    let axes = space_axes::<D>();
    for (k_sim, &a) in axes.iter().enumerate() {
        if domain.periodic[k_sim] {
            continue;
        }
        if x[a] < domain.lo[k_sim] as f64 + 0.5 * r0 || x[a] > domain.hi[k_sim] as f64 - 0.5 * r0 {
            return true;
        }
    }
    obstacles.iter().any(|o| (x - o).norm_squared() < r0 * r0)
}
