//! The node's recorder: what the node publishes and what it receives, as CDR
//! bytes, into a rosbag2 (MCAP) bag, stamped with simulated time. Thin glue over [`crate::bag`].
//!
//! - Outputs are encoded with the same `cdr-encoding` serializer RustDDS uses for the wire, so the
//!   recorded bytes are the wire bytes. Inputs arrive decoded from ros2-client and are re-encoded;
//!   for a little-endian sender (every ROS 2 tier-1 platform) that gives its bytes back.
//! - A write error (a full disk) is one warning: recording stops, the simulation goes on, and what
//!   was flushed stays readable (`fluid_node bag recover` rewrites the tail if the footer is lost).
//! - The bag is flushed once per wall second at most a step late, so a hard kill loses at most the
//!   last second; each flush logs the running count.

use crate::bag::{BagSummary, BagWriter, Provenance, Qos, TopicSpec};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How often the bag is flushed (closing the open chunk), wall time.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// One topic the node publishes or reads, as the recorder registers it.
#[derive(Clone, Debug)]
pub struct RecTopic {
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    pub reliable: bool,
    pub transient_local: bool,
    pub depth: usize,
    /// Published by the node (else read by it).
    pub output: bool,
}

pub struct Recorder {
    writer: Option<BagWriter>,
    dir: PathBuf,
    /// Empty: every topic.
    only: Vec<String>,
    known: BTreeMap<String, RecTopic>,
    counts: BTreeMap<String, u64>,
    failed: bool,
    /// The writer after a write error: only `finish` touches it again.
    stopped: Option<BagWriter>,
    /// Added to simulated time for log times: after `~/reset` the clock restarts at 0, and the
    /// bag's log times must not run backwards.
    base: f64,
}

impl Recorder {
    /// Creates the bag directory; an existing or unwritable path is an error naming it. Done
    /// before the node joins the DDS graph, so a bad path fails fast.
    pub fn create(
        dir: &Path,
        max_bytes: u64,
        only: &[String],
        provenance: &Provenance,
    ) -> anyhow::Result<Recorder> {
        let writer = BagWriter::create(dir, max_bytes, provenance)?;
        Ok(Recorder {
            writer: Some(writer),
            dir: dir.to_path_buf(),
            only: only.to_vec(),
            known: BTreeMap::new(),
            counts: BTreeMap::new(),
            failed: false,
            stopped: None,
            base: 0.0,
        })
    }

    /// Registers the node's topics (those `record.topics` selects get a channel).
    pub fn register(&mut self, topics: &[RecTopic]) -> anyhow::Result<()> {
        for t in topics {
            if self.wanted(&t.name) {
                if let Some(w) = self.writer.as_mut() {
                    w.add_topic(&TopicSpec {
                        name: t.name.clone(),
                        type_name: t.type_name.clone(),
                        qos: Qos {
                            reliable: t.reliable,
                            transient_local: t.transient_local,
                            depth: t.depth,
                        },
                    })?;
                }
            }
            self.known.insert(t.name.clone(), t.clone());
        }
        Ok(())
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn wanted(&self, topic: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|t| t == topic)
    }

    /// Records `m` on `topic` at simulated time `t` (s).
    pub fn record<M: Serialize>(&mut self, topic: &str, t: f64, m: &M) {
        if self.writer.is_some() && self.wanted(topic) {
            let bytes = super::msgs::to_cdr(m);
            self.record_bytes(topic, t, &bytes);
        }
    }

    pub fn record_bytes(&mut self, topic: &str, t: f64, cdr: &[u8]) {
        if !self.wanted(topic) || !self.known.contains_key(topic) {
            return;
        }
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        let ns = super::msgs::Time::from_secs(self.base + t).as_nanos();
        match w.write(topic, ns, cdr) {
            Ok(()) => *self.counts.entry(topic.to_string()).or_insert(0) += 1,
            Err(e) => self.fail(e),
        }
    }

    fn fail(&mut self, e: anyhow::Error) {
        if !self.failed {
            eprintln!(
                "fluid_node: warning: recording to {} stopped: {e:#}; the simulation goes on. \
                 What was flushed is kept; if the bag does not open, run `fluid_node bag recover {}`",
                self.dir.display(),
                self.dir.display()
            );
        }
        self.failed = true;
        // Keep the writer: at the end, finishing is tried once more (the disk may have room by then).
        if let Some(w) = self.writer.take() {
            self.stopped = Some(w);
        }
    }

    /// The simulation restarted at t = 0 from `t_before`: later log times continue from there.
    pub fn restarted(&mut self, t_before: f64) {
        self.base += t_before;
    }

    /// Flushes when a wall second has passed, logging the running count.
    pub fn tick(&mut self) {
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        match w.flush_if_due(FLUSH_EVERY) {
            Ok(Some(n)) => eprintln!(
                "fluid_node: bag {}: {n} messages written",
                self.dir.display()
            ),
            Ok(None) => {}
            Err(e) => self.fail(e),
        }
    }

    /// Messages written per topic, as the node counted them.
    pub fn counts(&self) -> &BTreeMap<String, u64> {
        &self.counts
    }

    /// Finishes the bag: summary, footer, metadata.yaml.
    pub fn finish(mut self) -> anyhow::Result<BagSummary> {
        let w = self
            .writer
            .take()
            .or(self.stopped.take())
            .expect("a recorder always holds its writer");
        w.finish()
    }
}
