//! The node's parameters, each declared once in [`PARAMS`]: name, type, default, unit, range,
//! description, whether it may be set at runtime, and how it reads and writes its field of
//! [`NodeConfig`]. Validation ([`NodeConfig`]), `--help` ([`crate::ros::help_text`]), the ROS
//! parameter services ([`NodeConfig::parameters`], [`NodeConfig::set`]) and the loop's runtime
//! settings all read this one table, so they never disagree.
//!
//! Node parameters and scene fields share one namespace: any name that is not a node parameter
//! (and does not start with a node prefix, [`NODE_PREFIXES`]) is a dotted scene field, handed to
//! the scene loader as a `(dotted key, YAML text)` override, which validates it.

use crate::ros::args::{self, ArgsError, Command, RosArgs};
pub use crate::ros::param_spec::{ParamSpec, ParamType, Range};
use crate::ros::params::{ParamValue, ParamsError, ParamsFile, Source};
use ParamValue as V;

/// The `~/points` reliability override, named as rclcpp names QoS overrides.
pub const POINTS_RELIABILITY: &str = "qos_overrides./fluid_node/points.publisher.reliability";
/// The `~/points` history depth override, named as rclcpp names QoS overrides.
pub const POINTS_DEPTH: &str = "qos_overrides./fluid_node/points.publisher.depth";

/// Name prefixes owned by the node: a name under them that is not in [`PARAMS`] is an error, never
/// a scene field, and no scene key may start with them.
pub const NODE_PREFIXES: &[&str] = &["record.", "replay.", "foxglove.", "qos_overrides."];

/// Every node parameter. Names, types and defaults are contracts: launch files, params files and
/// recorded bags name them.
pub const PARAMS: &[ParamSpec<NodeConfig>] = &[
    ParamSpec {
        name: "scene",
        ty: ParamType::String,
        default: None,
        default_note: "the embedded config/default.yaml",
        unit: "",
        range: Range::Any,
        description: "scene file (YAML)",
        runtime: false,
        get: |c| opt_text(&c.scene),
        set: |c, v| c.scene = non_empty(v),
    },
    ParamSpec {
        name: "duration",
        ty: ParamType::Double,
        default: None,
        default_note: "the scene's time.duration",
        unit: "s",
        range: Range::AtLeast(0.0),
        description: "simulated time to run, 0 = until stopped; at its end the node finishes its \
                      outputs and exits 0",
        runtime: false,
        get: |c| c.duration.map_or(V::NotSet, V::Double),
        set: |c, v| c.duration = Some(float(&v)),
    },
    ParamSpec {
        name: "real_time_factor",
        ty: ParamType::Double,
        default: Some("1.0"),
        default_note: "paced to the wall clock",
        unit: "",
        range: Range::AtLeast(0.0),
        description: "simulated s per wall s: 1.0 = paced to the wall clock, 0 = as fast as \
                      possible",
        runtime: true,
        get: |c| V::Double(c.real_time_factor),
        set: |c, v| c.real_time_factor = float(&v),
    },
    ParamSpec {
        name: "threads",
        ty: ParamType::Integer,
        default: Some("0"),
        default_note: "all cores",
        unit: "",
        range: Range::AtLeast(0.0),
        description: "worker threads, 0 = all cores",
        runtime: false,
        get: |c| V::Integer(c.threads as i64),
        set: |c, v| c.threads = int(&v) as usize,
    },
    ParamSpec {
        name: "world_frame",
        ty: ParamType::String,
        default: Some("world"),
        default_note: "",
        unit: "",
        range: Range::FrameId,
        description: "frame_id of clouds and /tf parents; poses must be given in it",
        runtime: false,
        get: |c| V::String(c.world_frame.clone()),
        set: |c, v| c.world_frame = text(v),
    },
    ParamSpec {
        name: "cloud_rate",
        ty: ParamType::Double,
        default: Some("30.0"),
        default_note: "",
        unit: "Hz",
        range: Range::AtLeast(0.0),
        description: "~/points and ~/solid_points rate in simulated time, 0 = every step",
        runtime: true,
        get: |c| V::Double(c.cloud_rate),
        set: |c, v| c.cloud_rate = float(&v),
    },
    ParamSpec {
        name: "tf_rate",
        ty: ParamType::Double,
        default: Some("50.0"),
        default_note: "",
        unit: "Hz",
        range: Range::AtLeast(0.0),
        description: "/tf rate in simulated time, 0 = every step",
        runtime: true,
        get: |c| V::Double(c.tf_rate),
        set: |c, v| c.tf_rate = float(&v),
    },
    ParamSpec {
        name: "wrench_rate",
        ty: ParamType::Double,
        default: Some("0.0"),
        default_note: "every step",
        unit: "Hz",
        range: Range::AtLeast(0.0),
        description: "~/<link>/wrench rate in simulated time, 0 = every step",
        runtime: true,
        get: |c| V::Double(c.wrench_rate),
        set: |c, v| c.wrench_rate = float(&v),
    },
    ParamSpec {
        name: "wrench_lowpass_hz",
        ty: ParamType::Double,
        default: Some("0.0"),
        default_note: "off",
        unit: "Hz",
        range: Range::AtLeast(0.0),
        description: "cutoff of a second-order Butterworth low-pass on the published ~/<link>/wrench (lag about 0.225 / cutoff s), 0 = off",
        runtime: true,
        get: |c| V::Double(c.wrench_lowpass_hz),
        set: |c, v| c.wrench_lowpass_hz = float(&v),
    },
    ParamSpec {
        name: "cloud_decimation",
        ty: ParamType::Integer,
        default: Some("1"),
        default_note: "every particle",
        unit: "",
        range: Range::AtLeast(1.0),
        description: "publish every n-th fluid particle in ~/points",
        runtime: true,
        get: |c| V::Integer(c.cloud_decimation as i64),
        set: |c, v| c.cloud_decimation = int(&v) as usize,
    },
    ParamSpec {
        name: "pose_speed_limit",
        ty: ParamType::Double,
        default: Some("2.0"),
        default_note: "",
        unit: "m/s",
        range: Range::Above(0.0),
        description: "a commanded pose jump faster than this is clamped (the body moves toward \
                      the target at this speed)",
        runtime: true,
        get: |c| V::Double(c.pose_speed_limit),
        set: |c, v| c.pose_speed_limit = float(&v),
    },
    ParamSpec {
        name: "publish_tf",
        ty: ParamType::Bool,
        default: Some("true"),
        default_note: "",
        unit: "",
        range: Range::Any,
        description: "publish /tf for every body link",
        runtime: true,
        get: |c| V::Bool(c.publish_tf),
        set: |c, v| c.publish_tf = boolean(&v),
    },
    ParamSpec {
        name: "record.enabled",
        ty: ParamType::Bool,
        default: Some("true"),
        default_note: "",
        unit: "",
        range: Range::Any,
        description: "record a rosbag2 (MCAP) bag of inputs and outputs",
        runtime: false,
        get: |c| V::Bool(c.record.enabled),
        set: |c, v| c.record.enabled = boolean(&v),
    },
    ParamSpec {
        name: "record.path",
        ty: ParamType::String,
        default: None,
        default_note: "bags/fluid_node_YYYY_MM_DD-HH_MM_SS (UTC) under the working directory",
        unit: "",
        range: Range::Any,
        description: "rosbag2 directory to create; an existing directory is an error",
        runtime: false,
        get: |c| V::String(c.record.path.clone()),
        set: |c, v| {
            // Empty keeps the dated default.
            if let Some(t) = non_empty(v) {
                c.record.path = t;
            }
        },
    },
    ParamSpec {
        name: "record.topics",
        ty: ParamType::StringArray,
        default: Some("[]"),
        default_note: "empty = all topics",
        unit: "",
        range: Range::Any,
        description: "topics to record",
        runtime: false,
        get: |c| V::StringArray(c.record.topics.clone()),
        set: |c, v| c.record.topics = strings(v),
    },
    ParamSpec {
        name: "record.max_bytes",
        ty: ParamType::Integer,
        default: Some("0"),
        default_note: "no split",
        unit: "B",
        range: Range::AtLeast(0.0),
        description: "split the bag into <name>_1.mcap, ... at this size, as rosbag2 does; \
                      0 = never",
        runtime: false,
        get: |c| V::Integer(c.record.max_bytes as i64),
        set: |c, v| c.record.max_bytes = int(&v) as u64,
    },
    ParamSpec {
        name: "replay.bag",
        ty: ParamType::String,
        default: None,
        default_note: "none: no replay",
        unit: "",
        range: Range::Any,
        description: "rosbag2 directory whose /joint_states, ~/<link>/pose or /tf drive the \
                      kinematic bodies",
        runtime: false,
        get: |c| opt_text(&c.replay.bag),
        set: |c, v| c.replay.bag = non_empty(v),
    },
    ParamSpec {
        name: "replay.offset",
        ty: ParamType::Double,
        default: Some("0.0"),
        default_note: "",
        unit: "s",
        range: Range::Finite,
        description: "shifts the replayed bag: its first input message is simulated t = offset",
        runtime: false,
        get: |c| V::Double(c.replay.offset),
        set: |c, v| c.replay.offset = float(&v),
    },
    ParamSpec {
        name: "foxglove.enabled",
        ty: ParamType::Bool,
        default: Some("false"),
        default_note: "",
        unit: "",
        range: Range::Any,
        description: "also serve every output topic over the Foxglove WebSocket protocol (ros2msg \
                      schemas, the DDS CDR bytes), for the Foxglove app",
        runtime: false,
        get: |c| V::Bool(c.foxglove.enabled),
        set: |c, v| c.foxglove.enabled = boolean(&v),
    },
    ParamSpec {
        name: "foxglove.port",
        ty: ParamType::Integer,
        default: Some("8765"),
        default_note: "Foxglove's default",
        unit: "",
        range: Range::Between(0.0, 65535.0),
        description: "TCP port of the Foxglove WebSocket server, 0 = any free port (the node \
                      prints it)",
        runtime: false,
        get: |c| V::Integer(c.foxglove.port as i64),
        set: |c, v| c.foxglove.port = int(&v) as u16,
    },
    ParamSpec {
        name: "foxglove.address",
        ty: ParamType::String,
        default: Some("127.0.0.1"),
        default_note: "this machine only",
        unit: "",
        range: Range::Any,
        description: "address the Foxglove server binds; 0.0.0.0 serves every interface",
        runtime: false,
        get: |c| V::String(c.foxglove.address.clone()),
        set: |c, v| c.foxglove.address = text(v),
    },
    ParamSpec {
        name: POINTS_RELIABILITY,
        ty: ParamType::String,
        default: Some("best_effort"),
        default_note: "SensorDataQoS",
        unit: "",
        range: Range::OneOf(&["reliable", "best_effort"]),
        description: "~/points publisher reliability (reliable also reaches reliable \
                      subscribers such as RViz's default)",
        runtime: false,
        get: |c| V::String(c.points_qos.reliability.as_str().into()),
        set: |c, v| {
            c.points_qos.reliability = if text(v) == "reliable" {
                Reliability::Reliable
            } else {
                Reliability::BestEffort
            }
        },
    },
    ParamSpec {
        name: POINTS_DEPTH,
        ty: ParamType::Integer,
        default: Some("5"),
        default_note: "SensorDataQoS",
        unit: "",
        range: Range::AtLeast(1.0),
        description: "~/points publisher history depth (keep last)",
        runtime: false,
        get: |c| V::Integer(c.points_qos.depth as i64),
        set: |c, v| c.points_qos.depth = int(&v) as usize,
    },
    ParamSpec {
        name: "use_sim_time",
        ty: ParamType::Bool,
        default: Some("false"),
        default_note: "",
        unit: "",
        range: Range::FalseOnly,
        description: "built in; the node owns /clock, so only false is accepted",
        runtime: false,
        get: |c| V::Bool(c.use_sim_time),
        set: |c, v| c.use_sim_time = boolean(&v),
    },
];

/// The table row of a node parameter.
pub fn spec(name: &str) -> Option<&'static ParamSpec<NodeConfig>> {
    PARAMS.iter().find(|p| p.name == name)
}

/// Whether `name` belongs to the node (a parameter, or under a node prefix) rather than the scene.
pub fn is_node_name(name: &str) -> bool {
    spec(name).is_some() || NODE_PREFIXES.iter().any(|p| name.starts_with(p))
}

/// Reliability of a publisher.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reliability {
    Reliable,
    BestEffort,
}

impl Reliability {
    pub fn as_str(&self) -> &'static str {
        match self {
            Reliability::Reliable => "reliable",
            Reliability::BestEffort => "best_effort",
        }
    }
}

/// `record.*`.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordConfig {
    pub enabled: bool,
    /// The rosbag2 directory; the dated default is filled in at start.
    pub path: String,
    /// Empty = all topics.
    pub topics: Vec<String>,
    /// Bytes per file before a split; 0 = never.
    pub max_bytes: u64,
}

/// `replay.*`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayConfig {
    /// `None` = no replay.
    pub bag: Option<String>,
    /// s.
    pub offset: f64,
}

/// `foxglove.*`.
#[derive(Clone, Debug, PartialEq)]
pub struct FoxgloveConfig {
    pub enabled: bool,
    pub port: u16,
    pub address: String,
}

/// `qos_overrides./fluid_node/points.publisher.*`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointsQos {
    pub reliability: Reliability,
    pub depth: usize,
}

/// The typed, validated node configuration: every node parameter as a field, the ROS arguments,
/// and the scene overrides (every other name).
#[derive(Clone, Debug, PartialEq)]
pub struct NodeConfig {
    /// The parsed `--ros-args` (remaps, `__node`/`__ns`, log levels, params files).
    pub ros: RosArgs,
    /// Scene file; `None` = the embedded default scene.
    pub scene: Option<String>,
    /// s of simulated time; `None` = the scene's `time.duration` (see [`NodeConfig::duration_or`]);
    /// 0 = until stopped.
    pub duration: Option<f64>,
    /// 1.0 = paced to the wall clock, 0 = as fast as possible. Runtime.
    pub real_time_factor: f64,
    /// Worker threads, 0 = all cores.
    pub threads: usize,
    pub world_frame: String,
    /// Hz of simulated time, 0 = every step. Runtime.
    pub cloud_rate: f64,
    /// Hz of simulated time, 0 = every step. Runtime.
    pub tf_rate: f64,
    /// Hz of simulated time, 0 = every step. Runtime.
    pub wrench_rate: f64,
    /// Cutoff of the published wrench's low-pass, Hz, 0 = off. Runtime.
    pub wrench_lowpass_hz: f64,
    /// ≥ 1. Runtime.
    pub cloud_decimation: usize,
    /// m/s, > 0. Runtime.
    pub pose_speed_limit: f64,
    /// Runtime.
    pub publish_tf: bool,
    pub record: RecordConfig,
    pub replay: ReplayConfig,
    pub foxglove: FoxgloveConfig,
    pub points_qos: PointsQos,
    /// Always false (the node owns `/clock`).
    pub use_sim_time: bool,
    /// Every name that is not a node parameter: (dotted scene field, value as YAML text), for
    /// `Scene::from_yaml(text, file, &scene_overrides)`, in the order they were first given.
    pub scene_overrides: Vec<(String, String)>,
    /// Where each parameter that is not at its default was set (the last setting), in order.
    pub sources: Vec<(String, Source)>,
}

/// A parameter as the ROS parameter services show it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamEntry {
    pub name: String,
    pub value: ParamValue,
    pub description: String,
    pub read_only: bool,
    /// `None` for scene fields (their type is the scene's).
    pub ty: Option<ParamType>,
}

/// A configuration that cannot be built; messages name the parameter and where it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error(transparent)]
    Args(#[from] ArgsError),
    #[error(transparent)]
    Params(#[from] ParamsError),
    #[error("parameter '{name}' ({from}): {message}")]
    Invalid {
        name: String,
        from: Source,
        message: String,
    },
}

/// What `fluid_node` was asked to do, with the configuration built.
#[derive(Clone, Debug, PartialEq)]
pub enum Invocation {
    Run(Box<NodeConfig>),
    Help,
    Bag(Vec<String>),
    Render(Vec<String>),
}

/// Parses the arguments after the program name and, to run the node, builds its configuration.
pub fn from_command_line(argv: &[String]) -> Result<Invocation, ConfigError> {
    Ok(match args::parse_command_line(argv)? {
        Command::Run(a) => Invocation::Run(Box::new(NodeConfig::from_ros_args(&a)?)),
        Command::Help => Invocation::Help,
        Command::Bag(a) => Invocation::Bag(a),
        Command::Render(a) => Invocation::Render(a),
    })
}

/// The parameters that apply to this node, in the order they apply (later wins): each params file
/// in command-line order (within a file, wildcard sections before exact ones), then every `-p`
/// rule in command-line order, so `-p` wins over every file.
///
/// rcl itself folds `-p` and params files into one table in command-line order, and rclcpp then
/// applies matching node keys in unspecified order (an unordered map); this order is the
/// documented intent ("-p overrides", "later files win"), made deterministic.
pub fn resolve(args: &RosArgs) -> Result<Vec<(String, ParamValue, Source)>, ParamsError> {
    let fqn = args.fully_qualified_name();
    let mut out: Vec<(String, ParamValue, Source)> = Vec::new();
    let mut put = |name: String, value: ParamValue, src: Source| match out
        .iter_mut()
        .find(|(n, _, _)| *n == name)
    {
        Some(slot) => {
            slot.1 = value;
            slot.2 = src;
        }
        None => out.push((name, value, src)),
    };
    for path in &args.params_files {
        let file = ParamsFile::load(path)?;
        for (n, v) in file.params_for(&fqn) {
            put(n, v, Source::File(path.clone()));
        }
    }
    for rule in &args.params {
        if rule.node.as_deref().is_none_or(|n| args.scope_matches(n)) {
            put(rule.name.clone(), rule.value.clone(), Source::CommandLine);
        }
    }
    Ok(out)
}

impl NodeConfig {
    /// Every parameter at its table default (record.path: the dated default for now).
    pub fn defaults() -> NodeConfig {
        // Placeholders: every row with a default overwrites its field below; the rows whose
        // default is derived leave theirs empty (record.path: the dated name for now).
        let mut c = NodeConfig {
            ros: RosArgs::default(),
            scene: None,
            duration: None,
            real_time_factor: 0.0,
            threads: 0,
            world_frame: String::new(),
            cloud_rate: 0.0,
            tf_rate: 0.0,
            wrench_rate: 0.0,
            wrench_lowpass_hz: 0.0,
            cloud_decimation: 0,
            pose_speed_limit: 0.0,
            publish_tf: false,
            record: RecordConfig {
                enabled: false,
                path: default_record_path(std::time::SystemTime::now()),
                topics: Vec::new(),
                max_bytes: 0,
            },
            replay: ReplayConfig {
                bag: None,
                offset: 0.0,
            },
            foxglove: FoxgloveConfig {
                enabled: false,
                port: 0,
                address: String::new(),
            },
            points_qos: PointsQos {
                reliability: Reliability::BestEffort,
                depth: 0,
            },
            use_sim_time: false,
            scene_overrides: Vec::new(),
            sources: Vec::new(),
        };
        for p in PARAMS {
            if let Some(d) = p.default {
                let v = ParamValue::from_yaml_text(d).expect("table default is valid YAML");
                c.apply(p, v, &Source::Default)
                    .expect("table default passes its own checks");
            }
        }
        c
    }

    /// Builds the configuration from parsed ROS arguments: reads the params files, matches them
    /// to this node's name and namespace, applies `-p`, types and validates every node parameter,
    /// and passes every other name through as a scene override.
    pub fn from_ros_args(args: &RosArgs) -> Result<NodeConfig, ConfigError> {
        let mut c = NodeConfig::defaults();
        c.ros = args.clone();
        let fqn = args.fully_qualified_name();
        for (name, value, src) in resolve(args)? {
            let name = canonical_name(name, &fqn);
            match spec(&name) {
                Some(p) => c.apply(p, value, &src)?,
                None if is_node_name(&name) => {
                    let prefix = NODE_PREFIXES
                        .iter()
                        .find(|p| name.starts_with(*p))
                        .copied()
                        .unwrap_or("");
                    let known: Vec<&str> = PARAMS
                        .iter()
                        .map(|p| p.name)
                        .filter(|n| n.starts_with(prefix))
                        .collect();
                    return Err(ConfigError::Invalid {
                        name,
                        from: src,
                        message: format!(
                            "not a node parameter (under '{prefix}' there are: {})",
                            known.join(", ")
                        ),
                    });
                }
                None => {
                    if matches!(value, ParamValue::NotSet) {
                        continue;
                    }
                    c.scene_overrides.push((name.clone(), value.to_yaml_text()));
                    c.note_source(&name, src);
                }
            }
        }
        Ok(c)
    }

    /// `duration`, or the scene's `time.duration` when it was not given.
    pub fn duration_or(&self, scene_duration: f64) -> f64 {
        self.duration.unwrap_or(scene_duration)
    }

    fn note_source(&mut self, name: &str, src: Source) {
        if src == Source::Default {
            return;
        }
        match self.sources.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = src,
            None => self.sources.push((name.to_string(), src)),
        }
    }

    /// Sets a runtime-settable parameter (for `ros2 param set`), validated like a start-up value.
    /// Read-only parameters, scene fields and unknown names are refused.
    pub fn set(&mut self, name: &str, value: ParamValue) -> Result<(), ConfigError> {
        let invalid = |message: String| ConfigError::Invalid {
            name: name.to_string(),
            from: Source::Runtime,
            message,
        };
        let p = spec(name).ok_or_else(|| {
            invalid("not a node parameter (scene fields are read-only while running)".into())
        })?;
        if !p.runtime {
            return Err(invalid(
                "read-only: set it at start (-p or --params-file)".into(),
            ));
        }
        self.apply(p, value, &Source::Runtime)
    }

    /// The current value of a node parameter (`NotSet` for a derived default not yet known).
    pub fn value(&self, name: &str) -> Option<ParamValue> {
        spec(name).map(|p| (p.get)(self))
    }

    /// Every parameter for the ROS parameter services: the node parameters in table order with
    /// their current values, then the scene overrides given at start (read-only).
    pub fn parameters(&self) -> Vec<ParamEntry> {
        let mut out: Vec<ParamEntry> = PARAMS
            .iter()
            .map(|p| ParamEntry {
                name: p.name.to_string(),
                value: (p.get)(self),
                description: p.describe(),
                read_only: !p.runtime,
                ty: Some(p.ty),
            })
            .collect();
        for (k, v) in &self.scene_overrides {
            let value = ParamValue::from_yaml_text(v).unwrap_or(ParamValue::String(v.clone()));
            out.push(ParamEntry {
                name: k.clone(),
                value,
                description: "scene field, set at start".into(),
                read_only: true,
                ty: None,
            });
        }
        out
    }

    /// Types `value` for `p`, checks its range and stores it.
    fn apply(
        &mut self,
        p: &ParamSpec<NodeConfig>,
        value: ParamValue,
        src: &Source,
    ) -> Result<(), ConfigError> {
        let v = p.check(value).map_err(|message| ConfigError::Invalid {
            name: p.name.to_string(),
            from: src.clone(),
            message,
        })?;
        (p.set)(self, v);
        self.note_source(p.name, src.clone());
        Ok(())
    }
}

/// rclcpp names QoS overrides after the resolved topic: with `-r __node:=sim -r __ns:=/x` the
/// cloud is `/x/sim/points`, so `qos_overrides./x/sim/points.publisher.depth` is accepted as an
/// alias of the fixed name [`POINTS_DEPTH`] (likewise reliability).
fn canonical_name(name: String, fqn: &str) -> String {
    let Some(rest) = name
        .strip_prefix("qos_overrides.")
        .and_then(|r| r.strip_prefix(fqn))
        .and_then(|r| r.strip_prefix("/points.publisher."))
    else {
        return name;
    };
    match rest {
        "reliability" => POINTS_RELIABILITY.to_string(),
        "depth" => POINTS_DEPTH.to_string(),
        _ => name,
    }
}

/// The `--help` text: usage lines, the ROS arguments, and every parameter of the table with type,
/// default, unit, range, description and whether it is settable at runtime.
pub fn help_text() -> String {
    let mut s = String::from(
        "fluid_node: a particle fluid (PCISPH) for robots to interact with, as a ROS 2 node

usage:
  fluid_node [--ros-args ROS_ARGS... [--]]...
  fluid_node bag recover|info <dir>
  fluid_node render <bag>... --out <dir>   (see fluid_node render --help)
  fluid_node -h | --help

ROS arguments (several --ros-args blocks are allowed):
  -p, --param NAME:=VALUE     set a parameter; VALUE is YAML: 1 int, 1.0 double, true bool,
                              [1, 2] array, 'x' or text string; NODE:NAME:=VALUE scopes it
  --params-file FILE          ROS 2 params YAML (fluid_node: ros__parameters:, /**, /ns/node,
                              nested maps as dotted names); later files win, -p wins over files
  -r, --remap FROM:=TO        remap a topic or service (NODE:FROM:=TO for one node)
  -r __node:=NAME             rename the node (default fluid_node)
  -r __ns:=/NS                set the node's namespace (default /)
  --log-level LEVEL           debug, info, warn, error or fatal (or LOGGER:=LEVEL)

parameters (name, type, unit, range, runtime = settable with ros2 param set while running):
",
    );
    for p in PARAMS {
        s.push_str(&p.help_entry());
    }
    s.push_str(
        "  <scene field>                the field's type, read-only
      any other name is a scene field by dotted name, e.g. -p fluid.viscosity:=0.3
      (node parameters and scene keys share one namespace; read-only after start)
",
    );
    s
}

// Setters receive a value already of the row's type (`ParamSpec::check`), so the fallbacks of
// these readers are never taken.
fn text(v: ParamValue) -> String {
    match v {
        V::String(s) => s,
        _ => String::new(),
    }
}

/// A string, with the empty string meaning "none".
fn non_empty(v: ParamValue) -> Option<String> {
    Some(text(v)).filter(|s| !s.is_empty())
}

fn opt_text(s: &Option<String>) -> ParamValue {
    s.as_deref().map_or(V::NotSet, |x| V::String(x.to_string()))
}

fn float(v: &ParamValue) -> f64 {
    match v {
        V::Double(d) => *d,
        _ => 0.0,
    }
}

fn int(v: &ParamValue) -> i64 {
    match v {
        V::Integer(i) => *i,
        _ => 0,
    }
}

fn boolean(v: &ParamValue) -> bool {
    matches!(v, V::Bool(true))
}

fn strings(v: ParamValue) -> Vec<String> {
    match v {
        V::StringArray(a) => a,
        _ => Vec::new(),
    }
}

/// `bags/fluid_node_YYYY_MM_DD-HH_MM_SS` (UTC) for a start time, the rosbag2 naming.
pub fn default_record_path(now: std::time::SystemTime) -> String {
    let secs = now
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "bags/fluid_node_{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_their_own_checks_and_every_param_has_a_field() {
        let c = NodeConfig::defaults();
        for p in PARAMS {
            assert!(c.value(p.name).is_some(), "{} has no field", p.name);
        }
        assert_eq!(c.cloud_rate, 30.0);
        assert_eq!(c.points_qos.reliability, Reliability::BestEffort);
    }

    /// Each row's getter and setter reach the same field, and no other row's: a value other than
    /// the default set through one row reads back through it and leaves every other row as it was.
    #[test]
    fn each_row_reads_and_writes_its_own_field() {
        let base = NodeConfig::defaults();
        for p in PARAMS {
            let other = match ((p.get)(&base), p.range) {
                (V::Double(d), _) => V::Double(d + 1.5),
                (V::NotSet, _) if p.ty == ParamType::Double => V::Double(2.5),
                (V::Integer(i), _) => V::Integer(i + 2),
                (V::Bool(_), Range::FalseOnly) => continue,
                (V::Bool(b), _) => V::Bool(!b),
                (V::String(s), Range::OneOf(all)) => V::String(
                    all.iter()
                        .find(|a| **a != s)
                        .expect("two choices")
                        .to_string(),
                ),
                (_, _) if p.ty == ParamType::String => V::String("other_frame".into()),
                (_, _) if p.ty == ParamType::StringArray => V::StringArray(vec!["/tf".into()]),
                (v, _) => panic!("{}: no other value for {v:?}", p.name),
            };
            let mut c = base.clone();
            c.apply(p, other.clone(), &Source::CommandLine)
                .unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert_eq!((p.get)(&c), other, "{} reads back what it set", p.name);
            for q in PARAMS.iter().filter(|q| q.name != p.name) {
                assert_eq!(
                    (q.get)(&c),
                    (q.get)(&base),
                    "setting {} changed {}",
                    p.name,
                    q.name
                );
            }
        }
    }

    #[test]
    fn runtime_settings_are_checked_by_the_table() {
        let mut c = NodeConfig::defaults();
        assert!(c.set("cloud_rate", V::Integer(10)).is_ok());
        assert_eq!(c.cloud_rate, 10.0);
        assert!(c.set("cloud_rate", V::Double(-1.0)).is_err());
        assert!(c.set("cloud_decimation", V::Double(2.0)).is_err());
        assert!(c.set("pose_speed_limit", V::Double(0.0)).is_err());
        assert!(c.set("threads", V::Integer(2)).is_err(), "read-only");
        assert_eq!(c.cloud_rate, 10.0);
    }

    #[test]
    fn record_path_date() {
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_700_000_000);
        assert_eq!(
            default_record_path(t),
            "bags/fluid_node_2023_11_14-22_13_20"
        );
    }
}
