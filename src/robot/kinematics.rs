//! Forward kinematics: link poses from joint positions, walking the tree from the root.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::{Joint, JointKind, Robot};

impl Joint {
    /// The joint's position `q` (rad or m) clamped to its limits; fixed joints are always 0.
    pub fn clamp(&self, q: f64) -> f64 {
        match self.kind {
            JointKind::Fixed => 0.0,
            JointKind::Continuous => q,
            JointKind::Revolute { lower, upper } | JointKind::Prismatic { lower, upper } => {
                q.clamp(lower, upper)
            }
        }
    }

    /// Pose of the child link frame in the parent link frame at position `q` (clamped):
    /// `origin · motion(q)`, the motion a rotation by `q` about `axis` (revolute, continuous)
    /// or a translation by `q · axis` (prismatic), `axis` in the joint frame (URDF).
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        let q = self.clamp(q);
        let motion = match self.kind {
            JointKind::Fixed => Isometry3::identity(),
            JointKind::Revolute { .. } | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic { .. } => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
        };
        self.origin * motion
    }
}

impl Robot {
    /// Pose of every link (indexed as `links`) relative to the root link's frame, for joint
    /// positions given by name (rad or m; a missing joint is at 0). Limits of revolute and
    /// prismatic joints clamp; names that are no joint's are ignored.
    pub fn link_poses(&self, q: &BTreeMap<String, f64>) -> Vec<Isometry3<f64>> {
        let n = self.links.len();
        let mut parent_joint = vec![None; n];
        for (j, joint) in self.joints.iter().enumerate() {
            parent_joint[joint.child] = Some(j);
        }
        let mut pose: Vec<Option<Isometry3<f64>>> = vec![None; n];
        pose[self.root] = Some(Isometry3::identity());
        let mut chain = Vec::new();
        for start in 0..n {
            // Climb to the nearest link with a known pose, then come back down.
            let mut link = start;
            while pose[link].is_none() {
                match parent_joint[link].filter(|_| chain.len() <= n) {
                    Some(j) => {
                        chain.push(j);
                        link = self.joints[j].parent;
                    }
                    None => {
                        // Not for a loaded robot (one root, no cycles): a stray link or a cycle
                        // (hand-built robots) sits at the root.
                        pose[link] = Some(Isometry3::identity());
                    }
                }
            }
            let mut acc = pose[link].unwrap();
            while let Some(j) = chain.pop() {
                let joint = &self.joints[j];
                acc *= joint.transform(q.get(&joint.name).copied().unwrap_or(0.0));
                pose[joint.child] = Some(acc);
            }
        }
        pose.into_iter().map(|p| p.unwrap()).collect()
    }
}
