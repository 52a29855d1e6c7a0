//! A rig: one robot of the scene, the kinematic chain that poses its links. It turns a base pose
//! and joint positions, scripted by the scene or commanded from outside (topics, a bag), into
//! the pose each kinematic link body reaches at the end of the step.
//!
//! Commands are targets, not teleports: consecutive targets are joined by linear interpolation
//! over the spacing of their stamps; the body follows that reference through a critically damped
//! second-order filter (natural frequency [`FOLLOW_OMEGA`]), so its velocity is continuous when a
//! command starts, reverses or jumps; and no link origin moves faster than a speed limit. A body
//! whose velocity jumps in one step needs an impulsive pressure in the fluid next to it: PCISPH
//! then stops converging and the run blows up (measured on the default scene: a reversal at
//! 0.5 m/s tripped the guard in two steps). Bodies that jump are, with bodies overlapping fluid
//! at the start, what makes particle fluids explode.

use super::body::{Body, BodyKind, Drive};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Joint positions by joint name (rad or m).
pub type JointPositions = BTreeMap<String, f64>;

/// Link poses in the robot's base frame for joint positions, one per rig link.
pub type ForwardKinematics = Arc<dyn Fn(&JointPositions) -> Vec<Isometry3<f64>> + Send + Sync>;

/// The scene's own motion: base pose and joint positions at a simulated time.
pub type Script = Arc<dyn Fn(f64) -> (Isometry3<f64>, JointPositions) + Send + Sync>;

/// A value moving toward a commanded target.
#[derive(Clone, Debug)]
struct Segment<T> {
    from: T,
    to: T,
    /// Simulated time at which the segment starts, s, and its length, s (0: at once).
    start: f64,
    span: f64,
}

impl<T: Clone> Segment<T> {
    fn fraction(&self, t: f64) -> f64 {
        if self.span <= 0.0 {
            1.0
        } else {
            ((t - self.start) / self.span).clamp(0.0, 1.0)
        }
    }
}

/// Natural frequency of the filter that follows commanded targets, rad/s: a step command settles
/// to 1e-4 of its size in about 1.2 s, and the body's acceleration stays bounded.
pub const FOLLOW_OMEGA: f64 = 10.0;

/// What a command did to the motion in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveReport {
    /// The command asked for more than the speed limit; the body moves at the limit.
    pub clamped: bool,
    /// The speed the command asked for, m/s: the distance to the target over the time its stamps
    /// allow (one step for a target that is due now), fastest link origin.
    pub requested_speed: f64,
    /// Whether the base pose (else the joints) asked for it.
    pub by_pose: bool,
}

pub struct Rig {
    /// The scene body this rig came from.
    pub name: String,
    /// ROS name of the root link (its pose topic moves the whole chain).
    pub root_link: String,
    /// Movable joints, by URDF name.
    pub joints: Vec<String>,
    /// Per rig link: its ROS name and the index of its body in `Bodies::list` (links that are
    /// not in the fluid have none).
    pub links: Vec<(String, Option<usize>)>,
    pub fk: ForwardKinematics,
    pub script: Script,
    /// The URDF text, for /robot_description.
    pub urdf: String,
    /// Commanded base pose and joints; `None` until the first command arrives.
    base_cmd: Option<Segment<Isometry3<f64>>>,
    joint_cmd: BTreeMap<String, Segment<f64>>,
    /// Base pose and joints at the end of the last step, and their rates (linear and angular
    /// velocity of the base, world frame; joint rates).
    base: Isometry3<f64>,
    q: JointPositions,
    base_velocity: Vector3<f64>,
    base_omega: Vector3<f64>,
    q_rate: JointPositions,
}

impl Rig {
    pub fn new(
        name: String,
        root_link: String,
        joints: Vec<String>,
        links: Vec<(String, Option<usize>)>,
        fk: ForwardKinematics,
        script: Script,
        urdf: String,
    ) -> Rig {
        let (base, q) = script(0.0);
        Rig {
            name,
            root_link,
            joints,
            links,
            fk,
            script,
            urdf,
            base_cmd: None,
            joint_cmd: BTreeMap::new(),
            base,
            q,
            base_velocity: Vector3::zeros(),
            base_omega: Vector3::zeros(),
            q_rate: JointPositions::new(),
        }
    }

    /// True once any command has been received: the rig then drives its bodies itself.
    pub fn commanded(&self) -> bool {
        self.base_cmd.is_some() || !self.joint_cmd.is_empty()
    }

    /// Base pose at the end of the last step.
    pub fn base(&self) -> Isometry3<f64> {
        self.base
    }

    pub fn joint_positions(&self) -> &JointPositions {
        &self.q
    }

    /// Commands the base (root link) to `pose`, reached `span` s of simulated time after `now`
    /// (0: as soon as the speed limit allows).
    pub fn command_base(&mut self, pose: Isometry3<f64>, now: f64, span: f64) {
        self.base_cmd = Some(Segment {
            from: self.base,
            to: pose,
            start: now,
            span: span.max(0.0),
        });
    }

    /// Commands joint `name` to `position`, as [`Rig::command_base`].
    pub fn command_joint(&mut self, name: &str, position: f64, now: f64, span: f64) {
        let from = self.q.get(name).copied().unwrap_or(0.0);
        self.joint_cmd.insert(
            name.to_string(),
            Segment {
                from,
                to: position,
                start: now,
                span: span.max(0.0),
            },
        );
    }

    /// Back to the scene's script at time 0, commands forgotten (a reset).
    pub fn reset(&mut self) {
        self.base_cmd = None;
        self.joint_cmd.clear();
        let (base, q) = (self.script)(0.0);
        self.base = base;
        self.q = q;
        self.base_velocity = Vector3::zeros();
        self.base_omega = Vector3::zeros();
        self.q_rate.clear();
    }

    /// Sets the drive of this rig's kinematic bodies for the step from `t` to `t + dt`: commanded
    /// parts follow their targets, the rest its script. Without commands the bodies keep the
    /// drive the scene gave them, so a run with no input is the headless run.
    pub fn drive(&mut self, bodies: &mut [Body], t: f64, dt: f64, speed_limit: f64) -> DriveReport {
        let t_end = t + dt;
        let (script_base, script_q) = (self.script)(t_end);
        if !self.commanded() {
            self.track(script_base, script_q, dt);
            return DriveReport::default();
        }
        // The reference: interpolated targets for commanded parts, the script for the rest.
        let mut q = script_q;
        for (j, s) in &self.joint_cmd {
            let q0 = self.q.get(j).copied().unwrap_or(s.to);
            let r = s.from + (s.to - s.from) * s.fraction(t_end);
            let (rate, next) = follow(q0, self.q_rate.get(j).copied().unwrap_or(0.0), r, dt);
            self.q_rate.insert(j.clone(), rate);
            q.insert(j.clone(), next);
        }
        let base = match &self.base_cmd {
            Some(s) => {
                let r = interpolate(&s.from, &s.to, s.fraction(t_end));
                let mut v = self.base_velocity;
                let mut p = Vector3::zeros();
                for k in 0..3 {
                    let (rate, next) = follow(
                        self.base.translation.vector[k],
                        v[k],
                        r.translation.vector[k],
                        dt,
                    );
                    v[k] = rate;
                    p[k] = next;
                }
                let e = (r.rotation * self.base.rotation.inverse()).scaled_axis();
                let mut w = self.base_omega;
                for k in 0..3 {
                    w[k] = follow(0.0, w[k], e[k], dt).0;
                }
                self.base_velocity = v;
                self.base_omega = w;
                Isometry3::from_parts(
                    Translation3::from(p),
                    UnitQuaternion::from_scaled_axis(w * dt) * self.base.rotation,
                )
            }
            None => script_base,
        };
        let report = self.requested(t, dt, speed_limit);
        // The speed limit on the fastest link origin.
        let before = self.link_poses();
        let after: Vec<Isometry3<f64>> = (self.fk)(&q).iter().map(|p| base * p).collect();
        let fastest = before
            .iter()
            .zip(&after)
            .map(|(a, b)| (b.translation.vector - a.translation.vector).norm())
            .fold(
                (base.translation.vector - self.base.translation.vector).norm(),
                f64::max,
            );
        let (base, q) = if speed_limit > 0.0 && fastest > speed_limit * dt * (1.0 + 1e-9) {
            let f = speed_limit * dt / fastest;
            self.base_velocity *= f;
            self.base_omega *= f;
            for r in self.q_rate.values_mut() {
                *r *= f;
            }
            let q_f = q
                .iter()
                .map(|(k, v)| {
                    let v0 = self.q.get(k).copied().unwrap_or(*v);
                    (k.clone(), v0 + (v - v0) * f)
                })
                .collect();
            (interpolate(&self.base, &base, f), q_f)
        } else {
            (base, q)
        };
        let poses = (self.fk)(&q);
        for ((_, body), pose) in self.links.iter().zip(&poses) {
            if let Some(bi) = body {
                let b = &mut bodies[*bi];
                if b.kind == BodyKind::Kinematic {
                    b.drive = Drive::Target(base * pose);
                }
            }
        }
        // Parts that follow the script keep their rates current for a later switch.
        if self.base_cmd.is_none() {
            self.base_velocity = (base.translation.vector - self.base.translation.vector) / dt;
            self.base_omega = (base.rotation * self.base.rotation.inverse()).scaled_axis() / dt;
        }
        for (j, v) in &q {
            if !self.joint_cmd.contains_key(j) {
                let v0 = self.q.get(j).copied().unwrap_or(*v);
                self.q_rate.insert(j.clone(), (v - v0) / dt);
            }
        }
        self.base = base;
        self.q = q;
        report
    }

    /// Follows the script: pose and rates, so a command can take over without a jump.
    fn track(&mut self, base: Isometry3<f64>, q: JointPositions, dt: f64) {
        self.base_velocity = (base.translation.vector - self.base.translation.vector) / dt;
        self.base_omega = (base.rotation * self.base.rotation.inverse()).scaled_axis() / dt;
        for (j, v) in &q {
            let v0 = self.q.get(j).copied().unwrap_or(*v);
            self.q_rate.insert(j.clone(), (v - v0) / dt);
        }
        self.base = base;
        self.q = q;
    }

    /// The speed the commands ask for: each active segment's distance over its span (one step for
    /// a target due at once), fastest link origin. A segment is active from its first step until
    /// its span has passed; a target due at once is active for one step only.
    fn requested(&self, t: f64, dt: f64, speed_limit: f64) -> DriveReport {
        let active =
            |start: f64, span: f64| t + 1e-12 >= start && (t < start + span || t <= start + 1e-12);
        let mut out = DriveReport::default();
        let origins = |base: &Isometry3<f64>, q: &JointPositions| -> Vec<Vector3<f64>> {
            let mut v: Vec<Vector3<f64>> = (self.fk)(q)
                .iter()
                .map(|p| (base * p).translation.vector)
                .collect();
            v.push(base.translation.vector);
            v
        };
        let spread = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (y - x).norm())
                .fold(0.0, f64::max)
        };
        if let Some(s) = self.base_cmd.as_ref().filter(|s| active(s.start, s.span)) {
            let d = spread(&origins(&s.from, &self.q), &origins(&s.to, &self.q));
            out.requested_speed = d / s.span.max(dt);
            out.by_pose = true;
        }
        let mut from = self.q.clone();
        let mut to = self.q.clone();
        let mut span = f64::INFINITY;
        for (j, s) in self
            .joint_cmd
            .iter()
            .filter(|(_, s)| active(s.start, s.span))
        {
            from.insert(j.clone(), s.from);
            to.insert(j.clone(), s.to);
            span = span.min(s.span.max(dt));
        }
        if span.is_finite() {
            let v = spread(&origins(&self.base, &from), &origins(&self.base, &to)) / span;
            if v > out.requested_speed {
                out.requested_speed = v;
                out.by_pose = false;
            }
        }
        out.clamped = speed_limit > 0.0 && out.requested_speed > speed_limit;
        out
    }

    /// World pose of every rig link at the end of the last step.
    pub fn link_poses(&self) -> Vec<Isometry3<f64>> {
        (self.fk)(&self.q).iter().map(|p| self.base * p).collect()
    }
}

/// Linear interpolation of the translation and slerp of the rotation, `f` in [0, 1].
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, f: f64) -> Isometry3<f64> {
    let t = a.translation.vector.lerp(&b.translation.vector, f);
    let r: UnitQuaternion<f64> = a
        .rotation
        .try_slerp(&b.rotation, f, 1e-12)
        .unwrap_or(b.rotation);
    Isometry3::from_parts(Translation3::from(t), r)
}

/// One step of the critically damped follower of reference `r` from `x` with rate `v`
/// (semi-implicit Euler): returns the new rate and position.
fn follow(x: f64, v: f64, r: f64, dt: f64) -> (f64, f64) {
    let w = FOLLOW_OMEGA;
    let a = w * w * (r - x) - 2.0 * w * v;
    let v = v + a * dt;
    (v, x + v * dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn still_rig() -> Rig {
        let fk: ForwardKinematics = Arc::new(|_q: &JointPositions| vec![Isometry3::identity()]);
        let script: Script = Arc::new(|_t| (Isometry3::identity(), JointPositions::new()));
        Rig::new(
            "r".into(),
            "base".into(),
            vec![],
            vec![("base".into(), Some(0))],
            fk,
            script,
            String::new(),
        )
    }

    fn body() -> Vec<Body> {
        vec![Body::new(
            "base".into(),
            BodyKind::Kinematic,
            vec![Vector3::zeros()],
            Isometry3::identity(),
        )]
    }

    fn x_of(b: &Body) -> f64 {
        match &b.drive {
            Drive::Target(p) => p.translation.x,
            d => panic!("drive {d:?}"),
        }
    }

    #[test]
    fn a_jump_is_clamped_to_the_speed_limit() {
        let mut rig = still_rig();
        let mut bodies = body();
        rig.command_base(Isometry3::translation(1.0, 0.0, 0.0), 0.0, 0.0);
        let dt = 0.01;
        let r = rig.drive(&mut bodies, 0.0, dt, 2.0);
        assert!(r.clamped && r.by_pose);
        assert!((r.requested_speed - 100.0).abs() < 1e-9);
        let (mut t, mut x, mut peak) = (dt, x_of(&bodies[0]), 0.0f64);
        for _ in 0..300 {
            rig.drive(&mut bodies, t, dt, 2.0);
            let x1 = x_of(&bodies[0]);
            peak = peak.max((x1 - x) / dt);
            x = x1;
            t += dt;
        }
        assert!(peak <= 2.0 + 1e-9, "peak speed {peak}");
        assert!(peak > 1.9, "the limit is reached: {peak}");
        assert!((x - 1.0).abs() < 1e-4, "arrives: {x}");
    }

    #[test]
    fn targets_are_followed_without_velocity_jumps() {
        let mut rig = still_rig();
        let mut bodies = body();
        rig.command_base(Isometry3::translation(0.1, 0.0, 0.0), 0.0, 0.2);
        let dt = 0.002;
        let (mut t, mut x, mut v, mut worst_dv) = (0.0, 0.0, 0.0, 0.0f64);
        while t < 2.0 {
            let r = rig.drive(&mut bodies, t, dt, 2.0);
            assert!(!r.clamped);
            let x1 = x_of(&bodies[0]);
            let v1 = (x1 - x) / dt;
            worst_dv = worst_dv.max((v1 - v).abs());
            (x, v) = (x1, v1);
            t += dt;
        }
        // Acceleration bounded by ω²·(step of the reference) ≈ 100 · 0.1·dt/0.2 per step.
        assert!(worst_dv / dt < 10.0, "acceleration {} m/s²", worst_dv / dt);
        assert!((x - 0.1).abs() < 1e-5, "settles on the target: {x}");
    }

    #[test]
    fn without_commands_the_scene_drive_is_kept() {
        let mut rig = still_rig();
        let mut bodies = body();
        rig.drive(&mut bodies, 0.0, 0.01, 2.0);
        assert!(matches!(bodies[0].drive, Drive::Fixed));
    }
}
