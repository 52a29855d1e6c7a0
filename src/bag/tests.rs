//! Tests across the bag module: write, read back, split, kill and recover, inspect.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use super::metadata::read_metadata;
use super::*;

/// A fresh, empty scratch path under the system temp dir (not created); its parent folder is
/// removed when the guard drops.
struct Scratch {
    base: PathBuf,
    path: PathBuf,
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.base);
    }
}

fn scratch(name: &str) -> Scratch {
    static N: AtomicUsize = AtomicUsize::new(0);
    let base = std::env::temp_dir().join(format!(
        "fluid_node_bag_tests_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    Scratch {
        path: base.join(name),
        base,
    }
}

fn provenance() -> Provenance {
    Provenance {
        scene_file: "scenes/dam_break.yaml".into(),
        scene_yaml: "fluid:\n  spacing: 0.02\nrobot: none\n".into(),
        parameters: vec![("cloud_rate".into(), "10".into())],
        command_line: vec![
            "fluid_node".into(),
            "--scene".into(),
            "scenes/dam_break.yaml".into(),
        ],
    }
}

fn topics() -> Vec<TopicSpec> {
    let t = |name: &str, ty: &str, reliable, transient_local| TopicSpec {
        name: name.into(),
        type_name: ty.into(),
        qos: Qos {
            reliable,
            transient_local,
            depth: 10,
        },
    };
    vec![
        t("/clock", "rosgraph_msgs/msg/Clock", true, false),
        t("/fluid/points", "sensor_msgs/msg/PointCloud2", false, false),
        t("/tf_static", "tf2_msgs/msg/TFMessage", true, true),
    ]
}

/// Deterministic, poorly compressible payload of varying length for message `i`.
fn payload(i: u64, len: usize) -> Vec<u8> {
    let mut x = i.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut v = vec![0, 1, 0, 0];
    v.extend((0..len + (i as usize % 17)).map(|_| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x as u8
    }));
    v
}

/// (topic, time, data) of message `i` of a test recording.
fn message(i: u64, len: usize) -> (String, u64, Vec<u8>) {
    let topics = topics();
    let topic = topics[i as usize % topics.len()].name.clone();
    (topic, i * 1_000_000, payload(i, len))
}

fn new_writer(dir: &Path, max_bytes: u64) -> BagWriter {
    let mut w = BagWriter::create(dir, max_bytes, &provenance()).unwrap();
    for t in topics() {
        w.add_topic(&t).unwrap();
        w.add_topic(&t).unwrap(); // idempotent
    }
    w
}

fn type_of(topic: &str) -> String {
    topics()
        .into_iter()
        .find(|t| t.name == topic)
        .unwrap()
        .type_name
}

fn assert_same(got: &[BagMessage], want: &[(String, u64, Vec<u8>)]) {
    assert_eq!(got.len(), want.len());
    for (g, (topic, t, data)) in got.iter().zip(want) {
        assert_eq!(&g.topic, topic);
        assert_eq!(g.type_name, type_of(topic));
        assert_eq!(g.log_time, *t);
        assert_eq!(g.publish_time, *t);
        assert_eq!(&g.data, data);
    }
}

#[test]
fn round_trip_gives_back_every_message_and_counts() {
    let dir = scratch("round_trip");
    let mut w = new_writer(&dir, 0);
    let want: Vec<_> = (0..1000).map(|i| message(i, 40)).collect();
    for (topic, t, data) in &want {
        w.write(topic, *t, data).unwrap();
    }
    assert_eq!(w.messages_written(), 1000);
    assert_eq!(w.flush_if_due(Duration::from_secs(3600)).unwrap(), None);
    assert_eq!(w.flush_if_due(Duration::ZERO).unwrap(), Some(1000));
    assert_eq!(w.dir(), &*dir);
    let summary = w.finish().unwrap();
    assert_eq!(summary.message_count(), 1000);
    assert_eq!(summary.files.len(), 1);

    assert!(dir.join("round_trip_0.mcap").is_file());
    assert_same(&read_messages(&dir).unwrap(), &want);
    // A bare part reads the same.
    assert_same(
        &read_messages(&dir.join("round_trip_0.mcap")).unwrap(),
        &want,
    );

    let meta = read_metadata(&dir).unwrap();
    assert_eq!(meta.message_count, 1000);
    assert_eq!(meta.starting_time_ns, 0);
    assert_eq!(meta.duration_ns, 999_000_000);
    assert_eq!(
        meta.relative_file_paths,
        vec![PathBuf::from("round_trip_0.mcap")]
    );
    let counts: Vec<u64> = meta.topics.iter().map(|t| t.2).collect();
    assert_eq!(counts, vec![334, 333, 333]);
    assert_eq!(meta.topics[2].1, "tf2_msgs/msg/TFMessage");

    let (record, scene) = read_provenance(&dir).unwrap().expect("provenance");
    assert_eq!(record["scene_file"], "scenes/dam_break.yaml");
    assert_eq!(
        record["command_line"],
        "fluid_node --scene scenes/dam_break.yaml"
    );
    assert_eq!(record["param.cloud_rate"], "10");
    assert_eq!(scene.as_deref(), Some(provenance().scene_yaml.as_str()));

    // The summary a standard reader uses: channels carry the QoS string.
    let bytes = std::fs::read(dir.join("round_trip_0.mcap")).unwrap();
    let s = mcap::Summary::read(&bytes).unwrap().expect("summary");
    let tf = s
        .channels
        .values()
        .find(|c| c.topic == "/tf_static")
        .unwrap();
    let q = Qos::from_rosbag2_yaml(&tf.metadata["offered_qos_profiles"]).unwrap();
    assert!(q.reliable && q.transient_local);
    assert_eq!(tf.schema.as_ref().unwrap().encoding, "ros2msg");
}

#[test]
fn existing_or_unwritable_locations_are_errors_naming_the_path() {
    let dir = scratch("exists");
    std::fs::create_dir_all(&dir).unwrap();
    let e = BagWriter::create(&dir, 0, &provenance())
        .err()
        .expect("error");
    assert!(
        format!("{e:#}").contains(&dir.display().to_string()),
        "{e:#}"
    );

    let file = scratch("somefile");
    std::fs::write(&file, b"x").unwrap();
    let bad = file.join("bag");
    let e = BagWriter::create(&bad, 0, &provenance())
        .err()
        .expect("error");
    assert!(
        format!("{e:#}").contains(&bad.display().to_string()),
        "{e:#}"
    );
}

#[test]
fn misuse_is_an_error_not_a_panic() {
    let dir = scratch("misuse");
    let mut w = new_writer(&dir, 0);
    assert!(w.write("/nope", 0, &[0, 1, 0, 0]).is_err());
    let mut t = topics()[0].clone();
    t.type_name = "std_msgs/msg/String".into();
    assert!(w.add_topic(&t).is_err(), "same name, other type");
    t.name = "/x".into();
    t.type_name = "foo_msgs/msg/Unknown".into();
    assert!(w.add_topic(&t).is_err(), "unknown type");
    // The writer still works.
    w.write("/clock", 5, &[0, 1, 0, 0, 1, 2]).unwrap();
    assert_eq!(w.finish().unwrap().message_count(), 1);
}

#[test]
fn a_full_disk_stops_the_recording_without_losing_what_was_flushed() {
    let dir = scratch("full");
    let mut w = new_writer(&dir, 0);
    let want: Vec<_> = (0..2000).map(|i| message(i, 200)).collect();
    for (topic, t, data) in &want[..300] {
        w.write(topic, *t, data).unwrap();
    }
    w.flush().unwrap();
    w.fill_disk_at(w.part_len() + 5000);
    let mut failed_at = None;
    for (i, (topic, t, data)) in want.iter().enumerate().skip(300) {
        if let Err(e) = w
            .write(topic, *t, data)
            .and_then(|()| w.flush().map(|_| ()))
        {
            assert!(format!("{e:#}").contains("full_0.mcap"), "{e:#}");
            failed_at = Some(i);
            break;
        }
    }
    assert!(failed_at.is_some(), "the disk filled up");
    // Later calls report the error; none panics.
    assert!(w.write("/clock", 0, &[0, 1, 0, 0]).is_err());
    assert!(w.flush().is_err());
    assert!(w.add_topic(&topics()[0]).is_err());
    assert!(w.finish().is_err());
    // metadata.yaml is there, and recovery keeps everything flushed before the disk filled.
    assert!(read_metadata(&dir).is_ok());
    let report = recover(&dir).unwrap();
    assert!(report.messages >= 300, "{report}");
    let got = read_messages(&dir).unwrap();
    assert_same(&got, &want[..got.len()]);
}

#[test]
fn small_max_bytes_splits_into_parts_that_each_open_alone() {
    let dir = scratch("split");
    let mut w = new_writer(&dir, 20_000);
    let want: Vec<_> = (0..600).map(|i| message(i, 300)).collect();
    for (i, (topic, t, data)) in want.iter().enumerate() {
        w.write(topic, *t, data).unwrap();
        // The node flushes on a timer; zstd output reaches the file as chunks close.
        if i % 50 == 49 {
            w.flush().unwrap();
        }
    }
    let summary = w.finish().unwrap();
    let files = bag_files(&dir).unwrap();
    assert!(files.len() >= 3, "{} parts", files.len());
    assert_eq!(summary.files.len(), files.len());
    let mut total = 0;
    for (f, stats) in files.iter().zip(&summary.files) {
        let msgs = read_messages(f).unwrap();
        assert_eq!(msgs.len() as u64, stats.message_count);
        total += msgs.len();
        // Every part has every channel and the provenance.
        let bytes = std::fs::read(f).unwrap();
        let s = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(s.channels.len(), 3, "{}", f.display());
        assert!(read_provenance(f).unwrap().is_some());
    }
    assert_eq!(total, 600);
    assert_same(&read_messages(&dir).unwrap(), &want);
    assert_eq!(read_metadata(&dir).unwrap().message_count, 600);
}

/// Copies a live bag directory's files, as a SIGKILL would leave them on disk.
fn snapshot(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

#[test]
fn recover_keeps_everything_flushed_before_a_kill() {
    let dir = scratch("live");
    let killed = dir.with_file_name("killed");
    let mut w = new_writer(&dir, 0);
    let want: Vec<_> = (0..1200).map(|i| message(i, 200)).collect();
    for (topic, t, data) in &want[..600] {
        w.write(topic, *t, data).unwrap();
    }
    assert_eq!(w.flush().unwrap(), 600);
    for (topic, t, data) in &want[600..] {
        w.write(topic, *t, data).unwrap();
    }
    snapshot(&dir, &killed); // mid-chunk: what is on disk now
    w.finish().unwrap();

    let part = killed.join("live_0.mcap");
    assert!(
        mcap::Summary::read(&std::fs::read(&part).unwrap()).is_err()
            || read_messages(&killed).is_err(),
        "the snapshot is damaged"
    );
    let info_before = info(&killed).unwrap();
    assert_eq!(info_before.damaged.len(), 1);

    let report = recover(&killed).unwrap();
    assert_eq!(report.rewritten, 1, "{report}");
    assert!(!report.files[0].was_valid);
    assert!(report.messages >= 600, "{report}");
    assert!(report.to_string().contains("live_0.mcap"));
    assert!(killed.join("live_0.mcap.broken").is_file());

    // A valid file now, with its summary, holding a prefix of what was written.
    let bytes = std::fs::read(&part).unwrap();
    let s = mcap::Summary::read(&bytes).unwrap().expect("summary");
    assert_eq!(s.stats.unwrap().message_count, report.messages);
    let got = read_messages(&killed).unwrap();
    assert_same(&got, &want[..got.len()]);
    assert!(read_provenance(&killed).unwrap().is_some());
    let meta = read_metadata(&killed).unwrap();
    assert_eq!(meta.message_count, report.messages);
    assert_eq!(meta.topics.len(), 3);

    // A second pass finds nothing to do.
    let again = recover(&killed).unwrap();
    assert_eq!(again.rewritten, 0);
    assert_eq!(again.messages, report.messages);
}

#[test]
fn recover_survives_a_cut_at_any_point() {
    let dir = scratch("whole");
    let mut w = new_writer(&dir, 0);
    let want: Vec<_> = (0..400).map(|i| message(i, 100)).collect();
    for (i, (topic, t, data)) in want.iter().enumerate() {
        w.write(topic, *t, data).unwrap();
        if i % 40 == 39 {
            w.flush().unwrap();
        }
    }
    w.finish().unwrap();
    let bytes = std::fs::read(dir.join("whole_0.mcap")).unwrap();
    let mut last = 0;
    let step = (bytes.len() / 37).max(1);
    for cut in (0..bytes.len()).step_by(step) {
        let bag = dir.with_file_name(format!("cut{cut}"));
        std::fs::create_dir_all(&bag).unwrap();
        std::fs::write(bag.join("cut_0.mcap"), &bytes[..cut]).unwrap();
        let report = recover(&bag).unwrap();
        // More bytes never give fewer messages, and what is kept is a prefix.
        assert!(report.messages >= last, "cut {cut}: {report}");
        last = report.messages;
        let got = read_messages(&bag).unwrap();
        assert_same(&got, &want[..got.len()]);
    }
    assert!(last >= 360, "all but the last flush period: {last}");
}

#[test]
fn info_names_topics_qos_and_provenance() {
    let dir = scratch("info");
    let mut w = new_writer(&dir, 0);
    for i in 0..30 {
        let (topic, t, data) = message(i, 10);
        w.write(&topic, t, &data).unwrap();
    }
    w.finish().unwrap();
    let i = info(&dir).unwrap();
    assert!(i.damaged.is_empty());
    assert_eq!(i.summary.message_count(), 30);
    let text = i.to_string();
    println!("{text}"); // shown with --nocapture
    for t in topics() {
        assert!(text.contains(&t.name), "{text}");
        assert!(text.contains(&t.type_name), "{text}");
    }
    assert!(text.contains("best effort, volatile"), "{text}");
    assert!(text.contains("reliable, transient local"), "{text}");
    assert!(text.contains("scenes/dam_break.yaml"), "{text}");
    assert!(text.contains("fluid_node --scene"), "{text}");
    assert!(text.contains("    fluid:\n      spacing: 0.02"), "{text}");
    // A bare part too.
    let bare = info(&dir.join("info_0.mcap")).unwrap().to_string();
    assert!(bare.contains("/tf_static"), "{bare}");
}

/// Writes `/tmp/bagcheck` with real CDR messages for the Python readers; run with
/// `cargo test --release --lib bag::tests::python_check_bag -- --ignored`.
#[test]
#[ignore]
fn python_check_bag() {
    use crate::ros::msgs::*;
    let dir = Path::new("/tmp/bagcheck");
    let _ = std::fs::remove_dir_all(dir);
    let _ = std::fs::remove_dir_all("/tmp/bagcheck_killed");
    let mut w = BagWriter::create(dir, 0, &provenance()).unwrap();
    for t in super::schema::known_types() {
        let name = format!("/{}", t.replace('/', "_"));
        w.add_topic(&TopicSpec {
            name,
            type_name: t,
            qos: Qos {
                reliable: true,
                transient_local: false,
                depth: 10,
            },
        })
        .unwrap();
    }
    let header = |i: u64| Header {
        stamp: Time::from_secs(i as f64 * 0.1),
        frame_id: "world".into(),
    };
    for i in 0..5u64 {
        let t = i * 100_000_000;
        let clock = Clock {
            clock: Time::from_secs(i as f64 * 0.1),
        };
        w.write("/rosgraph_msgs_msg_Clock", t, &to_cdr(&clock))
            .unwrap();
        let wrench = WrenchStamped {
            header: header(i),
            wrench: Wrench {
                force: Vector3 {
                    x: 1.0,
                    y: 2.0,
                    z: i as f64,
                },
                torque: Vector3 {
                    x: 0.5,
                    y: 0.0,
                    z: 0.0,
                },
            },
        };
        w.write("/geometry_msgs_msg_WrenchStamped", t, &to_cdr(&wrench))
            .unwrap();
        let cloud = PointCloud2 {
            header: header(i),
            height: 1,
            width: 2,
            fields: vec![PointField {
                name: "x".into(),
                offset: 0,
                datatype: 7,
                count: 1,
            }],
            is_bigendian: false,
            point_step: 4,
            row_step: 8,
            data: vec![0, 0, 128, 63, 0, 0, 0, 64],
            is_dense: true,
        };
        w.write("/sensor_msgs_msg_PointCloud2", t, &to_cdr(&cloud))
            .unwrap();
        let s = StringMsg {
            data: format!("hello {i}"),
        };
        w.write("/std_msgs_msg_String", t, &to_cdr(&s)).unwrap();
        let q = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        };
        let pose = PoseStamped {
            header: header(i),
            pose: Pose {
                position: Vector3 {
                    x: i as f64,
                    y: 0.0,
                    z: 0.0,
                },
                orientation: q,
            },
        };
        w.write("/geometry_msgs_msg_PoseStamped", t, &to_cdr(&pose))
            .unwrap();
        let tf = TfMessage {
            transforms: vec![TransformStamped {
                header: header(i),
                child_frame_id: "link".into(),
                transform: Transform {
                    translation: Vector3 {
                        x: 0.0,
                        y: 1.0,
                        z: 0.0,
                    },
                    rotation: q,
                },
            }],
        };
        w.write("/tf2_msgs_msg_TFMessage", t, &to_cdr(&tf)).unwrap();
        let js = JointState {
            header: header(i),
            name: vec!["j1".into()],
            position: vec![0.1 * i as f64],
            velocity: vec![],
            effort: vec![],
        };
        w.write("/sensor_msgs_msg_JointState", t, &to_cdr(&js))
            .unwrap();
        if i == 2 {
            // Everything up to here survives the simulated kill below.
            w.flush().unwrap();
        }
        if i == 3 {
            snapshot(dir, Path::new("/tmp/bagcheck_killed"));
        }
    }
    w.finish().unwrap();
    recover(Path::new("/tmp/bagcheck_killed")).unwrap();
    // A split bag: the same messages, a part per flush.
    let split = Path::new("/tmp/bagcheck_split");
    let _ = std::fs::remove_dir_all(split);
    let mut w = BagWriter::create(split, 1, &provenance()).unwrap();
    for m in read_messages(dir).unwrap() {
        w.add_topic(&TopicSpec {
            name: m.topic.clone(),
            type_name: m.type_name.clone(),
            qos: Qos {
                reliable: false,
                transient_local: true,
                depth: 1,
            },
        })
        .unwrap();
        w.write(&m.topic, m.log_time, &m.data).unwrap();
        w.flush().unwrap();
    }
    w.finish().unwrap();
}
