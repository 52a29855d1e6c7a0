//! The node's DDS side (ros2-client over RustDDS): the participant, the node with its parameter
//! services, and every publisher, subscription and service, with the QoS rclcpp nodes use for the
//! same topics.
//! The simulation loop owns a `Bridge` and calls it synchronously; only ros2-client's spinner
//! (parameter services, discovery) runs on a thread of its own.

use super::msgs::*;
use super::names::{split, NodeIdentity, Remap};
use super::record::RecTopic;
use anyhow::{anyhow, Context as _};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::dds::{Context, Node, Publisher, Server, ServiceMapping, Subscription};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Message, MessageTypeName, Name, NodeName, NodeOptions, ParameterValue, QosProfile,
    ServiceTypeName,
};
use std::net::Ipv4Addr;
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// How the node meets the DDS graph, from the environment as rcl reads it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Discovery {
    pub domain_id: u16,
    pub localhost_only: bool,
}

impl Discovery {
    /// `ROS_DOMAIN_ID` (default 0), `ROS_LOCALHOST_ONLY=1` (Humble) and
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` (Jazzy and later).
    pub fn from_env(get: impl Fn(&str) -> Option<String>) -> anyhow::Result<Discovery> {
        let domain_id = match get("ROS_DOMAIN_ID").filter(|s| !s.trim().is_empty()) {
            Some(s) => {
                let d: u16 = s.trim().parse().map_err(|_| {
                    anyhow!("ROS_DOMAIN_ID='{s}': expected an integer from 0 to 232")
                })?;
                if d > 232 {
                    return Err(anyhow!("ROS_DOMAIN_ID={d}: must be at most 232"));
                }
                d
            }
            None => 0,
        };
        let localhost_only = get("ROS_LOCALHOST_ONLY").is_some_and(|v| v.trim() == "1")
            || get("ROS_AUTOMATIC_DISCOVERY_RANGE")
                .is_some_and(|v| v.trim().eq_ignore_ascii_case("LOCALHOST"));
        Ok(Discovery {
            domain_id,
            localhost_only,
        })
    }
}

/// What the bridge creates.
pub struct BridgeOptions {
    pub identity: NodeIdentity,
    pub remaps: Vec<Remap>,
    pub discovery: Discovery,
    /// `~/points` and `~/solid_points`: reliable (else best effort) and depth.
    pub points_reliable: bool,
    pub points_depth: usize,
    /// Declared parameters and their values; `runtime` lists those that may be set while
    /// running (the others are refused by the validator).
    pub parameters: Vec<(String, ParameterValue)>,
    pub runtime: Vec<String>,
    /// Links with a wrench topic (every coupled link).
    pub wrench_links: Vec<String>,
    /// Pressure probes, by name: each has `~/probes/<name>/pressure`.
    pub probes: Vec<String>,
    /// Links with a pose command topic (kinematic rig roots).
    pub pose_links: Vec<String>,
    /// Links with a wrench command topic (dynamic links).
    pub wrench_cmd_links: Vec<String>,
}

/// The resolved names (remaps applied) of the node's fixed topics.
#[derive(Clone, Debug, Default)]
pub struct TopicNames {
    pub clock: String,
    pub points: String,
    pub solid_points: String,
    pub tf: String,
    pub tf_static: String,
    pub robot_description: String,
}

pub struct Bridge {
    pub node: Node,
    pub names: TopicNames,
    /// Every topic the node publishes or reads, with its type and offered QoS, for the recorder.
    pub topics: Vec<RecTopic>,
    pub clock: Publisher<Clock>,
    pub points: Publisher<PointCloud2>,
    pub solid_points: Publisher<PointCloud2>,
    pub tf: Publisher<TfMessage>,
    pub tf_static: Publisher<TfMessage>,
    pub robot_description: Publisher<StringMsg>,
    /// Per `wrench_links` entry: (resolved topic, publisher).
    pub wrenches: Vec<(String, Publisher<WrenchStamped>)>,
    /// Per probe, in `probes` order: (resolved topic, publisher).
    pub probes: Vec<(String, Publisher<FluidPressure>)>,
    pub joint_states: (String, Subscription<JointState>),
    pub poses: Vec<(String, Subscription<PoseStamped>)>,
    pub wrench_cmds: Vec<(String, Subscription<WrenchStamped>)>,
    pub reset: Server<TriggerRequest, TriggerResponse>,
    pub pause: Server<SetBoolRequest, TriggerResponse>,
    /// Parameters set at runtime through the parameter services, already validated.
    pub parameter_changes: Receiver<(String, ParameterValue)>,
    spinner: Option<std::thread::JoinHandle<()>>,
}

/// A parameter value as ros2-client declares it.
pub fn to_ros(v: &super::params::ParamValue) -> ParameterValue {
    use super::params::ParamValue as P;
    match v {
        P::NotSet => ParameterValue::NotSet,
        P::Bool(b) => ParameterValue::Boolean(*b),
        P::Integer(i) => ParameterValue::Integer(*i),
        P::Double(d) => ParameterValue::Double(*d),
        P::String(s) => ParameterValue::String(s.clone()),
        P::BoolArray(a) => ParameterValue::BooleanArray(a.clone()),
        P::IntegerArray(a) => ParameterValue::IntegerArray(a.clone()),
        P::DoubleArray(a) => ParameterValue::DoubleArray(a.clone()),
        P::StringArray(a) => ParameterValue::StringArray(a.clone()),
    }
}

/// A value set through the parameter services, as the node's parameters type it; `None` for a
/// byte array, which no node parameter takes.
pub fn from_ros(v: &ParameterValue) -> Option<super::params::ParamValue> {
    use super::params::ParamValue as P;
    Some(match v {
        ParameterValue::NotSet => P::NotSet,
        ParameterValue::Boolean(b) => P::Bool(*b),
        ParameterValue::Integer(i) => P::Integer(*i),
        ParameterValue::Double(d) => P::Double(*d),
        ParameterValue::String(s) => P::String(s.clone()),
        ParameterValue::ByteArray(_) => return None,
        ParameterValue::BooleanArray(a) => P::BoolArray(a.clone()),
        ParameterValue::IntegerArray(a) => P::IntegerArray(a.clone()),
        ParameterValue::DoubleArray(a) => P::DoubleArray(a.clone()),
        ParameterValue::StringArray(a) => P::StringArray(a.clone()),
    })
}

fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(10)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

fn best_effort(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

fn latched() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

fn name(full: &str) -> anyhow::Result<Name> {
    let (ns, base) = split(full);
    Name::new(&ns, &base).map_err(|e| anyhow!("topic name '{full}': {e:?}"))
}

impl Bridge {
    pub fn new(o: &BridgeOptions) -> anyhow::Result<Bridge> {
        let mut participant = DomainParticipantBuilder::new(o.discovery.domain_id);
        if o.discovery.localhost_only {
            participant = participant.with_only_networks([Ipv4Addr::LOCALHOST]);
        }
        let participant = participant
            .build()
            .map_err(|e| anyhow!("creating the DDS participant: {e:?}"))?;
        let context = Context::from_domain_participant(participant)
            .map_err(|e| anyhow!("creating the ROS 2 context: {e:?}"))?;
        let (tx, parameter_changes) = channel();
        let runtime = o.runtime.clone();
        // The validator also sees the declarations at creation: only later sets are refused.
        let started = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let started_in = std::sync::Arc::clone(&started);
        let mut options = NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(true)
            .parameter_validator(Box::new(move |name, value| {
                if name == "use_sim_time" {
                    return match value {
                        ParameterValue::Boolean(false) => Ok(()),
                        _ => Err(
                            "fluid_node publishes /clock itself: use_sim_time must stay false"
                                .into(),
                        ),
                    };
                }
                let running = started_in.load(std::sync::atomic::Ordering::Relaxed);
                if running && !runtime.iter().any(|r| r == name) {
                    return Err(format!(
                        "parameter '{name}' is read-only while running; set it at launch"
                    ));
                }
                Ok(())
            }))
            .parameter_set_action(Box::new(move |name, value| {
                let _ = tx.send((name.to_string(), value.clone()));
                Ok(())
            }));
        for (k, v) in &o.parameters {
            options = options.declare_parameter(k, v.clone());
        }
        let mut node = context
            .new_node(
                NodeName::new(&o.identity.namespace, &o.identity.name)
                    .map_err(|e| anyhow!("node name: {e:?}"))?,
                options,
            )
            .map_err(|e| anyhow!("creating node {}: {e:?}", o.identity.fqn()))?;

        started.store(true, std::sync::atomic::Ordering::Relaxed);
        let resolve = |n: &str| o.identity.resolve(n, &o.remaps);
        fn publisher<M: Message + serde::Serialize>(
            node: &mut Node,
            topic: &str,
            pkg: &str,
            ty: &str,
            qos: QosProfile,
        ) -> anyhow::Result<Publisher<M>> {
            let t = node
                .create_topic(&name(topic)?, MessageTypeName::new(pkg, ty), &qos)
                .map_err(|e| anyhow!("topic {topic}: {e:?}"))?;
            node.create_publisher(&t, Some(qos))
                .map_err(|e| anyhow!("publisher {topic}: {e:?}"))
        }
        fn subscription<M: Message + 'static>(
            node: &mut Node,
            topic: &str,
            pkg: &str,
            ty: &str,
            qos: QosProfile,
        ) -> anyhow::Result<Subscription<M>> {
            let t = node
                .create_topic(&name(topic)?, MessageTypeName::new(pkg, ty), &qos)
                .map_err(|e| anyhow!("topic {topic}: {e:?}"))?;
            node.create_subscription(&t, Some(qos))
                .map_err(|e| anyhow!("subscription {topic}: {e:?}"))
        }
        let mut topics: Vec<RecTopic> = Vec::new();
        let mut reg = |topic: &str, pkg: &str, ty: &str, reliable, latched, depth, output| {
            topics.push(RecTopic {
                name: topic.to_string(),
                type_name: format!("{pkg}/msg/{ty}"),
                reliable,
                transient_local: latched,
                depth,
                output,
            });
        };
        let names = TopicNames {
            clock: resolve("/clock"),
            points: resolve("~/points"),
            solid_points: resolve("~/solid_points"),
            tf: resolve("/tf"),
            tf_static: resolve("/tf_static"),
            robot_description: resolve("/robot_description"),
        };
        reg(
            &names.clock,
            "rosgraph_msgs",
            "Clock",
            true,
            false,
            10,
            true,
        );
        for t in [&names.points, &names.solid_points] {
            reg(
                t,
                "sensor_msgs",
                "PointCloud2",
                o.points_reliable,
                false,
                o.points_depth,
                true,
            );
        }
        reg(&names.tf, "tf2_msgs", "TFMessage", true, false, 100, true);
        reg(
            &names.tf_static,
            "tf2_msgs",
            "TFMessage",
            true,
            true,
            1,
            true,
        );
        reg(
            &names.robot_description,
            "std_msgs",
            "String",
            true,
            true,
            1,
            true,
        );
        let points_qos = if o.points_reliable {
            reliable(o.points_depth)
        } else {
            best_effort(o.points_depth)
        };
        let clock = publisher(
            &mut node,
            &names.clock,
            "rosgraph_msgs",
            "Clock",
            reliable(10),
        )?;
        let points = publisher(
            &mut node,
            &names.points,
            "sensor_msgs",
            "PointCloud2",
            points_qos.clone(),
        )?;
        let solid_points = publisher(
            &mut node,
            &names.solid_points,
            "sensor_msgs",
            "PointCloud2",
            points_qos,
        )?;
        let tf = publisher(&mut node, &names.tf, "tf2_msgs", "TFMessage", reliable(100))?;
        let tf_static = publisher(
            &mut node,
            &names.tf_static,
            "tf2_msgs",
            "TFMessage",
            latched(),
        )?;
        let robot_description = publisher(
            &mut node,
            &names.robot_description,
            "std_msgs",
            "String",
            latched(),
        )?;
        // One reliable output per link (its wrench) and per probe (its pressure).
        fn publishers<M: Message + serde::Serialize>(
            node: &mut Node,
            topics: Vec<String>,
            (pkg, ty): (&str, &str),
        ) -> anyhow::Result<Vec<(String, Publisher<M>)>> {
            topics
                .into_iter()
                .map(|t| {
                    let p = publisher(node, &t, pkg, ty, reliable(10))?;
                    Ok((t, p))
                })
                .collect()
        }
        let wrench_type = ("geometry_msgs", "WrenchStamped");
        let probe_type = ("sensor_msgs", "FluidPressure");
        let wrench_topics: Vec<String> = (o.wrench_links.iter())
            .map(|l| resolve(&format!("~/{l}/wrench")))
            .collect();
        let probe_topics: Vec<String> = (o.probes.iter())
            .map(|n| resolve(&format!("~/probes/{n}/pressure")))
            .collect();
        for (topics, (pkg, ty)) in [(&wrench_topics, wrench_type), (&probe_topics, probe_type)] {
            topics
                .iter()
                .for_each(|t| reg(t, pkg, ty, true, false, 10, true));
        }
        let wrenches = publishers(&mut node, wrench_topics, wrench_type)?;
        let probes = publishers(&mut node, probe_topics, probe_type)?;
        // Best-effort readers match both reliable and best-effort writers.
        let js_topic = resolve("/joint_states");
        // Inputs are recorded as received; a bag replays them reliably.
        reg(
            &js_topic,
            "sensor_msgs",
            "JointState",
            true,
            false,
            50,
            false,
        );
        let joint_states = (
            js_topic.clone(),
            subscription(
                &mut node,
                &js_topic,
                "sensor_msgs",
                "JointState",
                best_effort(50),
            )?,
        );
        let mut poses = Vec::new();
        for l in &o.pose_links {
            let topic = resolve(&format!("~/{l}/pose"));
            reg(
                &topic,
                "geometry_msgs",
                "PoseStamped",
                true,
                false,
                50,
                false,
            );
            let s = subscription(
                &mut node,
                &topic,
                "geometry_msgs",
                "PoseStamped",
                best_effort(50),
            )?;
            poses.push((topic, s));
        }
        let mut wrench_cmds = Vec::new();
        for l in &o.wrench_cmd_links {
            let topic = resolve(&format!("~/{l}/wrench_cmd"));
            reg(
                &topic,
                "geometry_msgs",
                "WrenchStamped",
                true,
                false,
                50,
                false,
            );
            let s = subscription(
                &mut node,
                &topic,
                "geometry_msgs",
                "WrenchStamped",
                best_effort(50),
            )?;
            wrench_cmds.push((topic, s));
        }
        let srv_qos = reliable(10);
        let reset = node
            .create_server::<TriggerRequest, TriggerResponse>(
                ServiceMapping::Enhanced,
                &name(&resolve("~/reset"))?,
                &ServiceTypeName::new("std_srvs", "Trigger"),
                srv_qos.clone(),
                srv_qos.clone(),
            )
            .map_err(|e| anyhow!("service ~/reset: {e:?}"))?;
        let pause = node
            .create_server::<SetBoolRequest, TriggerResponse>(
                ServiceMapping::Enhanced,
                &name(&resolve("~/pause"))?,
                &ServiceTypeName::new("std_srvs", "SetBool"),
                srv_qos.clone(),
                srv_qos,
            )
            .map_err(|e| anyhow!("service ~/pause: {e:?}"))?;
        let spinner = node.spinner().map_err(|e| anyhow!("node spinner: {e:?}"))?;
        let handle = std::thread::Builder::new()
            .name("ros2-spinner".into())
            .spawn(move || {
                if let Err(e) = smol::block_on(spinner.spin()) {
                    eprintln!("fluid_node: warning: ROS 2 spinner stopped: {e:?}");
                }
            })
            .context("starting the ROS 2 spinner thread")?;
        Ok(Bridge {
            node,
            names,
            topics,
            clock,
            points,
            solid_points,
            tf,
            tf_static,
            robot_description,
            wrenches,
            probes,
            joint_states,
            poses,
            wrench_cmds,
            reset,
            pause,
            parameter_changes,
            spinner: Some(handle),
        })
    }

    /// Stops the spinner thread (on shutdown).
    pub fn shutdown(&mut self) {
        self.node.stop_spinner();
        if let Some(h) = self.spinner.take() {
            // The spinner notices the stop within its poll interval; never wait on it long.
            let deadline = std::time::Instant::now() + Duration::from_millis(500);
            while !h.is_finished() && std::time::Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discovery_from_the_environment() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let d = Discovery::from_env(env(&[])).unwrap();
        assert_eq!(
            d,
            Discovery {
                domain_id: 0,
                localhost_only: false
            }
        );
        let d = Discovery::from_env(env(&[("ROS_DOMAIN_ID", "42"), ("ROS_LOCALHOST_ONLY", "1")]))
            .unwrap();
        assert_eq!(
            d,
            Discovery {
                domain_id: 42,
                localhost_only: true
            }
        );
        let d =
            Discovery::from_env(env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")])).unwrap();
        assert!(d.localhost_only);
        assert!(Discovery::from_env(env(&[("ROS_DOMAIN_ID", "x")])).is_err());
        assert!(Discovery::from_env(env(&[("ROS_DOMAIN_ID", "300")])).is_err());
    }
}
