//! The node's command line and parameters: every `--ros-args` form, params files (precedence,
//! `/**` and namespaces, nested maps), typing and range checks, each malformed input's error, and
//! the `fluid_node` binary's `--help` and exit codes.

use fluid_node::ros::args::{parse_command_line, Command, LogLevel, Remap, RosArgs};
use fluid_node::ros::param_table::{self, is_node_name, NODE_PREFIXES, PARAMS};
use fluid_node::ros::{
    from_command_line, help_text, ConfigError, Invocation, NodeConfig, ParamValue, Reliability,
    Source,
};
use fluid_node::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn v(s: &[&str]) -> Vec<String> {
    s.iter().map(|x| x.to_string()).collect()
}

fn ros(s: &[&str]) -> RosArgs {
    match parse_command_line(&v(s)).unwrap() {
        Command::Run(a) => a,
        other => panic!("expected Run, got {other:?}"),
    }
}

fn config(s: &[&str]) -> NodeConfig {
    NodeConfig::from_ros_args(&ros(s)).unwrap_or_else(|e| panic!("{s:?}: {e}"))
}

/// The error message of a command line that must fail (parsing or building the config).
fn error(s: &[&str]) -> String {
    match from_command_line(&v(s)) {
        Ok(x) => panic!("{s:?} should fail, got {x:?}"),
        Err(e) => e.to_string(),
    }
}

/// A params file with `text` in a fresh directory under the system temp dir.
fn params_file(text: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "fluid_node_args_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("params.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn has_override(c: &NodeConfig, key: &str, yaml: &str) -> bool {
    c.scene_overrides.iter().any(|(k, y)| k == key && y == yaml)
}

#[test]
fn node_args_every_form_parses() {
    let a = ros(&[
        "--ros-args",
        "-p",
        "cloud_rate:=10.0",
        "--param",
        "tf_rate:=20.0",
        "--params-file",
        "a.yaml",
        "-r",
        "points:=/fluid/points",
        "--remap",
        "/tf:=/sim/tf",
        "-r",
        "fluid_node:~/points:=cloud",
        "-r",
        "__node:=sim",
        "-r",
        "__ns:=/demo",
        "--log-level",
        "debug",
        "--log-level",
        "fluid_node:=warn",
        "--",
        // A second block, as rcl allows.
        "--ros-args",
        "-p",
        "fluid_node:cloud_decimation:=2",
        "--params-file",
        "b.yaml",
        "--disable-rosout-logs",
    ]);
    let names: Vec<&str> = a.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["cloud_rate", "tf_rate", "cloud_decimation"]);
    assert_eq!(a.params[0].value, ParamValue::Double(10.0));
    assert_eq!(a.params[2].node.as_deref(), Some("fluid_node"));
    assert_eq!(
        a.params_files,
        vec![PathBuf::from("a.yaml"), PathBuf::from("b.yaml")]
    );
    assert_eq!(
        a.remaps,
        vec![
            Remap {
                node: None,
                from: "points".into(),
                to: "/fluid/points".into()
            },
            Remap {
                node: None,
                from: "/tf".into(),
                to: "/sim/tf".into()
            },
            Remap {
                node: Some("fluid_node".into()),
                from: "~/points".into(),
                to: "cloud".into()
            },
        ]
    );
    assert_eq!(a.node_name.as_deref(), Some("sim"));
    assert_eq!(a.namespace.as_deref(), Some("/demo"));
    assert_eq!(a.fully_qualified_name(), "/demo/sim");
    assert_eq!(a.log_level, Some(LogLevel::Debug));
    assert_eq!(a.logger_levels, vec![("fluid_node".into(), LogLevel::Warn)]);
    assert_eq!(a.ignored, vec!["--disable-rosout-logs".to_string()]);

    // No arguments, an empty block and a trailing `--` are all fine.
    assert_eq!(ros(&[]), RosArgs::default());
    assert_eq!(ros(&["--ros-args"]), RosArgs::default());
    assert_eq!(ros(&["--ros-args", "--"]), RosArgs::default());
    assert_eq!(ros(&[]).fully_qualified_name(), "/fluid_node");

    // Help outside --ros-args; tool subcommands as the first argument.
    assert_eq!(parse_command_line(&v(&["-h"])).unwrap(), Command::Help);
    assert_eq!(parse_command_line(&v(&["--help"])).unwrap(), Command::Help);
    assert_eq!(
        parse_command_line(&v(&["--ros-args", "-p", "a:=1", "--", "--help"])).unwrap(),
        Command::Help
    );
    assert_eq!(
        parse_command_line(&v(&["bag", "recover", "bags/x"])).unwrap(),
        Command::Bag(v(&["recover", "bags/x"]))
    );
    assert_eq!(
        parse_command_line(&v(&["bag", "info", "bags/x"])).unwrap(),
        Command::Bag(v(&["info", "bags/x"]))
    );
    assert_eq!(
        parse_command_line(&v(&["render", "--out", "x.png"])).unwrap(),
        Command::Render(v(&["--out", "x.png"]))
    );
    assert!(matches!(
        from_command_line(&v(&["bag", "info", "x"])).unwrap(),
        Invocation::Bag(_)
    ));

    // A remap scoped to another node does not rename this one.
    let a = ros(&[
        "--ros-args",
        "-r",
        "other:__node:=x",
        "-r",
        "other:__ns:=/y",
    ]);
    assert_eq!(a.fully_qualified_name(), "/fluid_node");
    let a = ros(&["--ros-args", "-r", "fluid_node:__ns:=/y"]);
    assert_eq!(a.fully_qualified_name(), "/y/fluid_node");
}

#[test]
fn node_args_values_are_typed_as_yaml() {
    let a = ros(&[
        "--ros-args",
        "-p",
        "a:=1",
        "-p",
        "b:=1.0",
        "-p",
        "c:=true",
        "-p",
        "d:=[1,2]",
        "-p",
        "e:='x'",
        "-p",
        "f:=text",
        "-p",
        "g:=[a, b]",
        "-p",
        "h:=[1, 2.5]",
        "-p",
        "i:='1'",
        "-p",
        "j:=",
        "-p",
        "k:=[true, false]",
        "-p",
        "l:=-3e-2",
    ]);
    let vals: Vec<ParamValue> = a.params.into_iter().map(|p| p.value).collect();
    assert_eq!(
        vals,
        vec![
            ParamValue::Integer(1),
            ParamValue::Double(1.0),
            ParamValue::Bool(true),
            ParamValue::IntegerArray(vec![1, 2]),
            ParamValue::String("x".into()),
            ParamValue::String("text".into()),
            ParamValue::StringArray(vec!["a".into(), "b".into()]),
            ParamValue::DoubleArray(vec![1.0, 2.5]),
            ParamValue::String("1".into()),
            ParamValue::String(String::new()),
            ParamValue::BoolArray(vec![true, false]),
            ParamValue::Double(-0.03),
        ]
    );
}

/// Command lines that must keep their meaning: the cases of the node's first, hand-written parser.
#[test]
fn node_args_old_main_cases() {
    let c = config(&[
        "--ros-args",
        "-p",
        "scene:=x.yaml",
        "-p",
        "duration:=2",
        "-p",
        "fluid.viscosity:=0.3",
    ]);
    assert_eq!(c.scene.as_deref(), Some("x.yaml"));
    assert_eq!(c.duration, Some(2.0));
    assert_eq!(
        c.scene_overrides,
        vec![("fluid.viscosity".to_string(), "0.3".to_string())]
    );
    assert!(matches!(
        from_command_line(&v(&["--help"])).unwrap(),
        Invocation::Help
    ));
    assert!(error(&["--ros-args", "-p", "duration"]).contains("duration"));
    assert!(error(&["--ros-args", "-p", "duration:=-1"]).contains("≥ 0"));
    assert!(error(&["stray"]).contains("'stray'"));
}

#[test]
fn node_args_defaults_follow_the_issues() {
    let c = config(&[]);
    assert_eq!(c.scene, None);
    assert_eq!(c.duration, None);
    assert_eq!(c.duration_or(2.5), 2.5);
    assert_eq!(c.real_time_factor, 1.0);
    assert_eq!(c.threads, 0);
    assert_eq!(c.world_frame, "world");
    assert_eq!(c.cloud_rate, 30.0);
    assert_eq!(c.tf_rate, 50.0);
    assert_eq!(c.wrench_rate, 0.0);
    assert_eq!(c.cloud_decimation, 1);
    assert_eq!(c.pose_speed_limit, 2.0);
    assert!(c.publish_tf);
    assert!(c.record.enabled);
    assert!(
        c.record.path.starts_with("bags/fluid_node_") && c.record.path.len() == 35,
        "{}",
        c.record.path
    );
    assert!(c.record.topics.is_empty());
    assert_eq!(c.record.max_bytes, 0);
    assert_eq!(c.replay.bag, None);
    assert_eq!(c.replay.offset, 0.0);
    assert!(!c.foxglove.enabled);
    assert_eq!(c.foxglove.port, 8765);
    assert_eq!(c.foxglove.address, "127.0.0.1");
    assert_eq!(c.points_qos.reliability, Reliability::BestEffort);
    assert_eq!(c.points_qos.depth, 5);
    assert!(!c.use_sim_time);
    assert!(c.scene_overrides.is_empty());
    assert!(c.sources.is_empty());
}

#[test]
fn node_args_every_node_parameter_sets_its_field() {
    let c = config(&[
        "--ros-args",
        "-p",
        "scene:=config/dambreak2d.yaml",
        "-p",
        "duration:=0",
        "-p",
        "real_time_factor:=0",
        "-p",
        "threads:=2",
        "-p",
        "world_frame:=map",
        "-p",
        "cloud_rate:=10",
        "-p",
        "tf_rate:=25.5",
        "-p",
        "wrench_rate:=100",
        "-p",
        "wrench_lowpass_hz:=12.5",
        "-p",
        "cloud_decimation:=4",
        "-p",
        "pose_speed_limit:=0.5",
        "-p",
        "publish_tf:=false",
        "-p",
        "record.enabled:=false",
        "-p",
        "record.path:=bags/run1",
        "-p",
        "record.topics:=[/tf, /clock]",
        "-p",
        "record.max_bytes:=1000000",
        "-p",
        "replay.bag:=bags/run0",
        "-p",
        "replay.offset:=-1.5",
        "-p",
        "foxglove.enabled:=true",
        "-p",
        "foxglove.port:=9000",
        "-p",
        "foxglove.address:=0.0.0.0",
        "-p",
        "qos_overrides./fluid_node/points.publisher.reliability:=reliable",
        "-p",
        "qos_overrides./fluid_node/points.publisher.depth:=10",
        "-p",
        "use_sim_time:=false",
    ]);
    assert_eq!(c.scene.as_deref(), Some("config/dambreak2d.yaml"));
    assert_eq!(c.duration, Some(0.0));
    assert_eq!(c.real_time_factor, 0.0);
    assert_eq!(c.threads, 2);
    assert_eq!(c.world_frame, "map");
    assert_eq!(c.cloud_rate, 10.0);
    assert_eq!(c.tf_rate, 25.5);
    assert_eq!(c.wrench_rate, 100.0);
    assert_eq!(c.wrench_lowpass_hz, 12.5);
    assert_eq!(c.cloud_decimation, 4);
    assert_eq!(c.pose_speed_limit, 0.5);
    assert!(!c.publish_tf);
    assert!(!c.record.enabled);
    assert_eq!(c.record.path, "bags/run1");
    assert_eq!(
        c.record.topics,
        vec!["/tf".to_string(), "/clock".to_string()]
    );
    assert_eq!(c.record.max_bytes, 1_000_000);
    assert_eq!(c.replay.bag.as_deref(), Some("bags/run0"));
    assert_eq!(c.replay.offset, -1.5);
    assert!(c.foxglove.enabled);
    assert_eq!(c.foxglove.port, 9000);
    assert_eq!(c.foxglove.address, "0.0.0.0");
    assert_eq!(c.points_qos.reliability, Reliability::Reliable);
    assert_eq!(c.points_qos.depth, 10);
    assert!(c.scene_overrides.is_empty());
    assert_eq!(c.sources.len(), PARAMS.len());
    assert!(c.sources.iter().all(|(_, s)| *s == Source::CommandLine));
}

#[test]
fn node_args_integer_accepted_for_double() {
    let f = params_file("fluid_node:\n  ros__parameters:\n    tf_rate: 20\n    replay.offset: 3\n");
    let c = config(&[
        "--ros-args",
        "-p",
        "cloud_rate:=10",
        "-p",
        "duration:=2",
        "--params-file",
        s(&f),
    ]);
    assert_eq!(c.cloud_rate, 10.0);
    assert_eq!(c.duration, Some(2.0));
    assert_eq!(c.tf_rate, 20.0);
    assert_eq!(c.replay.offset, 3.0);
    // But not a double for an integer.
    assert!(error(&["--ros-args", "-p", "threads:=2.0"]).contains("expected an integer"));
}

#[test]
fn node_args_params_file_precedence() {
    let a = params_file(
        "fluid_node:\n  ros__parameters:\n    cloud_rate: 5.0\n    tf_rate: 7.0\n    fluid:\n      viscosity: 0.1\n",
    );
    let b = params_file("fluid_node:\n  ros__parameters:\n    cloud_rate: 6.0\n");
    // Later file wins.
    let c = config(&["--ros-args", "--params-file", s(&a), "--params-file", s(&b)]);
    assert_eq!(c.cloud_rate, 6.0);
    assert_eq!(c.tf_rate, 7.0);
    assert!(has_override(&c, "fluid.viscosity", "0.1"));
    assert_eq!(c.sources[0], ("cloud_rate".into(), Source::File(b.clone())));
    let c = config(&["--ros-args", "--params-file", s(&b), "--params-file", s(&a)]);
    assert_eq!(c.cloud_rate, 5.0);
    // -p wins over every file, wherever it stands on the command line.
    for argv in [
        vec![
            "--ros-args",
            "-p",
            "cloud_rate:=9.0",
            "--params-file",
            s(&a),
        ],
        vec![
            "--ros-args",
            "--params-file",
            s(&a),
            "-p",
            "cloud_rate:=9.0",
        ],
        vec![
            "--ros-args",
            "-p",
            "cloud_rate:=9.0",
            "--",
            "--ros-args",
            "--params-file",
            s(&a),
            "--params-file",
            s(&b),
        ],
    ] {
        let c = config(&argv);
        assert_eq!(c.cloud_rate, 9.0, "{argv:?}");
        assert_eq!(c.tf_rate, 7.0);
        assert!(c
            .sources
            .contains(&("cloud_rate".into(), Source::CommandLine)));
    }
    // Among -p rules the last wins; a scene override from a file is replaced by -p.
    let c = config(&[
        "--ros-args",
        "--params-file",
        s(&a),
        "-p",
        "cloud_rate:=1.0",
        "-p",
        "cloud_rate:=2.0",
        "-p",
        "fluid.viscosity:=0.3",
    ]);
    assert_eq!(c.cloud_rate, 2.0);
    assert_eq!(
        c.scene_overrides,
        vec![("fluid.viscosity".into(), "0.3".into())]
    );
    // Within one file the exact node key wins over `/**`, whatever their order.
    let w = params_file(
        "fluid_node:\n  ros__parameters:\n    cloud_rate: 3.0\n/**:\n  ros__parameters:\n    cloud_rate: 4.0\n    tf_rate: 8.0\n",
    );
    let c = config(&["--ros-args", "--params-file", s(&w)]);
    assert_eq!((c.cloud_rate, c.tf_rate), (3.0, 8.0));
}

#[test]
fn node_args_wildcards_and_namespaces() {
    let f = params_file(
        "\
/**:
  ros__parameters:
    tf_rate: 11.0
/x/fluid_node:
  ros__parameters:
    cloud_rate: 12.0
/x:
  other:
    ros__parameters:
      cloud_decimation: 3
fluid_node:
  ros__parameters:
    wrench_rate: 13.0
/**/other:
  ros__parameters:
    pose_speed_limit: 1.5
/*:
  ros__parameters:
    real_time_factor: 0.5
",
    );
    let f = s(&f);
    // Default name and namespace: /** , fluid_node and /* apply.
    let c = config(&["--ros-args", "--params-file", f]);
    assert_eq!(c.tf_rate, 11.0);
    assert_eq!(c.cloud_rate, 30.0);
    assert_eq!(c.wrench_rate, 13.0);
    assert_eq!(c.real_time_factor, 0.5);
    assert_eq!(c.cloud_decimation, 1);
    // -r __ns:=/x: /** still applies (the rcl#954 bug class), /x/fluid_node applies, the bare
    // `fluid_node` key (= /fluid_node) and `/*` (one token) do not.
    let c = config(&["--ros-args", "-r", "__ns:=/x", "--params-file", f]);
    assert_eq!(c.tf_rate, 11.0);
    assert_eq!(c.cloud_rate, 12.0);
    assert_eq!(c.wrench_rate, 0.0);
    assert_eq!(c.real_time_factor, 1.0);
    // -r __node:=other in /x: the nested `/x: other:` form and `/**/other` apply.
    let c = config(&[
        "--ros-args",
        "--params-file",
        f,
        "-r",
        "__node:=other",
        "-r",
        "__ns:=/x",
    ]);
    assert_eq!(c.tf_rate, 11.0);
    assert_eq!(c.cloud_decimation, 3);
    assert_eq!(c.pose_speed_limit, 1.5);
    assert_eq!(c.cloud_rate, 30.0);
    assert_eq!(c.wrench_rate, 0.0);
    // -r __node:=other at the root: `fluid_node` no longer applies, /** and /**/other do.
    let c = config(&["--ros-args", "--params-file", f, "-r", "__node:=other"]);
    assert_eq!(
        (
            c.tf_rate,
            c.wrench_rate,
            c.pose_speed_limit,
            c.real_time_factor
        ),
        (11.0, 0.0, 1.5, 0.5)
    );
    // Deeper namespace: only the ** patterns.
    let c = config(&["--ros-args", "--params-file", f, "-r", "__ns:=/a/b"]);
    assert_eq!((c.tf_rate, c.cloud_rate, c.wrench_rate), (11.0, 30.0, 0.0));
    // Node-scoped -p follows the node's original or new name.
    let c = config(&[
        "--ros-args",
        "-r",
        "__node:=sim",
        "-p",
        "sim:cloud_rate:=1.0",
        "-p",
        "fluid_node:tf_rate:=2.0",
        "-p",
        "nobody:wrench_rate:=3.0",
    ]);
    assert_eq!((c.cloud_rate, c.tf_rate, c.wrench_rate), (1.0, 2.0, 0.0));
    // QoS overrides by the resolved topic name are an alias of the fixed name.
    let c = config(&[
        "--ros-args",
        "-r",
        "__node:=sim",
        "-r",
        "__ns:=/x",
        "-p",
        "qos_overrides./x/sim/points.publisher.depth:=7",
        "-p",
        "qos_overrides./x/sim/points.publisher.reliability:=reliable",
    ]);
    assert_eq!(c.points_qos.depth, 7);
    assert_eq!(c.points_qos.reliability, Reliability::Reliable);
}

#[test]
fn node_args_nested_maps_are_dotted_names() {
    let f = params_file(
        "\
fluid_node:
  ros__parameters:
    record:
      enabled: false
      topics: [/tf]
    qos_overrides:
      /fluid_node/points:
        publisher:
          reliability: reliable
          depth: 3
    fluid: {viscosity: 0.3, xsph: 0.02}
    time:
      dt: 0.001
    gravity: [0, 0, -9.81]
",
    );
    let c = config(&["--ros-args", "--params-file", s(&f)]);
    assert!(!c.record.enabled);
    assert_eq!(c.record.topics, vec!["/tf".to_string()]);
    assert_eq!(c.points_qos.reliability, Reliability::Reliable);
    assert_eq!(c.points_qos.depth, 3);
    let keys: Vec<&str> = c.scene_overrides.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        ["fluid.viscosity", "fluid.xsph", "time.dt", "gravity"]
    );
    // The overrides are what the scene loader takes.
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("config/default.yaml"))
            .unwrap();
    let scene = Scene::from_yaml(&text, "default.yaml", &c.scene_overrides).unwrap();
    assert_eq!(scene.fluid.viscosity, 0.3);
    assert_eq!(scene.fluid.xsph, 0.02);
    assert_eq!(scene.time.dt, 0.001);
    assert_eq!(scene.gravity, vec![0.0, 0.0, -9.81]);
    // And a scene field the scene does not have is the scene loader's error, naming it.
    let c = config(&["--ros-args", "-p", "fluid.viscosityy:=1"]);
    let e = Scene::from_yaml(&text, "default.yaml", &c.scene_overrides).unwrap_err();
    assert!(e.to_string().contains("viscosityy"), "{e}");
}

#[test]
fn node_args_parameter_services_view() {
    let mut c = config(&[
        "--ros-args",
        "-p",
        "fluid.viscosity:=0.3",
        "-p",
        "threads:=2",
    ]);
    let list = c.parameters();
    assert_eq!(list.len(), PARAMS.len() + 1);
    for (p, e) in PARAMS.iter().zip(&list) {
        assert_eq!(e.name, p.name);
        assert_eq!(e.read_only, !p.runtime);
        assert!(e.description.contains(p.description));
    }
    let get = |c: &NodeConfig, n: &str| {
        c.parameters()
            .into_iter()
            .find(|e| e.name == n)
            .unwrap()
            .value
    };
    assert_eq!(get(&c, "threads"), ParamValue::Integer(2));
    assert_eq!(get(&c, "duration"), ParamValue::NotSet);
    assert_eq!(get(&c, "fluid.viscosity"), ParamValue::Double(0.3));
    assert!(list.last().unwrap().read_only);
    // Runtime-settable ones can be set, validated like start-up values; the others refuse.
    c.set("cloud_rate", ParamValue::Integer(15)).unwrap();
    assert_eq!(c.cloud_rate, 15.0);
    c.set("publish_tf", ParamValue::Bool(false)).unwrap();
    assert!(!c.publish_tf);
    let e = c
        .set("cloud_decimation", ParamValue::Integer(0))
        .unwrap_err();
    assert!(e.to_string().contains("cloud_decimation"), "{e}");
    assert_eq!(c.cloud_decimation, 1);
    let e = c.set("threads", ParamValue::Integer(4)).unwrap_err();
    assert!(e.to_string().contains("read-only"), "{e}");
    let e = c
        .set("fluid.viscosity", ParamValue::Double(1.0))
        .unwrap_err();
    assert!(e.to_string().contains("fluid.viscosity"), "{e}");
    let runtime: Vec<&str> = PARAMS
        .iter()
        .filter(|p| p.runtime)
        .map(|p| p.name)
        .collect();
    assert_eq!(
        runtime,
        [
            "real_time_factor",
            "cloud_rate",
            "tf_rate",
            "wrench_rate",
            "wrench_lowpass_hz",
            "cloud_decimation",
            "pose_speed_limit",
            "publish_tf"
        ]
    );
}

#[test]
fn node_args_malformed_inputs_name_the_culprit() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["--ros-args", "-p"], &["'-p'", "name:=value"]),
        (&["--ros-args", "--param"], &["'--param'"]),
        (
            &["--ros-args", "-p", "cloud_rate"],
            &["cloud_rate", "name:=value"],
        ),
        (
            &["--ros-args", "-p", "cloud_rate:=[1,"],
            &["cloud_rate", "YAML"],
        ),
        (
            &["--ros-args", "-p", "cloud_rate:={a: 1}"],
            &["cloud_rate", "map"],
        ),
        (&["--ros-args", "-p", "x:=[[1]]"], &["x:=[[1]]", "nested"]),
        (
            &["--ros-args", "-p", ":=1"],
            &["not a valid parameter name"],
        ),
        (&["--ros-args", "-p", "a..b:=1"], &["'a..b'"]),
        (
            &["--ros-args", "-r", "__node:=1bad"],
            &["'1bad'", "node name"],
        ),
        (
            &["--ros-args", "-r", "__node:=a__b"],
            &["'a__b'", "node name"],
        ),
        (
            &["--ros-args", "-r", "__ns:=demo"],
            &["'demo'", "namespace"],
        ),
        (
            &["--ros-args", "-r", "__ns:=/a//b"],
            &["'/a//b'", "namespace"],
        ),
        (&["--ros-args", "-r", "__ns:=/a/"], &["'/a/'", "namespace"]),
        (&["--ros-args", "-r", "points"], &["points", "from:=to"]),
        (&["--ros-args", "-r", "points:=/a b"], &["points:=/a b"]),
        (&["--ros-args", "-r"], &["'-r'"]),
        (&["--ros-args", "--params-file"], &["'--params-file'"]),
        (&["--ros-args", "--log-level", "loud"], &["loud", "debug"]),
        (&["--ros-args", "--log-level"], &["'--log-level'"]),
        (&["--ros-args", "--bogus"], &["'--bogus'"]),
        (&["stray"], &["'stray'", "--ros-args"]),
        (&["-p", "a:=1"], &["'-p'"]),
        (&["a:=1"], &["'a:=1'", "--ros-args"]),
        (&["--ros-args", "-p", "a:=1", "--", "extra"], &["'extra'"]),
        (
            &["--ros-args", "-p", "threads:=abc"],
            &["threads", "expected an integer", "abc"],
        ),
        (&["--ros-args", "-p", "threads:=-1"], &["threads", "≥ 0"]),
        (
            &["--ros-args", "-p", "publish_tf:=3"],
            &["publish_tf", "expected a bool"],
        ),
        (
            &["--ros-args", "-p", "world_frame:=1"],
            &["world_frame", "quote"],
        ),
        (
            &["--ros-args", "-p", "world_frame:=/world"],
            &["world_frame", "frame id"],
        ),
        (
            &["--ros-args", "-p", "cloud_rate:=-1.0"],
            &["cloud_rate", "≥ 0", "Hz"],
        ),
        (
            &["--ros-args", "-p", "cloud_rate:=.nan"],
            &["cloud_rate", "≥ 0"],
        ),
        (
            &["--ros-args", "-p", "cloud_decimation:=0"],
            &["cloud_decimation", "≥ 1"],
        ),
        (
            &["--ros-args", "-p", "pose_speed_limit:=0"],
            &["pose_speed_limit", "> 0"],
        ),
        (&["--ros-args", "-p", "duration:=-1"], &["duration", "≥ 0"]),
        (
            &["--ros-args", "-p", "foxglove.port:=65536"],
            &["foxglove.port", "from 0 to 65535"],
        ),
        (
            &["--ros-args", "-p", "foxglove.port:=-1"],
            &["foxglove.port", "from 0 to 65535"],
        ),
        (
            &["--ros-args", "-p", "foxglove.enabled:=1"],
            &["foxglove.enabled", "a bool"],
        ),
        (
            &["--ros-args", "-p", "foxglove.prot:=9000"],
            &["foxglove.prot", "foxglove.port"],
        ),
        (
            &["--ros-args", "-p", "record.topics:=/tf"],
            &["record.topics", "string array"],
        ),
        (
            &["--ros-args", "-p", "record.topics:=[1, 2]"],
            &["record.topics"],
        ),
        (
            &["--ros-args", "-p", "record.foo:=1"],
            &["record.foo", "record.enabled"],
        ),
        (
            &["--ros-args", "-p", "replay.speed:=2.0"],
            &["replay.speed", "replay.bag"],
        ),
        (
            &[
                "--ros-args",
                "-p",
                "qos_overrides./fluid_node/points.publisher.reliability:=fast",
            ],
            &["reliability", "reliable, best_effort", "'fast'"],
        ),
        (
            &[
                "--ros-args",
                "-p",
                "qos_overrides./fluid_node/points.publisher.depth:=0",
            ],
            &["depth", "≥ 1"],
        ),
        (
            &[
                "--ros-args",
                "-p",
                "qos_overrides./fluid_node/points.publisher.durability:=x",
            ],
            &["durability", "not a node parameter"],
        ),
        (
            &["--ros-args", "-p", "use_sim_time:=true"],
            &["use_sim_time", "owns /clock"],
        ),
        (
            &["--ros-args", "-p", "gravity:=[0, 'a']"],
            &["gravity", "one type"],
        ),
        (
            &["--ros-args", "-p", "x:=[true, 1]"],
            &["x:=[true, 1]", "one type"],
        ),
    ];
    for (argv, needles) in cases {
        let msg = error(argv);
        for n in *needles {
            assert!(msg.contains(n), "{argv:?}: '{msg}' should contain '{n}'");
        }
    }
    // Where a value came from is named: the command line or the file.
    assert!(error(&["--ros-args", "-p", "threads:=abc"]).contains("command line"));
    let f = params_file("fluid_node:\n  ros__parameters:\n    publish_tf: 3\n");
    let msg = error(&["--ros-args", "--params-file", s(&f)]);
    assert!(msg.contains("publish_tf") && msg.contains(s(&f)), "{msg}");
}

#[test]
fn node_args_params_file_errors_name_file_and_key() {
    let check = |text: Option<&str>, needles: &[&str]| {
        let path = match text {
            Some(t) => params_file(t),
            None => std::env::temp_dir().join("fluid_node_args_no_such_dir/missing.yaml"),
        };
        let msg = error(&["--ros-args", "--params-file", s(&path)]);
        assert!(msg.contains(s(&path)), "'{msg}' should name the file");
        for n in needles {
            assert!(msg.contains(n), "'{msg}' should contain '{n}'");
        }
    };
    check(None, &["cannot read"]);
    check(Some("fluid_node:\n  ros__parameters: [1, 2\n"), &["syntax"]);
    check(Some("fluid_node: ros__parameters:\n"), &["syntax"]);
    check(Some("- a\n- b\n"), &["node names"]);
    check(Some("fluid_node: 3\n"), &["fluid_node", "ros__parameters"]);
    check(Some("ros__parameters: {a: 1}\n"), &["under a node name"]);
    check(Some("fluid_node:\n  ros__parameters: 3\n"), &["fluid_node"]);
    check(
        Some("fluid_node:\n  ros__parameters:\n    record:\n      topics: [/tf, 3]\n"),
        &["record.topics", "one type"],
    );
    check(
        Some("fluid_node:\n  ros__parameters:\n    gravity: [[0, 1]]\n"),
        &["gravity", "nested"],
    );
    check(
        Some("fluid_node:\n  ros__parameters:\n    x: ~\n"),
        &["/fluid_node → x", "null"],
    );
    check(
        Some("bad-name:\n  ros__parameters: {a: 1}\n"),
        &["bad-name"],
    );
    check(
        Some("fluid_node:\n  ros__parameters:\n    threads: abc\n"),
        &["threads", "expected an integer"],
    );
    check(
        Some("/**:\n  ros__parameters:\n    use_sim_time: true\n"),
        &["use_sim_time", "owns /clock"],
    );
    // A file for other nodes only is fine, and so is an empty one.
    let f = params_file("other:\n  ros__parameters:\n    threads: abc\n");
    assert_eq!(config(&["--ros-args", "--params-file", s(&f)]).threads, 0);
    let f = params_file("");
    config(&["--ros-args", "--params-file", s(&f)]);
}

#[test]
fn node_args_use_sim_time_is_refused() {
    let msg = error(&["--ros-args", "-p", "use_sim_time:=true"]);
    assert!(
        msg.contains("use_sim_time") && msg.contains("/clock"),
        "{msg}"
    );
    assert!(!config(&["--ros-args", "-p", "use_sim_time:=false"]).use_sim_time);
    let e = NodeConfig::defaults()
        .set("use_sim_time", ParamValue::Bool(true))
        .unwrap_err();
    assert!(matches!(e, ConfigError::Invalid { .. }));
}

/// Every key path of a YAML value: `a`, `a.b`, `a.b.c` (maps only: lists of maps have no dotted
/// name).
fn key_paths(prefix: &str, v: &serde_yaml::Value, out: &mut Vec<String>) {
    if let serde_yaml::Value::Mapping(m) = v {
        for (k, v) in m {
            let k = match k {
                serde_yaml::Value::String(s) => s.clone(),
                other => serde_yaml::to_string(other).unwrap().trim().to_string(),
            };
            let p = if prefix.is_empty() {
                k
            } else {
                format!("{prefix}.{k}")
            };
            key_paths(&p, v, out);
            out.push(p);
        }
    }
}

/// Node parameters and scene keys share one namespace: no scene key (as written in config/, or
/// as the Scene struct serialises with every default filled in) takes a node parameter's name or
/// sits under a node prefix.
#[test]
fn node_args_no_scene_key_takes_a_node_parameter_name() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "scenes in {}", dir.display());
    let mut paths = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let raw: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
        key_paths("", &raw, &mut paths);
        let scene = Scene::load(f).unwrap_or_else(|e| panic!("{e}"));
        key_paths("", &serde_yaml::to_value(&scene).unwrap(), &mut paths);
    }
    paths.sort();
    paths.dedup();
    assert!(
        paths.iter().any(|p| p == "time.duration"),
        "walked {paths:?}"
    );
    assert!(paths.iter().any(|p| p == "solver.max_iterations"));
    for p in &paths {
        assert!(!is_node_name(p), "scene key '{p}' is a node parameter name");
        for prefix in NODE_PREFIXES {
            assert!(
                !p.starts_with(prefix) && p != prefix.trim_end_matches('.'),
                "scene key '{p}' is under the node prefix '{prefix}'"
            );
        }
        for spec in PARAMS {
            assert!(
                !spec.name.starts_with(&format!("{p}.")),
                "node parameter '{}' would sit under scene key '{p}'",
                spec.name
            );
        }
    }
}

#[test]
fn node_args_help_lists_every_parameter() {
    let h = help_text();
    for p in PARAMS {
        assert!(h.contains(p.name), "--help lacks {}", p.name);
        assert!(h.contains(p.description.split_whitespace().next().unwrap()));
    }
    for flag in [
        "--ros-args",
        "-p",
        "--params-file",
        "-r",
        "__node",
        "__ns",
        "--log-level",
    ] {
        assert!(h.contains(flag), "--help lacks {flag}");
    }
    assert!(h.contains("default: 30.0") && h.contains("Hz") && h.contains("runtime"));
    assert!(param_table::spec("cloud_rate").unwrap().runtime);
}

#[test]
fn node_args_binary_help_and_bad_argument() {
    let exe = env!("CARGO_BIN_EXE_fluid_node");
    let out = std::process::Command::new(exe)
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    for p in PARAMS {
        assert!(stdout.contains(p.name), "--help lacks {}", p.name);
    }
    for (argv, needle) in [
        (vec!["--bogus"], "'--bogus'"),
        (vec!["--ros-args", "-p", "threads:=abc"], "threads"),
        (vec!["--ros-args", "-p", "use_sim_time:=true"], "/clock"),
        (vec!["--ros-args", "-r", "__ns:=bad"], "'bad'"),
    ] {
        let out = std::process::Command::new(exe)
            .args(&argv)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{argv:?} should fail");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(stderr.contains(needle), "{argv:?}: {stderr}");
        assert!(
            stderr.lines().count() <= 2,
            "a clear message, no backtrace: {stderr}"
        );
    }
}
