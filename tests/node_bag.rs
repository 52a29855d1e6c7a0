//! The node's bags, checked by independent readers: Python `mcap` + `mcap-ros2-support` and
//! `rosbags` (tests/peers/read_bag.py) decode every message of a recorded bag, split in parts,
//! after SIGINT and after kill -9 plus `fluid_node bag recover`; a replayed bag gives the same
//! output bag for one and two threads; an unwritable path is a clear error.
//!
//! The node speaks DDS, so each test runs inside a private network namespace (tests/netns.rs).
//! Runs are short and coarse on purpose: the node tests share 1.5 minutes of the test budget.

use crate::netns::{enter, peers_python, scratch};
use fluid_node::bag::{read_messages, BagMessage, BagWriter, Provenance, Qos, TopicSpec};
use fluid_node::ros::msgs::{from_cdr, to_cdr, Header, JointState, TfMessage, Time};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn node() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fluid_node"))
}

/// `--ros-args` for a light run of the default scene.
fn ros_args(extra: &[String]) -> Vec<String> {
    let mut a: Vec<String> = ["--ros-args", "-p", "cloud_rate:=10.0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for e in extra {
        a.push("-p".into());
        a.push(e.clone());
    }
    a
}

/// A node started with its stderr lines collected as (arrival time, line).
struct Running {
    child: Child,
    lines: Arc<Mutex<Vec<(Instant, String)>>>,
    reader: std::thread::JoinHandle<()>,
}

fn start(args: &[String]) -> Running {
    let mut child = node()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fluid_node");
    let err = child.stderr.take().expect("stderr");
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&lines);
    let reader = std::thread::spawn(move || {
        for l in BufReader::new(err).lines().map_while(Result::ok) {
            sink.lock().unwrap().push((Instant::now(), l));
        }
    });
    Running {
        child,
        lines,
        reader,
    }
}

impl Running {
    /// Waits until a stderr line contains `needle`.
    fn wait_for(&self, needle: &str, timeout: Duration) -> Instant {
        let t0 = Instant::now();
        loop {
            if let Some((t, _)) = self
                .lines
                .lock()
                .unwrap()
                .iter()
                .find(|(_, l)| l.contains(needle))
            {
                return *t;
            }
            assert!(
                t0.elapsed() < timeout,
                "no '{needle}' from the node within {timeout:?}:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn log(&self) -> String {
        let l = self.lines.lock().unwrap();
        l.iter()
            .map(|(_, s)| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Signals the node and waits for it: (exit code, stdout, stderr).
    fn stop(self, signal: &str) -> (Option<i32>, String, String) {
        let pid = self.child.id().to_string();
        let ok = Command::new("kill")
            .args([signal, &pid])
            .status()
            .expect("kill");
        assert!(ok.success());
        let out = self.child.wait_with_output().expect("wait for the node");
        self.reader.join().unwrap();
        let log = {
            let l = self.lines.lock().unwrap();
            l.iter()
                .map(|(_, s)| s.as_str())
                .collect::<Vec<_>>()
                .join("\n")
        };
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into(),
            log,
        )
    }
}

/// What the node said it wrote: per topic, from its final `bag <dir>: N messages (...)` line.
fn reported_counts(stdout: &str) -> BTreeMap<String, u64> {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("bag "))
        .unwrap_or_else(|| panic!("no bag line in the node's output:\n{stdout}"));
    let inner = line
        .split_once('(')
        .and_then(|(_, r)| r.strip_suffix(')'))
        .expect("per-topic counts");
    inner
        .split(", ")
        .map(|kv| {
            let (t, n) = kv.rsplit_once(' ').expect("topic count");
            (t.to_string(), n.parse().expect("a count"))
        })
        .collect()
}

fn fluid_particles(stderr: &str) -> u64 {
    stderr
        .lines()
        .find_map(|l| {
            let (_, r) = l.split_once("D, ")?;
            r.split_once(" fluid")?.0.parse().ok()
        })
        .unwrap_or_else(|| panic!("no particle count in:\n{stderr}"))
}

/// Both readers on `path`; panics with their output when either fails.
fn read_with_python(python: &Path, path: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peers/read_bag.py");
    let out = Command::new(python)
        .arg(script)
        .arg(path)
        .output()
        .expect("run read_bag.py");
    assert!(
        out.status.success(),
        "the Python readers failed on {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON from read_bag.py")
}

fn counts_of(v: &Value) -> BTreeMap<String, u64> {
    v["counts"]
        .as_object()
        .expect("counts")
        .iter()
        .map(|(k, n)| (k.clone(), n.as_u64().unwrap()))
        .collect()
}

fn sum_parts(parts: &Value) -> BTreeMap<String, u64> {
    let mut total = BTreeMap::new();
    for p in parts.as_array().expect("parts") {
        for (k, n) in counts_of(p) {
            *total.entry(k).or_insert(0) += n;
        }
    }
    total
}

#[test]
fn bag_sigint_split_in_parts_passes_both_readers() {
    // The venv installs from the registry, outside the namespace.
    let python = peers_python();
    if !enter(
        "node_bag::bag_sigint_split_in_parts_passes_both_readers",
        &[],
    ) {
        return;
    }
    let dir = scratch("bag_sigint");
    let bag = dir.join("run");
    let args = ros_args(&[
        "duration:=0.0".into(),
        "real_time_factor:=0.0".into(),
        format!("record.path:={}", bag.display()),
        // Clouds every 10 steps, about 60 kB each compressed: a part per second or so.
        "cloud_rate:=50.0".into(),
        "record.max_bytes:=150000".into(),
    ]);
    let run = start(&args);
    // Run until the bag has split (on a loaded machine that takes longer), then one flush more.
    let t0 = Instant::now();
    while !bag.join("run_1.mcap").exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no second part within 120 s:\n{}",
            run.log()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1100));
    let (code, stdout, stderr) = run.stop("-INT");
    assert_eq!(code, Some(0), "exit after SIGINT:\n{stderr}");
    let node_counts = reported_counts(&stdout);
    let fluid = fluid_particles(&stderr);
    eprintln!("node wrote {node_counts:?}; {fluid} fluid particles");
    let v = read_with_python(&python, &bag);
    let files = v["files"].as_array().unwrap();
    assert!(files.len() >= 2, "a split bag: {files:?}");
    assert_eq!(counts_of(&v["mcap"]), node_counts, "mcap reader counts");
    assert_eq!(
        counts_of(&v["rosbags_dir"]),
        node_counts,
        "rosbags on the directory"
    );
    assert_eq!(
        sum_parts(&v["rosbags_files"]),
        node_counts,
        "rosbags part by part"
    );
    for reader in [&v["mcap"], &v["rosbags_dir"]] {
        let cloud = &reader["cloud"];
        assert_eq!(cloud["width"].as_u64(), Some(fluid), "cloud width");
        let names: Vec<&str> = cloud["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert_eq!(
            names,
            [
                "x",
                "y",
                "z",
                "speed",
                "vorticity",
                "density",
                "lifetime",
                "kind"
            ]
        );
        let frames = reader["wrench_frames"].as_object().unwrap();
        assert!(!frames.is_empty());
        for (topic, frame) in frames {
            let link = topic.rsplit('/').nth(1).unwrap();
            assert_eq!(frame.as_str(), Some(link), "{topic}'s frame_id");
        }
        // The default scene's probes, recorded as sensor_msgs/FluidPressure (absolute, Pa).
        let probes = reader["probes"].as_object().unwrap();
        for name in ["floor", "forearm"] {
            let m = &probes[&format!("/fluid_node/probes/{name}/pressure")];
            assert_eq!(
                m["frame_id"].as_str(),
                Some(format!("probe_{name}").as_str())
            );
            assert!(m["fluid_pressure"].as_f64().unwrap() >= 101_325.0, "{m}");
        }
    }
    // Every part opens on its own in both readers, with messages in it.
    for p in v["rosbags_files"].as_array().unwrap() {
        assert!(counts_of(p).values().sum::<u64>() > 0);
    }
    // `bag info` tells what is in it and what made it.
    let info = node().args(["bag", "info"]).arg(&bag).output().unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success(), "{text}");
    for needle in [
        "/fluid_node/points",
        "sensor_msgs/msg/PointCloud2",
        "default.yaml",
    ] {
        assert!(text.contains(needle), "bag info lacks {needle}:\n{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bag_kill_9_then_recover_keeps_what_was_flushed() {
    // The venv installs from the registry, outside the namespace.
    let python = peers_python();
    if !enter(
        "node_bag::bag_kill_9_then_recover_keeps_what_was_flushed",
        &[],
    ) {
        return;
    }
    let dir = scratch("bag_kill");
    let bag = dir.join("killed");
    let run = start(&ros_args(&[
        "duration:=0.0".into(),
        "real_time_factor:=1.0".into(),
        format!("record.path:={}", bag.display()),
    ]));
    let first = run.wait_for("messages written", Duration::from_secs(60));
    // Two more flushes, then kill part-way through the next second.
    std::thread::sleep(Duration::from_millis(2500));
    let killed_at = Instant::now();
    let lines = Arc::clone(&run.lines);
    let (code, _, stderr) = run.stop("-KILL");
    assert_eq!(code, None, "killed by a signal");
    assert!(killed_at > first);
    // The largest count the node logged as written at least 1 s of wall time before the kill.
    let logged: Vec<(Instant, u64)> = lines
        .lock()
        .unwrap()
        .iter()
        .filter_map(|(t, l)| {
            let n = l.split_once(": ")?.1.rsplit_once(": ")?.1;
            let n = n.strip_suffix(" messages written")?;
            Some((*t, n.parse().ok()?))
        })
        .collect();
    let promised = logged
        .iter()
        .filter(|(t, _)| *t + Duration::from_secs(1) <= killed_at)
        .map(|(_, n)| *n)
        .max()
        .unwrap_or_else(|| panic!("no flush logged 1 s before the kill:\n{stderr}"));
    let last_logged = logged.iter().map(|l| l.1).max().unwrap();
    let rec = node().args(["bag", "recover"]).arg(&bag).output().unwrap();
    assert!(
        rec.status.success(),
        "bag recover: {}{}",
        String::from_utf8_lossy(&rec.stdout),
        String::from_utf8_lossy(&rec.stderr)
    );
    let v = read_with_python(&python, &bag);
    let total: u64 = counts_of(&v["mcap"]).values().sum();
    let rosbags: u64 = counts_of(&v["rosbags_dir"]).values().sum();
    eprintln!(
        "kill -9: {promised} messages logged as written ≥ 1 s before the kill, {last_logged} logged in all, {total} recovered"
    );
    assert!(total >= promised, "{total} recovered < {promised} promised");
    assert!(
        total >= last_logged,
        "every logged flush survives: {total} < {last_logged}"
    );
    assert_eq!(rosbags, total, "both readers see the same messages");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default scene's initial joint positions (config/default.yaml): shoulder 2.1708 − 0.6 at
/// t = 0, elbow −0.5.
const HOLD: [(&str, f64); 2] = [("shoulder", 2.1708 - 0.6), ("elbow", -0.5)];

/// A bag as a robot would record it: /joint_states at 50 Hz for `seconds`, holding the arm
/// where the scene's script starts it, stamped with wall-clock-like times.
fn input_bag(dir: &Path, seconds: f64) {
    let mut w = BagWriter::create(
        dir,
        0,
        &Provenance {
            scene_file: "(test input)".into(),
            scene_yaml: String::new(),
            parameters: vec![],
            command_line: vec![],
        },
    )
    .unwrap();
    w.add_topic(&TopicSpec {
        name: "/joint_states".into(),
        type_name: "sensor_msgs/msg/JointState".into(),
        qos: Qos {
            reliable: true,
            transient_local: false,
            depth: 10,
        },
    })
    .unwrap();
    // Integer nanoseconds: a wall-clock epoch in f64 would jitter the spacing by 0.2 µs.
    let epoch: u64 = 1_765_000_000;
    let period: u64 = 20_000_000;
    let n = (seconds * 50.0).round() as u64;
    for k in 0..=n {
        let ns = epoch * 1_000_000_000 + k * period;
        let m = JointState {
            header: Header {
                stamp: Time {
                    sec: epoch as i32,
                    nanosec: (k * period) as u32,
                },
                frame_id: String::new(),
            },
            name: HOLD.iter().map(|h| h.0.to_string()).collect(),
            position: HOLD.iter().map(|h| h.1).collect(),
            ..Default::default()
        };
        w.write("/joint_states", ns, &to_cdr(&m)).unwrap();
    }
    w.finish().unwrap();
}

fn replay(input: &Path, out: &Path, threads: usize) -> Vec<BagMessage> {
    let args = ros_args(&[
        format!("replay.bag:={}", input.display()),
        "duration:=0.31".into(),
        "real_time_factor:=0.0".into(),
        format!("threads:={threads}"),
        format!("record.path:={}", out.display()),
    ]);
    let o = node().args(&args).output().expect("run fluid_node");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "replay run failed:\n{stderr}");
    assert!(stderr.contains("replaying"), "{stderr}");
    read_messages(out).expect("the output bag reads")
}

#[test]
fn bag_replay_gives_identical_bags_for_one_and_two_threads() {
    if !enter(
        "node_bag::bag_replay_gives_identical_bags_for_one_and_two_threads",
        &[],
    ) {
        return;
    }
    let dir = scratch("bag_replay");
    input_bag(&dir.join("input"), 0.4);
    let one = replay(&dir.join("input"), &dir.join("one"), 1);
    let two = replay(&dir.join("input"), &dir.join("two"), 2);
    assert_eq!(one.len(), two.len(), "message counts");
    for (k, (a, b)) in one.iter().zip(&two).enumerate() {
        assert_eq!(
            (&a.topic, a.log_time),
            (&b.topic, b.log_time),
            "message {k}"
        );
        assert!(a.data == b.data, "message {k} on {} differs", a.topic);
    }
    // The replayed joint states are recorded as inputs of the new bag, and they drove the arm:
    // held where the script starts it, the forearm ends where it began, while the script alone
    // swings it (shoulder +0.6·(1 − cos(π·0.3)) ≈ 0.25 rad by t = 0.31 s).
    let inputs = one.iter().filter(|m| m.topic == "/joint_states").count();
    // Those due before the last step starts (t = 0.308 s): t = 0, 0.02, ..., 0.30.
    assert_eq!(inputs, 16, "0.3 s of 50 Hz joint states, t = 0 included");
    let forearm = |m: &BagMessage| -> Option<nalgebra::Vector3<f64>> {
        let tf: TfMessage = from_cdr(&m.data)?;
        let t = tf
            .transforms
            .iter()
            .find(|t| t.child_frame_id == "forearm")?;
        let p = &t.transform.translation;
        Some(nalgebra::Vector3::new(p.x, p.y, p.z))
    };
    let poses: Vec<_> = one
        .iter()
        .filter(|m| m.topic == "/tf")
        .filter_map(forearm)
        .collect();
    let moved = (poses.last().unwrap() - poses[0]).norm();
    assert!(moved < 1e-6, "forearm moved {moved} m while held");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bag_unwritable_or_existing_path_is_a_clear_error() {
    if !enter(
        "node_bag::bag_unwritable_or_existing_path_is_a_clear_error",
        &[],
    ) {
        return;
    }
    let dir = scratch("bag_paths");
    let file = dir.join("a_file");
    std::fs::write(&file, "not a directory").unwrap();
    let existing = dir.join("existing");
    std::fs::create_dir(&existing).unwrap();
    for (path, words) in [
        (file.join("bag"), "record.path"),
        (existing.clone(), "exists"),
    ] {
        let o = node()
            .args(ros_args(&[format!("record.path:={}", path.display())]))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{} accepted", path.display());
        assert!(
            stderr.contains(&path.display().to_string()) && stderr.contains(words),
            "the error names the path and says why: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A full disk mid-run (a 1 MB tmpfs in a private mount namespace): a warning, the simulation
/// runs to its end and exits 0, and after space is freed `bag recover` gives back every message
/// the node had logged as written.
///
/// The bag is flushed once per wall second, so whether a flush comes before the disk fills
/// depends on the machine's speed. 1.2 s of this scene is a 2.7 MB bag. The run is paced at a
/// quarter of real time, so the first flush comes at most 0.25 s into the run (0.56 MB, inside
/// the 1 MB) on any machine, and the disk fills before the end. Unpaced, a 2-core VM runs the
/// scene at 0.64 of real time and fills the disk before its first flush; with 0.6 s (1.3 MB) a
/// fast CI run flushed 0.98 MB and filled the disk only when finishing, so no "goes on" warning.
#[test]
fn bag_full_disk_is_a_warning_and_loses_nothing_flushed() {
    if !enter(
        "node_bag::bag_full_disk_is_a_warning_and_loses_nothing_flushed",
        &[],
    ) {
        return;
    }
    let mounts = Command::new("unshare")
        .args(["-m", "true"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        mounts,
        "no private mount namespace (`unshare -m`) for a small tmpfs: run the tests as root"
    );
    let dir = scratch("bag_full");
    const SCRIPT: &str = r#"
set -u
d="$1"; node="$2"; shift 2
mkdir -p "$d/mnt" && mount -t tmpfs -o size=1m tmpfs "$d/mnt" || exit 90
"$node" "$@" -p record.path:="$d/mnt/bag" > "$d/stdout" 2> "$d/stderr"; echo "node_exit=$?"
mount -o remount,size=32m "$d/mnt"
"$node" bag recover "$d/mnt/bag" > "$d/recover" 2>&1; echo "recover_exit=$?"
cp -r "$d/mnt/bag" "$d/bag"
"#;
    let args = ros_args(&[
        "cloud_rate:=30.0".into(),
        "duration:=1.2".into(),
        "real_time_factor:=0.25".into(),
    ]);
    let out = Command::new("unshare")
        .args(["-m", "bash", "-c", SCRIPT, "bash"])
        .arg(&dir)
        .arg(env!("CARGO_BIN_EXE_fluid_node"))
        .args(&args)
        .output()
        .expect("unshare -m");
    let report = String::from_utf8_lossy(&out.stdout).to_string();
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
    let (stdout, stderr) = (read("stdout"), read("stderr"));
    assert!(report.contains("node_exit=0"), "{report}\n{stderr}");
    assert!(
        stderr.contains("No space left on device") && stderr.contains("the simulation goes on"),
        "a warning names the cause:\n{stderr}"
    );
    assert!(
        stdout.contains("simulated 1.200 s"),
        "ran to its end:\n{stdout}"
    );
    assert!(report.contains("recover_exit=0"), "{}", read("recover"));
    let logged = stderr
        .lines()
        .filter_map(|l| l.strip_suffix(" messages written")?.rsplit_once(": "))
        .filter_map(|(_, n)| n.parse::<usize>().ok())
        .max()
        .unwrap_or_else(|| panic!("no flush before the disk filled:\n{stderr}"));
    let kept = read_messages(&dir.join("bag")).expect("the recovered bag reads");
    eprintln!(
        "full disk: {logged} messages logged as written, {} recovered",
        kept.len()
    );
    assert!(kept.len() >= logged, "{} < {logged}", kept.len());
    let _ = std::fs::remove_dir_all(&dir);
}
