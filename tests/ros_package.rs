//! The ament package's files, checked without a ROS install: package.xml (format 3, build type
//! ament_cargo, the interface packages the node speaks as exec_depend), the share/ install list in
//! Cargo.toml, the launch files (package and executable fluid_node, no remaps, `rviz:=` and
//! `params:=`) and the RViz config (a display of the right rviz_default_plugins class on each topic
//! the default scene publishes, with the publisher's QoS, and the default world_frame as the fixed
//! frame). tests/colcon_package.sh builds and installs the package with colcon for real.

use fluid_node::ros::names::NodeIdentity;
use fluid_node::ros::param_table::{PARAMS, POINTS_RELIABILITY};
use fluid_node::ros::{from_command_line, Invocation, NodeConfig};
use fluid_node::scene::{build_dim, embedded, Scene};
use serde_yaml::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    let p = repo().join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `xml` without its comments.
fn without_comments(xml: &str) -> String {
    let mut out = String::new();
    let mut rest = xml;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("-->").expect("a closed comment");
        rest = &rest[start + end + 3..];
    }
    out.push_str(rest);
    out
}

/// The text of every `<tag>text</tag>` in `xml`, in order.
fn element_texts(xml: &str, tag: &str) -> Vec<String> {
    let (open, close) = (format!("<{tag}>"), format!("</{tag}>"));
    let mut found = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find(&open) {
        let after = &rest[start + open.len()..];
        let end = after
            .find(&close)
            .unwrap_or_else(|| panic!("<{tag}> not closed"));
        found.push(after[..end].trim().to_string());
        rest = &after[end + close.len()..];
    }
    found
}

/// The default configuration the node runs with when given no arguments.
fn default_config() -> NodeConfig {
    match from_command_line(&[]).expect("no arguments are valid") {
        Invocation::Run(cfg) => *cfg,
        _ => panic!("no arguments run the node"),
    }
}

#[test]
fn package_xml_declares_an_ament_cargo_package() {
    let xml = without_comments(&read("package.xml"));
    assert!(
        xml.contains("<package format=\"3\">"),
        "package.xml is format 3"
    );
    assert_eq!(element_texts(&xml, "name"), [env!("CARGO_PKG_NAME")]);
    assert_eq!(element_texts(&xml, "version"), [env!("CARGO_PKG_VERSION")]);
    let export = element_texts(&xml, "export");
    assert_eq!(export.len(), 1, "one <export>");
    assert_eq!(element_texts(&export[0], "build_type"), ["ament_cargo"]);
    // The interfaces the node publishes, subscribes and serves, and launch_ros for the launch
    // files.
    let want: BTreeSet<&str> = [
        "sensor_msgs",
        "geometry_msgs",
        "tf2_msgs",
        "rosgraph_msgs",
        "std_msgs",
        "std_srvs",
        "rcl_interfaces",
        "launch_ros",
    ]
    .into();
    let deps = element_texts(&xml, "exec_depend");
    let got: BTreeSet<&str> = deps.iter().map(String::as_str).collect();
    assert_eq!(got, want, "exec_depend");
    assert_eq!(got.len(), deps.len(), "no exec_depend twice");
    assert!(xml.contains("<maintainer email=") && !element_texts(&xml, "license").is_empty());
}

/// The strings of Cargo.toml's `[package.metadata.ros] install_to_share = [...]`.
fn install_to_share() -> Vec<String> {
    let toml = read("Cargo.toml");
    let table = toml
        .split("\n[package.metadata.ros]\n")
        .nth(1)
        .expect("Cargo.toml has [package.metadata.ros]");
    let list = table
        .split("install_to_share = [")
        .nth(1)
        .expect("[package.metadata.ros] has install_to_share")
        .split(']')
        .next()
        .unwrap();
    list.lines()
        .map(|l| l.split('#').next().unwrap().trim().trim_end_matches(','))
        .filter(|l| !l.is_empty())
        .map(|l| l.trim_matches('"').to_string())
        .collect()
}

#[test]
fn cargo_metadata_installs_the_share_directory() {
    let entries = install_to_share();
    // cargo-ament-build copies each entry to share/fluid_node/<its last component>.
    let mut names = BTreeSet::new();
    for e in &entries {
        assert!(repo().join(e).exists(), "install_to_share entry {e} exists");
        let name = Path::new(e)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        assert!(
            names.insert(name.clone()),
            "two entries install to share/fluid_node/{name}"
        );
    }
    for dir in ["launch", "config", "rviz", "urdf/meshes"] {
        assert!(
            entries.iter().any(|e| e == dir),
            "install_to_share lists {dir}"
        );
    }
    // Every URDF lands directly in share/fluid_node/, where package://fluid_node/<file> resolves.
    for f in std::fs::read_dir(repo().join("urdf")).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|x| x == "urdf") {
            let rel = format!("urdf/{}", p.file_name().unwrap().to_string_lossy());
            assert!(entries.contains(&rel), "install_to_share lists {rel}");
        }
    }
}

/// Per `Node(...)` call in a Python launch file: its `package`, `executable` and keyword names,
/// read with Python's own parser.
fn python_launch_nodes(file: &Path) -> Vec<(String, String, Vec<String>)> {
    let script = r#"
import ast, sys
tree = ast.parse(open(sys.argv[1]).read(), sys.argv[1])
for node in ast.walk(tree):
    if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) == "Node":
        kw = {k.arg: k.value for k in node.keywords}
        text = lambda v: v.value if isinstance(v, ast.Constant) else "?"
        print(text(kw.get("package")), text(kw.get("executable")), ",".join(sorted(kw)))
"#;
    let out = Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(file)
        .output()
        .expect("python3 runs (a test prerequisite)");
    assert!(
        out.status.success(),
        "{}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split(' ').collect();
            (
                w[0].to_string(),
                w[1].to_string(),
                w[2].split(',').map(str::to_string).collect(),
            )
        })
        .collect()
}

#[test]
fn launch_files_start_the_installed_node_without_remaps() {
    let py = repo().join("launch/fluid_node.launch.py");
    let nodes = python_launch_nodes(&py);
    let main: Vec<_> = nodes.iter().filter(|n| n.0 == "fluid_node").collect();
    assert_eq!(
        main.len(),
        1,
        "one fluid_node Node in {}: {nodes:?}",
        py.display()
    );
    assert_eq!(main[0].1, "fluid_node");
    assert!(main[0].2.contains(&"parameters".to_string()));
    assert!(
        nodes.iter().all(|n| !n.2.iter().any(|k| k == "remappings")),
        "the launch files remap nothing, so the topics are the documented ones"
    );
    assert!(
        nodes
            .iter()
            .any(|n| n.0 == "rviz2" && n.1 == "rviz2" && n.2.contains(&"condition".to_string())),
        "rviz2 started on a condition: {nodes:?}"
    );
    let py_text = read("launch/fluid_node.launch.py");
    for needle in [
        "DeclareLaunchArgument(\n            \"params\"",
        "DeclareLaunchArgument(\n            \"rviz\"",
        "IfCondition(LaunchConfiguration(\"rviz\"))",
        "[share, \"rviz\", \"fluid_node.rviz\"]",
        "[share, \"launch\", \"fluid_node_params.yaml\"]",
    ] {
        assert!(
            py_text.contains(needle),
            "fluid_node.launch.py has {needle}"
        );
    }

    let xml = without_comments(&read("launch/fluid_node.launch.xml"));
    assert_eq!(
        xml.matches("<node pkg=\"fluid_node\" exec=\"fluid_node\"")
            .count(),
        1,
        "one <node pkg=\"fluid_node\" exec=\"fluid_node\"> in fluid_node.launch.xml"
    );
    assert!(
        !xml.contains("<remap"),
        "fluid_node.launch.xml remaps nothing"
    );
    for needle in [
        "<arg name=\"params\" default=\"$(find-pkg-share fluid_node)/launch/fluid_node_params.yaml\"",
        "<arg name=\"rviz\" default=\"false\"",
        "<param from=\"$(var params)\"/>",
        "<node pkg=\"rviz2\" exec=\"rviz2\" args=\"-d $(find-pkg-share fluid_node)/rviz/fluid_node.rviz\"",
        "if=\"$(var rviz)\"",
    ] {
        assert!(xml.contains(needle), "fluid_node.launch.xml has {needle}");
    }

    // The params file both pass is one the node accepts, and keeps the documented topic names.
    let params = repo().join("launch/fluid_node_params.yaml");
    let argv: Vec<String> = ["--ros-args", "--params-file", params.to_str().unwrap()]
        .iter()
        .map(|s| s.to_string())
        .collect();
    match from_command_line(&argv) {
        Ok(Invocation::Run(cfg)) => {
            assert_eq!(cfg.ros.fully_qualified_name(), "/fluid_node");
            assert!(cfg.ros.remaps.is_empty());
        }
        Ok(_) => panic!("the params file runs the node"),
        Err(e) => panic!("{}: {e}", params.display()),
    }
}

fn get<'a>(v: &'a Value, key: &str) -> &'a Value {
    v.get(key).unwrap_or_else(|| panic!("no '{key}' in {v:?}"))
}

fn text<'a>(v: &'a Value, key: &str) -> &'a str {
    get(v, key)
        .as_str()
        .unwrap_or_else(|| panic!("'{key}' is not a string in {v:?}"))
}

#[test]
fn rviz_config_shows_what_the_default_scene_publishes() {
    let rviz: Value = serde_yaml::from_str(&read("rviz/fluid_node.rviz")).expect("valid YAML");
    let manager = get(&rviz, "Visualization Manager");
    let world_frame = PARAMS
        .iter()
        .find(|p| p.name == "world_frame")
        .and_then(|p| p.default)
        .expect("world_frame has a default");
    assert_eq!(
        text(get(manager, "Global Options"), "Fixed Frame"),
        world_frame
    );
    let displays = get(manager, "Displays").as_sequence().expect("a list");
    let enabled = |d: &&Value| d.get("Enabled").and_then(Value::as_bool) == Some(true);
    let of_class = |class: &str| -> Vec<&Value> {
        displays
            .iter()
            .filter(|d| d.get("Class").and_then(Value::as_str) == Some(class))
            .filter(enabled)
            .collect()
    };
    let on_topic = |class: &str, topic: &str| -> &Value {
        let found: Vec<&Value> = of_class(class)
            .into_iter()
            .filter(|d| {
                let key = if class.ends_with("/RobotModel") {
                    "Description Topic"
                } else {
                    "Topic"
                };
                d.get(key)
                    .and_then(|t| t.get("Value"))
                    .and_then(Value::as_str)
                    == Some(topic)
            })
            .collect();
        assert_eq!(found.len(), 1, "one enabled {class} display on {topic}");
        found[0]
    };

    // What the node publishes on the default scene: its topics resolved as the bridge resolves
    // them (src/ros/bridge.rs), and a wrench topic per coupled link, as main.rs gives the bridge.
    let cfg = default_config();
    let me = NodeIdentity {
        name: cfg.ros.effective_node_name().to_string(),
        namespace: cfg.ros.effective_namespace().to_string(),
    };
    let dir = env!("CARGO_MANIFEST_DIR");
    let over = vec![("packages.fluid_node".to_string(), format!("'{dir}/urdf'"))];
    let scene = Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over).unwrap();
    let world = build_dim::<2>(&scene, "config/default.yaml").unwrap();
    let wrench_topics: Vec<String> = world
        .bodies
        .list
        .iter()
        .map(|b| me.expand(&format!("~/{}/wrench", b.name)))
        .collect();
    assert!(
        !wrench_topics.is_empty(),
        "the default scene has coupled links"
    );
    let points = me.expand("~/points");
    let solid_points = me.expand("~/solid_points");
    let robot_description = me.expand("/robot_description");

    // The clouds, with the publisher's default reliability (a reliable reader would not match).
    let points_reliability = PARAMS
        .iter()
        .find(|p| p.name == POINTS_RELIABILITY)
        .and_then(|p| p.default)
        .unwrap();
    assert_eq!(points_reliability, "best_effort");
    for topic in [&points, &solid_points] {
        let d = on_topic("rviz_default_plugins/PointCloud2", topic);
        assert_eq!(
            text(get(d, "Topic"), "Reliability Policy"),
            "Best Effort",
            "{topic}"
        );
    }
    let fluid = on_topic("rviz_default_plugins/PointCloud2", &points);
    assert_eq!(text(fluid, "Color Transformer"), "Intensity");
    assert_eq!(text(fluid, "Channel Name"), "vorticity");
    assert!(
        fluid_node::ros::cloud::fields()
            .iter()
            .any(|f| f.name == "vorticity"),
        "the cloud has a vorticity field"
    );

    assert_eq!(of_class("rviz_default_plugins/TF").len(), 1, "a TF display");

    let model = on_topic("rviz_default_plugins/RobotModel", &robot_description);
    assert_eq!(text(model, "Description Source"), "Topic");
    assert_eq!(
        text(get(model, "Description Topic"), "Durability Policy"),
        "Transient Local",
        "/robot_description is latched: a volatile reader misses it"
    );

    for topic in &wrench_topics {
        on_topic("rviz_default_plugins/Wrench", topic);
    }
    // And nothing on a topic the node does not publish.
    let wrenches: BTreeSet<&str> = of_class("rviz_default_plugins/Wrench")
        .iter()
        .map(|d| text(get(d, "Topic"), "Value"))
        .collect();
    let want: BTreeSet<&str> = wrench_topics.iter().map(String::as_str).collect();
    assert_eq!(
        wrenches, want,
        "a Wrench display per coupled link of the default scene"
    );
    assert_eq!(of_class("rviz_default_plugins/PointCloud2").len(), 2);
    assert_eq!(of_class("rviz_default_plugins/RobotModel").len(), 1);
}
