//! A rig: one robot of the scene, the kinematic chain that poses its links. It turns a base pose
//! and joint positions, scripted by the scene or commanded from outside (topics, a bag), into
//! the pose each kinematic link body reaches at the end of the step.
//!
//! Commands are targets, not teleports: consecutive targets are joined by linear interpolation
//! over the spacing of their stamps, and no link is moved faster than a speed limit, so a
//! dropped message or a pose jump cannot push a body through the fluid in one step (bodies
//! that jump are, with bodies overlapping fluid, what makes particle fluids explode).

use super::bodies::{Body, BodyKind, Drive};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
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

/// What a command did to the motion in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveReport {
    /// The commanded motion was slowed to the speed limit this step.
    pub clamped: bool,
    /// The speed the command asked for, m/s (fastest link origin).
    pub requested_speed: f64,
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
    /// Base pose and joints at the end of the last step.
    base: Isometry3<f64>,
    q: JointPositions,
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
    }

    /// Sets the drive of this rig's kinematic bodies for the step from `t` to `t + dt`: commanded
    /// parts follow their targets, the rest its script. Without commands the bodies keep the
    /// drive the scene gave them, so a run with no input is the headless run.
    pub fn drive(&mut self, bodies: &mut [Body], t: f64, dt: f64, speed_limit: f64) -> DriveReport {
        let t_end = t + dt;
        if !self.commanded() {
            let (base, q) = (self.script)(t_end);
            self.base = base;
            self.q = q;
            return DriveReport::default();
        }
        let (script_base, mut q) = (self.script)(t_end);
        let base = match &self.base_cmd {
            Some(s) => {
                let f = s.fraction(t_end);
                interpolate(&s.from, &s.to, f)
            }
            None => script_base,
        };
        for (j, s) in &self.joint_cmd {
            let f = s.fraction(t_end);
            q.insert(j.clone(), s.from + (s.to - s.from) * f);
        }
        // The fastest link origin over the step sets how much of it the limit allows.
        let before = (self.fk)(&self.q);
        let after = (self.fk)(&q);
        let mut fastest: f64 = (base.translation.vector - self.base.translation.vector).norm();
        for (a, b) in before.iter().zip(&after) {
            let pa = self.base * a.translation.vector;
            let pb = base * b.translation.vector;
            fastest = fastest.max((pb - pa).norm());
        }
        let requested_speed = fastest / dt;
        let mut report = DriveReport {
            clamped: false,
            requested_speed,
        };
        let (base, q) = if speed_limit > 0.0 && requested_speed > speed_limit * (1.0 + 1e-9) {
            report.clamped = true;
            let f = speed_limit / requested_speed;
            let base_f = interpolate(&self.base, &base, f);
            let q_f: JointPositions = q
                .iter()
                .map(|(k, v)| {
                    let v0 = self.q.get(k).copied().unwrap_or(*v);
                    (k.clone(), v0 + (v - v0) * f)
                })
                .collect();
            // Commands continue from where the body is, so a clamped move resumes next step.
            if let Some(s) = &mut self.base_cmd {
                if s.fraction(t_end) >= 1.0 {
                    s.from = base_f;
                    s.start = t_end;
                    s.span = 0.0;
                }
            }
            for (j, s) in &mut self.joint_cmd {
                if s.fraction(t_end) >= 1.0 {
                    s.from = q_f.get(j).copied().unwrap_or(s.from);
                    s.start = t_end;
                    s.span = 0.0;
                }
            }
            (base_f, q_f)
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
        self.base = base;
        self.q = q;
        report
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
        let target = Isometry3::translation(1.0, 0.0, 0.0);
        rig.command_base(target, 0.0, 0.0);
        let dt = 0.01;
        let r = rig.drive(&mut bodies, 0.0, dt, 2.0);
        assert!(r.clamped);
        assert!((r.requested_speed - 100.0).abs() < 1e-9);
        assert!((x_of(&bodies[0]) - 0.02).abs() < 1e-12);
        // It keeps going at the limit and arrives after 0.5 s.
        let mut t = dt;
        for _ in 0..60 {
            rig.drive(&mut bodies, t, dt, 2.0);
            t += dt;
        }
        assert!((x_of(&bodies[0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn targets_are_interpolated_over_the_stamp_spacing() {
        let mut rig = still_rig();
        let mut bodies = body();
        rig.command_base(Isometry3::translation(0.1, 0.0, 0.0), 0.0, 0.2);
        let r = rig.drive(&mut bodies, 0.0, 0.1, 2.0);
        assert!(!r.clamped);
        assert!((x_of(&bodies[0]) - 0.05).abs() < 1e-12);
        rig.drive(&mut bodies, 0.1, 0.1, 2.0);
        assert!((x_of(&bodies[0]) - 0.1).abs() < 1e-12);
        rig.drive(&mut bodies, 0.2, 0.1, 2.0);
        assert!((x_of(&bodies[0]) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn without_commands_the_scene_drive_is_kept() {
        let mut rig = still_rig();
        let mut bodies = body();
        rig.drive(&mut bodies, 0.0, 0.01, 2.0);
        assert!(matches!(bodies[0].drive, Drive::Fixed));
    }
}
