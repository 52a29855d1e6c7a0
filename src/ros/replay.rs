//! Replay as input: a bag's `/joint_states`, `~/<link>/pose`, `~/<link>/wrench_cmd`
//! and `/tf` become the same input messages DDS would deliver, each due at a simulated time.
//!
//! Timing: the bag's first input message is simulated t = `replay.offset`; every later one keeps
//! its log-time spacing. The rules of [`super::inputs`] apply unchanged, so a replayed command is
//! accepted or rejected exactly as the live one was.
//!
//! `/tf` drives a kinematic rig's root link when its `child_frame_id` is that link (a bag recorded
//! from a real robot often has only /tf and /joint_states). Where the bag also has pose commands
//! for a link, those win and its /tf entries are ignored: in the node's own bags /tf is an output.

use super::msgs::{from_cdr, JointState, PoseStamped, TfMessage, WrenchStamped};
use crate::bag::read_messages;
use anyhow::{anyhow, bail};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::Path;

/// One input message as the loop applies it. Indices are into the bridge's pose and wrench
/// command topic lists.
#[derive(Clone, Debug)]
pub enum Input {
    Joint(JointState),
    Pose(usize, PoseStamped),
    WrenchCmd(usize, WrenchStamped),
}

/// The topics the node reads, resolved (remaps applied) as the bridge created them.
pub struct InputTopics<'a> {
    pub joint_states: &'a str,
    pub poses: &'a [String],
    pub wrench_cmds: &'a [String],
    pub tf: &'a str,
    /// Per pose topic: the link it commands (a `child_frame_id` in /tf).
    pub pose_links: &'a [String],
}

pub struct Replay {
    queue: VecDeque<(f64, String, Input)>,
    /// Per topic: how many messages it replays (for the start-up line).
    pub counts: BTreeMap<String, usize>,
}

impl Replay {
    pub fn load(path: &Path, offset: f64, topics: &InputTopics) -> anyhow::Result<Replay> {
        let messages =
            read_messages(path).map_err(|e| anyhow!("replay.bag {}: {e:#}", path.display()))?;
        let mut in_bag = BTreeSet::new();
        for m in &messages {
            in_bag.insert(m.topic.as_str());
        }
        // Links whose pose commands are in the bag take no /tf.
        let tf_links: BTreeMap<&str, usize> = topics
            .pose_links
            .iter()
            .enumerate()
            .filter(|(k, _)| !in_bag.contains(topics.poses[*k].as_str()))
            .map(|(k, l)| (l.as_str(), k))
            .collect();
        let bad = |topic: &str, ty: &str| {
            anyhow!(
                "replay.bag {}: a message on {topic} does not decode as {ty}",
                path.display()
            )
        };
        let mut picked: Vec<(u64, String, Input)> = Vec::new();
        for m in &messages {
            let topic = m.topic.as_str();
            if topic == topics.joint_states {
                let js: JointState =
                    from_cdr(&m.data).ok_or_else(|| bad(topic, "sensor_msgs/msg/JointState"))?;
                picked.push((m.log_time, m.topic.clone(), Input::Joint(js)));
            } else if let Some(k) = topics.poses.iter().position(|t| t == topic) {
                let p: PoseStamped =
                    from_cdr(&m.data).ok_or_else(|| bad(topic, "geometry_msgs/msg/PoseStamped"))?;
                picked.push((m.log_time, m.topic.clone(), Input::Pose(k, p)));
            } else if let Some(k) = topics.wrench_cmds.iter().position(|t| t == topic) {
                let w: WrenchStamped = from_cdr(&m.data)
                    .ok_or_else(|| bad(topic, "geometry_msgs/msg/WrenchStamped"))?;
                picked.push((m.log_time, m.topic.clone(), Input::WrenchCmd(k, w)));
            } else if topic == topics.tf && !tf_links.is_empty() {
                let tf: TfMessage =
                    from_cdr(&m.data).ok_or_else(|| bad(topic, "tf2_msgs/msg/TFMessage"))?;
                for t in tf.transforms {
                    if let Some(&k) = tf_links.get(t.child_frame_id.trim_start_matches('/')) {
                        let pose = PoseStamped {
                            header: t.header,
                            pose: super::msgs::Pose {
                                position: super::msgs::Point {
                                    x: t.transform.translation.x,
                                    y: t.transform.translation.y,
                                    z: t.transform.translation.z,
                                },
                                orientation: t.transform.rotation,
                            },
                        };
                        picked.push((m.log_time, m.topic.clone(), Input::Pose(k, pose)));
                    }
                }
            }
        }
        let Some(first) = picked.first().map(|p| p.0) else {
            let mut wanted = vec![topics.joint_states.to_string(), topics.tf.to_string()];
            wanted.extend(topics.poses.iter().cloned());
            wanted.extend(topics.wrench_cmds.iter().cloned());
            bail!(
                "replay.bag {}: no input for this scene: none of {} (topics in the bag: {})",
                path.display(),
                wanted.join(", "),
                in_bag.into_iter().collect::<Vec<_>>().join(", ")
            );
        };
        let mut counts = BTreeMap::new();
        let queue = picked
            .into_iter()
            .map(|(log, topic, input)| {
                *counts.entry(topic.clone()).or_insert(0) += 1;
                (offset + (log - first) as f64 * 1e-9, topic, input)
            })
            .collect();
        Ok(Replay { queue, counts })
    }

    /// The messages due at or before simulated time `t`, in bag order.
    pub fn due(&mut self, t: f64) -> Vec<(String, Input)> {
        let mut out = Vec::new();
        while self.queue.front().is_some_and(|m| m.0 <= t + 1e-12) {
            let (_, topic, input) = self.queue.pop_front().expect("front exists");
            out.push((topic, input));
        }
        out
    }

    pub fn remaining(&self) -> usize {
        self.queue.len()
    }
}
