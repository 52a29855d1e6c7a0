//! One solid body: how it moves (its kind and drive), its particles in its link frame, its mass
//! properties, contact settings and the fluid's wrench on it. [`super::bodies::Bodies`] holds
//! them all and steps them.

use super::sampling::LinkSdf;
use super::shape_matching::{MsmParams, ShapeMatching};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::ops::Range;
use std::sync::Arc;

/// How a body moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Moved by its drive (joint positions, a commanded pose); a fixed body never moves.
    Kinematic,
    /// A free rigid body: fluid force, gravity, contact and an applied wrench.
    Dynamic,
    /// Shape matching (Müller et al. 2005) with the fluid force on each particle.
    Deformable,
}

/// What moves a kinematic body (and holds the pinned particles of a deformable one).
#[derive(Clone)]
pub enum Drive {
    Fixed,
    /// Constant twist: linear velocity of the link origin and angular velocity, world frame.
    Twist {
        linear: Vector3<f64>,
        angular: Vector3<f64>,
    },
    /// Link pose as a function of simulated time (joint trajectories through forward kinematics).
    Trajectory(Arc<dyn Fn(f64) -> Isometry3<f64> + Send + Sync>),
    /// A commanded pose, reached at the end of the next step.
    Target(Isometry3<f64>),
}

impl std::fmt::Debug for Drive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Drive::Fixed => write!(f, "Fixed"),
            Drive::Twist { linear, angular } => write!(f, "Twist({linear:?}, {angular:?})"),
            Drive::Trajectory(_) => write!(f, "Trajectory"),
            Drive::Target(p) => write!(f, "Target({p:?})"),
        }
    }
}

/// Contact with the tank and other bodies: a spring–damper on boundary-particle overlap.
#[derive(Clone, Copy, Debug)]
pub struct ContactParams {
    /// Coefficient of restitution in [0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            restitution: 0.2,
            friction: 0.3,
        }
    }
}

/// Force and torque on a body by the fluid. The torque is about the link frame's origin.
/// `*_link` are the same vectors in the link frame's axes. 2D: per unit depth × depth_2d, the
/// force in the x–z plane and the torque about y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub torque: Vector3<f64>,
    pub force_link: Vector3<f64>,
    pub torque_link: Vector3<f64>,
}

/// Shape-matching state of a deformable body, positions in the world frame.
pub struct Deformable {
    pub model: ShapeMatching,
    pub params: MsmParams,
    pub x: Vec<Vector3<f64>>,
    pub u: Vec<Vector3<f64>>,
    /// Mass of each particle, kg.
    pub mass: Vec<f64>,
}

pub struct Body {
    /// The link's ROS name.
    pub name: String,
    pub kind: BodyKind,
    pub drive: Drive,
    /// This body's particles in the boundary arrays.
    pub range: Range<usize>,
    /// Particle positions in the link frame.
    pub local: Vec<Vector3<f64>>,
    /// Link frame in the world (a deformable body: its best-fit rigid transform).
    pub pose: Isometry3<f64>,
    /// Velocity of the centre of mass and angular velocity, world frame.
    pub velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    /// Mass, kg; centre of mass in the link frame; inertia about it in link axes, kg·m².
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
    /// Geometric volume, m³ (2D: cross-section area × depth_2d).
    pub volume: f64,
    /// Bounding box of the geometry in the link frame, m.
    pub aabb: (Vector3<f64>, Vector3<f64>),
    /// Applied wrench (a thruster), world frame, torque about the centre of mass.
    pub applied_force: Vector3<f64>,
    pub applied_torque: Vector3<f64>,
    /// A dynamic body is held where it is until this time, s (e.g. while the water settles).
    pub hold_until: f64,
    pub contact: ContactParams,
    pub wrench: Wrench,
    pub deformable: Option<Deformable>,
    /// The link's geometry (signed distance in the link frame) for a rigid link: the fluid is
    /// kept out of it (`body_collision`).
    pub shape: Option<Arc<LinkSdf>>,
    /// The pose the drive gives at the end of the current step (kinematic bodies).
    pub(super) next_pose: Isometry3<f64>,
    /// Deformable bodies: the drive's own frame, which holds the pinned particles. Kept apart
    /// from `pose` (the best fit of all particles): a fixed or twist drive stepped from the best
    /// fit would let the pinned particles drift with the fluid's push on the body.
    pub(super) drive_pose: Isometry3<f64>,
}

impl Body {
    /// A body at `pose` whose particles are `local` (link frame); `range` is set when the body is
    /// added to a world.
    pub fn new(
        name: String,
        kind: BodyKind,
        local: Vec<Vector3<f64>>,
        pose: Isometry3<f64>,
    ) -> Self {
        Self {
            name,
            kind,
            drive: Drive::Fixed,
            range: 0..0,
            local,
            pose,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: Matrix3::identity(),
            volume: 0.0,
            aabb: (Vector3::zeros(), Vector3::zeros()),
            applied_force: Vector3::zeros(),
            applied_torque: Vector3::zeros(),
            hold_until: 0.0,
            contact: ContactParams::default(),
            wrench: Wrench::default(),
            deformable: None,
            shape: None,
            next_pose: pose,
            drive_pose: pose,
        }
    }

    /// World positions of the particles (unwrapped).
    pub fn particle_positions(&self) -> Vec<Vector3<f64>> {
        match &self.deformable {
            Some(d) => d.x.clone(),
            None => self
                .local
                .iter()
                .map(|p| self.pose * point(p))
                .map(|p| p.coords)
                .collect(),
        }
    }

    /// Centre of mass in the world.
    pub fn com_world(&self) -> Vector3<f64> {
        (self.pose * point(&self.com)).coords
    }

    pub(super) fn pose_at_end_of_step(&self, t: f64, dt: f64) -> Isometry3<f64> {
        self.drive_from(&self.pose, t, dt)
    }

    /// The drive's pose at t + dt, stepped from `base` at t (fixed and twist drives).
    pub(super) fn drive_from(&self, base: &Isometry3<f64>, t: f64, dt: f64) -> Isometry3<f64> {
        match &self.drive {
            Drive::Fixed => *base,
            Drive::Twist { linear, angular } => {
                let rot = UnitQuaternion::from_scaled_axis(angular * dt);
                Isometry3::from_parts(
                    Translation3::from(base.translation.vector + linear * dt),
                    rot * base.rotation,
                )
            }
            Drive::Trajectory(f) => f(t + dt),
            Drive::Target(p) => *p,
        }
    }
}

pub(super) fn point(v: &Vector3<f64>) -> nalgebra::Point3<f64> {
    nalgebra::Point3::from(*v)
}
