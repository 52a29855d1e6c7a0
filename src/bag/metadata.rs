//! `metadata.yaml`, the rosbag2 directory's index, and the QoS string each topic carries.
//!
//! rosbag2 and `rosbags` open a directory through this file: it lists the parts, the topics with
//! their types and QoS, and the counts. We write version 5 (per-file entries) with the fields later
//! versions added and older readers ignore (`custom_data`, `ros_distro`); version 7+ would require
//! a `type_description_hash` per topic, which we do not compute.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

/// The file name rosbag2 looks for in a bag directory.
pub const METADATA_FILE: &str = "metadata.yaml";

/// QoS a topic was offered with: what `ros2 bag play` restores (critical for `/tf_static`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Reliable (true) or best effort.
    pub reliable: bool,
    /// Transient local (true) or volatile.
    pub transient_local: bool,
    /// Keep-last history depth.
    pub depth: usize,
}

const INFINITE: Duration = Duration {
    sec: 9223372036854775807,
    nsec: 4294967295,
};

/// A ROS duration as rosbag2 serialises it in QoS profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Duration {
    sec: i64,
    nsec: u64,
}

/// One entry of `offered_qos_profiles`, with the integer enums of rosbag2 before version 9
/// (history 1 keep_last; reliability 1 reliable, 2 best_effort; durability 1 transient_local,
/// 2 volatile; liveliness 1 automatic).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
struct QosProfile {
    history: u8,
    depth: u64,
    reliability: u8,
    durability: u8,
    deadline: Duration,
    lifespan: Duration,
    liveliness: u8,
    liveliness_lease_duration: Duration,
    avoid_ros_namespace_conventions: bool,
}

impl Qos {
    /// The YAML string rosbag2 stores in channel metadata and `metadata.yaml`: a list with one
    /// profile.
    pub fn to_rosbag2_yaml(&self) -> String {
        let profile = QosProfile {
            history: 1,
            depth: self.depth as u64,
            reliability: if self.reliable { 1 } else { 2 },
            durability: if self.transient_local { 1 } else { 2 },
            deadline: INFINITE,
            lifespan: INFINITE,
            liveliness: 1,
            liveliness_lease_duration: INFINITE,
            avoid_ros_namespace_conventions: false,
        };
        serde_yaml::to_string(&vec![profile]).expect("a QoS profile always serialises")
    }

    /// Reads back the first profile of such a string; `None` if it is not one.
    pub fn from_rosbag2_yaml(yaml: &str) -> Option<Qos> {
        // Be lenient: other writers add or omit fields, so look only at the three we show.
        let list: Vec<serde_yaml::Value> = serde_yaml::from_str(yaml).ok()?;
        let p = list.first()?;
        let int = |k: &str| p.get(k).and_then(|v| v.as_u64());
        Some(Qos {
            reliable: int("reliability")? == 1,
            transient_local: int("durability")? == 1,
            depth: int("depth").unwrap_or(0) as usize,
        })
    }
}

/// Counts for one topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicStats {
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// The `offered_qos_profiles` YAML string, as stored.
    pub offered_qos_profiles: String,
    pub message_count: u64,
}

/// Counts for one `.mcap` part of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileStats {
    /// File name relative to the bag directory.
    pub path: String,
    /// First and last log time, ns; `None` if the part has no messages.
    pub time_range: Option<(u64, u64)>,
    pub message_count: u64,
}

impl FileStats {
    pub(crate) fn new(path: String) -> FileStats {
        FileStats {
            path,
            time_range: None,
            message_count: 0,
        }
    }

    pub(crate) fn add(&mut self, log_time: u64) {
        self.message_count += 1;
        self.time_range = Some(match self.time_range {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
    }
}

/// What a bag holds: the content of its `metadata.yaml`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BagSummary {
    /// Parts in order.
    pub files: Vec<FileStats>,
    /// Topics in the order they were added.
    pub topics: Vec<TopicStats>,
}

impl BagSummary {
    pub fn message_count(&self) -> u64 {
        self.files.iter().map(|f| f.message_count).sum()
    }

    /// First and last log time over all parts, ns.
    pub fn time_range(&self) -> Option<(u64, u64)> {
        self.files
            .iter()
            .filter_map(|f| f.time_range)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }

    fn to_yaml_doc(&self) -> MetadataDoc {
        let (start, end) = self.time_range().unwrap_or((0, 0));
        MetadataDoc {
            rosbag2_bagfile_information: BagfileInformation {
                version: 5,
                storage_identifier: "mcap".into(),
                duration: Nanoseconds {
                    nanoseconds: end - start,
                },
                starting_time: SinceEpoch {
                    nanoseconds_since_epoch: start,
                },
                message_count: self.message_count(),
                topics_with_message_count: self
                    .topics
                    .iter()
                    .map(|t| TopicWithCount {
                        topic_metadata: TopicMetadata {
                            name: t.name.clone(),
                            type_name: t.type_name.clone(),
                            serialization_format: "cdr".into(),
                            offered_qos_profiles: t.offered_qos_profiles.clone(),
                        },
                        message_count: t.message_count,
                    })
                    .collect(),
                compression_format: String::new(),
                compression_mode: String::new(),
                relative_file_paths: self.files.iter().map(|f| f.path.clone()).collect(),
                files: self
                    .files
                    .iter()
                    .map(|f| {
                        let (a, b) = f.time_range.unwrap_or((0, 0));
                        FileEntry {
                            path: f.path.clone(),
                            starting_time: SinceEpoch {
                                nanoseconds_since_epoch: a,
                            },
                            duration: Nanoseconds { nanoseconds: b - a },
                            message_count: f.message_count,
                        }
                    })
                    .collect(),
                custom_data: Default::default(),
                ros_distro: "jazzy".into(),
            },
        }
    }

    /// The `metadata.yaml` text.
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(&self.to_yaml_doc()).expect("metadata always serialises")
    }

    /// Writes `dir/metadata.yaml` atomically (temporary file, then rename), so a reader or a
    /// crash never sees half a file.
    pub fn write_to(&self, dir: &Path) -> anyhow::Result<()> {
        let path = dir.join(METADATA_FILE);
        let tmp = dir.join(".metadata.yaml.tmp");
        std::fs::write(&tmp, self.to_yaml())
            .with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    }
}

/// The parts and counts a `metadata.yaml` lists.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParsedMetadata {
    pub relative_file_paths: Vec<PathBuf>,
    pub message_count: u64,
    pub starting_time_ns: u64,
    pub duration_ns: u64,
    /// (name, type, message count) per topic.
    pub topics: Vec<(String, String, u64)>,
}

/// Reads `dir/metadata.yaml`; errors name the file.
pub fn read_metadata(dir: &Path) -> anyhow::Result<ParsedMetadata> {
    let path = dir.join(METADATA_FILE);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let doc: MetadataDoc =
        serde_yaml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let info = doc.rosbag2_bagfile_information;
    Ok(ParsedMetadata {
        relative_file_paths: info.relative_file_paths.iter().map(PathBuf::from).collect(),
        message_count: info.message_count,
        starting_time_ns: info.starting_time.nanoseconds_since_epoch,
        duration_ns: info.duration.nanoseconds,
        topics: info
            .topics_with_message_count
            .into_iter()
            .map(|t| {
                (
                    t.topic_metadata.name,
                    t.topic_metadata.type_name,
                    t.message_count,
                )
            })
            .collect(),
    })
}

#[derive(Debug, Serialize, Deserialize)]
struct MetadataDoc {
    rosbag2_bagfile_information: BagfileInformation,
}

#[derive(Debug, Serialize, Deserialize)]
struct BagfileInformation {
    version: u32,
    storage_identifier: String,
    duration: Nanoseconds,
    starting_time: SinceEpoch,
    message_count: u64,
    topics_with_message_count: Vec<TopicWithCount>,
    #[serde(default)]
    compression_format: String,
    #[serde(default)]
    compression_mode: String,
    relative_file_paths: Vec<String>,
    #[serde(default)]
    files: Vec<FileEntry>,
    #[serde(default)]
    custom_data: std::collections::BTreeMap<String, String>,
    #[serde(default)]
    ros_distro: String,
}

#[derive(Debug, Serialize, Deserialize)]
struct Nanoseconds {
    nanoseconds: u64,
}

#[derive(Debug, Serialize, Deserialize)]
struct SinceEpoch {
    nanoseconds_since_epoch: u64,
}

#[derive(Debug, Serialize, Deserialize)]
struct TopicWithCount {
    topic_metadata: TopicMetadata,
    message_count: u64,
}

#[derive(Debug, Serialize, Deserialize)]
struct TopicMetadata {
    name: String,
    #[serde(rename = "type")]
    type_name: String,
    serialization_format: String,
    #[serde(default)]
    offered_qos_profiles: String,
}

#[derive(Debug, Serialize, Deserialize)]
struct FileEntry {
    path: String,
    starting_time: SinceEpoch,
    duration: Nanoseconds,
    message_count: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qos_yaml_round_trips_and_spells_infinity_as_rosbag2() {
        let q = Qos {
            reliable: false,
            transient_local: true,
            depth: 7,
        };
        let y = q.to_rosbag2_yaml();
        assert!(y.contains("sec: 9223372036854775807"), "{y}");
        assert!(y.contains("nsec: 4294967295"), "{y}");
        assert!(y.contains("avoid_ros_namespace_conventions: false"), "{y}");
        assert_eq!(Qos::from_rosbag2_yaml(&y), Some(q));
    }
}
