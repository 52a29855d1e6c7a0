//! rosbag2 bags in MCAP: recording, reading, recovery and inspection, with no ROS and no DDS.
//!
//! A bag is a directory `<name>/` holding `metadata.yaml` and the parts `<name>_0.mcap`,
//! `<name>_1.mcap`, ... (split by size). Each part is a complete MCAP file in the `ros2` profile:
//! `ros2msg` schemas ([`schema`]), `cdr` channels whose metadata carries the rosbag2 QoS string,
//! and the provenance (a `fluid_node` metadata record and the scene file as an attachment), so
//! `ros2 bag play`, `rosbags`, the `mcap` Python reader and Foxglove open any part on its own.
//!
//! - [`writer`]: [`BagWriter`], the recorder, flushed on a timer so a kill loses little.
//! - [`read`]: [`read_messages`], [`for_each_message`], [`read_provenance`].
//! - [`recover`](mod@recover): [`recover()`], which rewrites the parts of a killed recording.
//! - [`info`](mod@info): [`info()`], a human summary.
//! - [`metadata`]: `metadata.yaml` and the QoS string.

pub mod info;
pub mod metadata;
pub mod read;
pub mod recover;
pub mod schema;
pub mod writer;

pub use info::{info, BagInfo};
pub use metadata::{BagSummary, FileStats, Qos, TopicStats};
pub use read::{
    bag_files, for_each_message, read_messages, read_provenance, BagMessage, RecordedProvenance,
};
pub use recover::{recover, FileReport, RecoverReport};
pub use schema::msgdef;
pub use writer::{BagWriter, Provenance, TopicSpec};

#[cfg(test)]
mod tests;
