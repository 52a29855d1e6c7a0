//! Foxglove live (`foxglove.enabled`), checked by an independent client: a Python WebSocket client
//! written from the protocol's spec (tests/peers/foxglove_client.py, `websockets`) receives the
//! advertisements, subscribes, and decodes the cloud and a wrench with mcap-ros2-support's CDR
//! decoder built from the advertised `ros2msg` schema; each payload must be the very bytes the
//! node recorded (the DDS bytes). A client that subscribes and never reads must leave the node
//! stepping, with one warning, and so must a client killed mid-run; the node still stops at once.
//!
//! The node and the clients run inside one private network namespace (tests/netns.rs), the
//! server on its default address and port. Runs are tiny on purpose (the default scene at a
//! coarse spacing): the node tests share the test budget.

use crate::netns::{enter, peers_python, scratch};
use serde_json::Value;
use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const URL: &str = "ws://127.0.0.1:8765";

fn client_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peers/foxglove_client.py")
}

/// The node on the default scene at a coarse spacing, as fast as it goes, until stopped.
fn start_node(extra: &[&str]) -> Node {
    let mut args = vec![
        "--ros-args",
        "-p",
        "foxglove.enabled:=true",
        "-p",
        "fluid.spacing:=0.02",
        "-p",
        "duration:=0.0",
        "-p",
        "real_time_factor:=0.0",
    ];
    for e in extra {
        args.push("-p");
        args.push(e);
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluid_node"))
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fluid_node");
    let err = child.stderr.take().expect("stderr");
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&lines);
    std::thread::spawn(move || {
        for l in BufReader::new(err).lines().map_while(Result::ok) {
            sink.lock().unwrap().push(l);
        }
    });
    Node { child, lines }
}

struct Node {
    child: Child,
    lines: Arc<Mutex<Vec<String>>>,
}

impl Node {
    fn log(&self) -> String {
        self.lines.lock().unwrap().join("\n")
    }

    /// The step number of the latest progress line (`t = ... s  step N  ...`, once a wall second).
    fn last_step(&self) -> Option<u64> {
        self.lines.lock().unwrap().iter().rev().find_map(|l| {
            let rest = l.strip_prefix("t = ")?;
            let after = rest.split_once("  step ")?.1;
            after.split_whitespace().next()?.parse().ok()
        })
    }

    fn wait_for(&self, what: &str, timeout: Duration, done: impl Fn(&Node) -> bool) {
        let t0 = Instant::now();
        while !done(self) {
            assert!(
                t0.elapsed() < timeout,
                "{what}: not within {timeout:?}; the node's log:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// SIGINT; (exit code, stdout, the time it took to exit).
    fn stop(self) -> (Option<i32>, String, Duration) {
        let t0 = Instant::now();
        let pid = self.child.id().to_string();
        assert!(Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .expect("kill")
            .success());
        let out = self.child.wait_with_output().expect("wait for the node");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into(),
            t0.elapsed(),
        )
    }
}

/// The topics a layout file's panels read: the 3D panel's topic keys and the plot paths' topics.
fn layout_topics(layout: &Value) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (id, cfg) in layout["configById"].as_object().expect("configById") {
        if let Some(topics) = cfg["topics"].as_object() {
            out.extend(topics.keys().cloned());
        }
        if let Some(paths) = cfg["paths"].as_array() {
            for p in paths {
                let v = p["value"]
                    .as_str()
                    .unwrap_or_else(|| panic!("{id}: a path"));
                out.insert(v.split('.').next().unwrap().to_string());
            }
        }
    }
    out
}

#[test]
fn foxglove_client_decodes_the_cloud_and_a_wrench() {
    let python = peers_python();
    if !enter(
        "node_foxglove::foxglove_client_decodes_the_cloud_and_a_wrench",
        &[],
    ) {
        return;
    }
    let dir = scratch("foxglove_decode");
    let bag = dir.join("bag");
    let received = dir.join("received");
    let node = start_node(&[
        &format!("record.path:={}", bag.display()),
        "cloud_rate:=20.0",
    ]);
    let client = Command::new(&python)
        .arg(client_script())
        .args(["decode", URL])
        .arg(&received)
        .args([
            "/fluid_node/points:2",
            "/fluid_node/forearm/wrench:2",
            "/tf_static:1",
        ])
        .output()
        .expect("run foxglove_client.py");
    let node_log = node.log();
    let (code, stdout, _) = node.stop();
    let log = String::from_utf8_lossy(&client.stderr);
    assert!(
        client.status.success(),
        "the Foxglove client failed:\n{log}\n{}",
        String::from_utf8_lossy(&client.stdout)
    );
    assert_eq!(code, Some(0), "the node's exit:\n{stdout}");
    let v: Value = serde_json::from_str(
        &std::fs::read_to_string(received.join("received.json")).expect("received.json"),
    )
    .expect("JSON");
    // Every output topic is a channel (cdr, ros2msg, the ROS type); no input topic is.
    let channels: Vec<(String, String)> = v["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            assert_eq!(c["encoding"], "cdr", "{c}");
            assert_eq!(c["schemaEncoding"], "ros2msg", "{c}");
            (
                c["topic"].as_str().unwrap().to_string(),
                c["schemaName"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let expected: BTreeSet<(String, String)> = [
        ("/clock", "rosgraph_msgs/msg/Clock"),
        ("/fluid_node/points", "sensor_msgs/msg/PointCloud2"),
        ("/fluid_node/solid_points", "sensor_msgs/msg/PointCloud2"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/tf_static", "tf2_msgs/msg/TFMessage"),
        ("/robot_description", "std_msgs/msg/String"),
        ("/fluid_node/base/wrench", "geometry_msgs/msg/WrenchStamped"),
        (
            "/fluid_node/upper_arm/wrench",
            "geometry_msgs/msg/WrenchStamped",
        ),
        (
            "/fluid_node/forearm/wrench",
            "geometry_msgs/msg/WrenchStamped",
        ),
        (
            "/fluid_node/blade/wrench",
            "geometry_msgs/msg/WrenchStamped",
        ),
        (
            "/fluid_node/probes/floor/pressure",
            "sensor_msgs/msg/FluidPressure",
        ),
        (
            "/fluid_node/probes/forearm/pressure",
            "sensor_msgs/msg/FluidPressure",
        ),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    assert_eq!(
        channels.iter().cloned().collect::<BTreeSet<_>>(),
        expected,
        "the advertised channels"
    );
    assert_eq!(channels.len(), expected.len(), "one channel per topic");
    // The layout in docs/ reads topics the default scene publishes.
    let layout: Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/foxglove_layout.json"),
        )
        .expect("docs/foxglove_layout.json"),
    )
    .expect("the layout is JSON");
    let topics: BTreeSet<String> = channels.iter().map(|c| c.0.clone()).collect();
    let wanted = layout_topics(&layout);
    assert!(wanted.contains("/fluid_node/points"), "{wanted:?}");
    assert!(
        wanted.iter().any(|t| t.ends_with("/wrench")),
        "the layout plots a wrench: {wanted:?}"
    );
    for t in &wanted {
        assert!(topics.contains(t), "the layout reads {t}, not advertised");
    }
    // Decoded by the independent decoder: the cloud's width and fields, the wrench's frame.
    let fluid: u64 = node_log
        .lines()
        .find_map(|l| l.split_once("D, ")?.1.split_once(" fluid")?.0.parse().ok())
        .unwrap_or_else(|| panic!("no particle count in the node's log:\n{node_log}"));
    let messages = v["messages"].as_array().unwrap();
    let clouds: Vec<&Value> = messages
        .iter()
        .filter(|m| m["topic"] == "/fluid_node/points")
        .collect();
    assert!(clouds.len() >= 2);
    for c in &clouds {
        assert_eq!(c["height"], 1);
        assert_eq!(c["point_step"], 32);
        assert_eq!(c["frame_id"], "world");
        let width = c["width"].as_u64().unwrap();
        assert_eq!(width, fluid, "the cloud holds every fluid particle");
        assert_eq!(c["data_bytes"].as_u64(), Some(width * 32));
        let fields: Vec<(String, u64, u64, u64)> = c["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f[0].as_str().unwrap().to_string(),
                    f[1].as_u64().unwrap(),
                    f[2].as_u64().unwrap(),
                    f[3].as_u64().unwrap(),
                )
            })
            .collect();
        let names = [
            "x",
            "y",
            "z",
            "speed",
            "vorticity",
            "density",
            "lifetime",
            "kind",
        ];
        let want: Vec<(String, u64, u64, u64)> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.to_string(), 4 * i as u64, if i < 7 { 7 } else { 6 }, 1))
            .collect();
        assert_eq!(fields, want, "the cloud's fields");
    }
    let wrenches: Vec<&Value> = messages
        .iter()
        .filter(|m| m["topic"] == "/fluid_node/forearm/wrench")
        .collect();
    assert!(wrenches.len() >= 2);
    for w in &wrenches {
        assert_eq!(w["frame_id"], "forearm");
        assert!(w["force"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f.as_f64().unwrap().is_finite()));
    }
    // /tf_static went out once, at the start, before the client subscribed: it is sent on
    // subscription, as transient local on DDS.
    let tf_static = messages
        .iter()
        .find(|m| m["topic"] == "/tf_static")
        .expect("/tf_static");
    assert!(
        tf_static["child_frames"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "tank"),
        "{tf_static}"
    );
    // The same bytes as in the bag (which are the DDS bytes), at the same log time.
    let recorded = fluid_node::bag::read_messages(&bag).expect("the bag reads");
    for m in messages {
        let topic = m["topic"].as_str().unwrap();
        let payload = std::fs::read(received.join(m["file"].as_str().unwrap())).unwrap();
        let log_time = m["log_time"].as_u64().unwrap();
        let same = recorded
            .iter()
            .find(|r| r.topic == topic && r.log_time == log_time)
            .unwrap_or_else(|| panic!("{topic} at {log_time} ns is not in the bag"));
        assert!(
            same.data == payload,
            "{topic} at {log_time} ns: the Foxglove payload differs from the recorded bytes"
        );
        if let Some(stamp) = m["stamp_ns"].as_u64() {
            assert_eq!(stamp, log_time, "{topic}: log time is the header stamp");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn foxglove_client_that_never_reads_leaves_the_node_stepping() {
    let python = peers_python();
    if !enter(
        "node_foxglove::foxglove_client_that_never_reads_leaves_the_node_stepping",
        &[],
    ) {
        return;
    }
    // Clouds every step: a stalled client's socket and queue fill within a fraction of a second.
    let node = start_node(&["record.enabled:=false", "cloud_rate:=0.0"]);
    let mut client = Command::new(&python)
        .arg(client_script())
        .args(["stall", URL, "120"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run foxglove_client.py stall");
    let out = client.stdout.take().unwrap();
    let said = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&said);
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            sink.lock().unwrap().push(l);
        }
    });
    let t0 = Instant::now();
    while !said
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.starts_with("stall subscribed"))
    {
        if let Some(status) = client.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut client.stderr.take().unwrap(), &mut err).unwrap();
            panic!("the stalling client exited ({status}):\n{err}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the client did not subscribe within 60 s:\n{}",
            node.log()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let warning = "a Foxglove client reads slower than the node publishes";
    node.wait_for("the slow-client warning", Duration::from_secs(30), |n| {
        n.log().contains(warning)
    });
    // Steps go on while the client holds its full socket open.
    node.wait_for("a progress line", Duration::from_secs(10), |n| {
        n.last_step().is_some()
    });
    let before = node.last_step().unwrap();
    node.wait_for(
        "50 more steps with the client stalled",
        Duration::from_secs(20),
        |n| n.last_step().is_some_and(|s| s >= before + 50),
    );
    // A client that vanishes (killed, its socket closed by the kernel) changes nothing either.
    client.kill().expect("kill the client");
    client.wait().unwrap();
    let after_kill = node.last_step().unwrap();
    node.wait_for(
        "50 more steps after the client was killed",
        Duration::from_secs(20),
        |n| n.last_step().is_some_and(|s| s >= after_kill + 50),
    );
    let log = node.log();
    let (code, stdout, took) = node.stop();
    assert_eq!(code, Some(0), "the node's exit:\n{log}\n{stdout}");
    assert!(took < Duration::from_secs(3), "SIGINT took {took:?}");
    assert_eq!(
        log.matches(warning).count(),
        1,
        "the slow-client warning is said once:\n{log}"
    );
    assert!(log.contains("a Foxglove client connected"), "{log}");
    assert!(
        stdout.contains("foxglove: median"),
        "the Foxglove timer line:\n{stdout}"
    );
}
