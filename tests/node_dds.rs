//! The node on the DDS graph, checked by an independent client: a Python Cyclone DDS peer
//! (tests/peers/ros_peer.py) decodes ~/points, a wrench, /tf and /clock, commands the arm through
//! /joint_states and ~/base/pose, and sends bad input; SIGINT and SIGTERM must stop the node
//! cleanly within 2 s.
//!
//! Every DDS process runs inside one private network namespace (`unshare -n`, or `unshare -rn`
//! without root) with only loopback up, so no packet reaches a real network. The peer's Python is
//! the tests' own venv (tests/netns.rs makes it on first use).

use fluid_node::ros::msgs::{from_cdr, JointState, PoseStamped};
use std::path::Path;
use std::process::Command;

use crate::netns::{namespace_flags, peers_python};

const SCRIPT: &str = r#"
set -u
ip link set lo up
node="$1"; py="$2"; dir="$3"; log="$4"; bags="$5"
export CYCLONEDDS_URI="file://$dir/cyclonedds-loopback.xml"
unset ROS_LOCALHOST_ONLY ROS_AUTOMATIC_DISCOVERY_RANGE ROS_DOMAIN_ID
"$node" --ros-args --params-file "$dir/peer_params.yaml" -p record.path:="$bags/int" 2> "$log.int" &
pid=$!
timeout 150 "$py" "$dir/ros_peer.py"; echo "peer_exit=$?"
s=$(date +%s%N); kill -INT $pid; wait $pid; echo "sigint_exit=$?"; e=$(date +%s%N)
echo "sigint_ms=$(( (e - s) / 1000000 ))"
"$node" --ros-args --params-file "$dir/peer_params.yaml" -p record.path:="$bags/term" 2> "$log.term" &
pid=$!
sleep 4
s=$(date +%s%N); kill -TERM $pid; wait $pid; echo "sigterm_exit=$?"; e=$(date +%s%N)
echo "sigterm_ms=$(( (e - s) / 1000000 ))"
"#;

fn value(out: &str, key: &str) -> i64 {
    out.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no {key} in the output:\n{out}"))
}

#[test]
fn node_dds_interop_with_a_cyclone_peer_and_clean_signals() {
    let python = peers_python();
    let flags = namespace_flags();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peers");
    let log = std::env::temp_dir().join(format!("fluid_node_dds_{}", std::process::id()));
    let bags = crate::netns::scratch("dds_bags");
    let out = Command::new("unshare")
        .args([flags, "bash", "-c", SCRIPT, "bash"])
        .arg(env!("CARGO_BIN_EXE_fluid_node"))
        .arg(&python)
        .arg(&dir)
        .arg(&log)
        .arg(&bags)
        .output()
        .expect("run unshare");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let read = |suffix: &str| {
        std::fs::read_to_string(format!("{}.{suffix}", log.display())).unwrap_or_default()
    };
    let (int_log, term_log) = (read("int"), read("term"));
    let _ = std::fs::remove_file(format!("{}.int", log.display()));
    let _ = std::fs::remove_file(format!("{}.term", log.display()));
    eprintln!("{stdout}");
    let warnings: Vec<&str> = int_log.lines().filter(|l| l.contains("warning")).collect();
    eprintln!("node warnings:\n{}", warnings.join("\n"));
    assert_eq!(value(&stdout, "peer_exit"), 0, "peer checks failed");
    // Bad input: each case rejected with a warning naming the topic.
    for needle in [
        "/fluid_node/base/pose: a value is NaN",
        "/fluid_node/base/pose: frame_id 'map' is not the world frame 'world'",
        "/fluid_node/base/pose: orientation quaternion has norm 1.1",
        "/joint_states: no joint named 'no_such_joint'",
        "/joint_states: stamp 99.000000000 s is older than the last accepted 100.000000000 s",
        "/fluid_node/base/pose: commanded motion of",
    ] {
        assert!(
            int_log.contains(needle),
            "no warning '{needle}' in the node's log:\n{int_log}"
        );
    }
    assert_eq!(
        value(&stdout, "sigint_exit"),
        0,
        "exit code after SIGINT:\n{int_log}"
    );
    assert!(value(&stdout, "sigint_ms") < 2000, "SIGINT took too long");
    assert!(int_log.contains("stopped by signal"));
    assert_eq!(
        value(&stdout, "sigterm_exit"),
        0,
        "exit code after SIGTERM:\n{term_log}"
    );
    assert!(value(&stdout, "sigterm_ms") < 2000, "SIGTERM took too long");
    assert!(term_log.contains("stopped by signal"), "{term_log}");
    // The bags of both runs are complete, and the first holds every input the peer sent,
    // rejected ones included.
    let int = fluid_node::bag::read_messages(&bags.join("int")).expect("SIGINT bag reads");
    fluid_node::bag::read_messages(&bags.join("term")).expect("SIGTERM bag reads");
    assert!(bags.join("int/metadata.yaml").is_file() && bags.join("term/metadata.yaml").is_file());
    let joints: Vec<JointState> = int
        .iter()
        .filter(|m| m.topic == "/joint_states")
        .map(|m| from_cdr(&m.data).expect("a JointState"))
        .collect();
    assert!(
        joints
            .iter()
            .any(|j| j.name.iter().any(|n| n == "no_such_joint")),
        "the rejected joint state is recorded"
    );
    assert!(
        joints.iter().any(|j| j.header.stamp.sec == 99),
        "the out-of-order one too"
    );
    let poses: Vec<PoseStamped> = int
        .iter()
        .filter(|m| m.topic == "/fluid_node/base/pose")
        .map(|m| from_cdr(&m.data).expect("a PoseStamped"))
        .collect();
    assert!(poses.iter().any(|p| p.header.frame_id == "map"));
    assert!(poses.iter().any(|p| p.pose.position.x.is_nan()));
    let _ = std::fs::remove_dir_all(&bags);
}
