//! Recording: a rosbag2 directory of MCAP parts, written as the simulation runs.
//!
//! Written for the case where the recording is killed: every part starts with the provenance
//! (metadata record and scene attachment, outside any chunk), [`BagWriter::flush_if_due`] closes
//! the open chunk on a wall-clock timer so a SIGKILL loses at most one period (see
//! [`super::recover`]), and `metadata.yaml` is rewritten atomically at each such flush. Files are
//! only ever created new and appended to, so an error cannot destroy bytes already flushed.

use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use anyhow::{anyhow, bail, Context};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions};

use super::metadata::{BagSummary, FileStats, Qos, TopicStats};
use super::schema::msgdef;

/// One topic to record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicSpec {
    /// Fully qualified topic name, e.g. `/fluid/points`.
    pub name: String,
    /// `pkg/msg/Type`, e.g. `sensor_msgs/msg/PointCloud2`.
    pub type_name: String,
    pub qos: Qos,
}

/// How the recording was made, stored in every part so a bag explains itself.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Provenance {
    /// Path of the scene file as given.
    pub scene_file: String,
    /// The scene file's text.
    pub scene_yaml: String,
    /// (name, value) of each node parameter.
    pub parameters: Vec<(String, String)>,
    /// argv of the recording process.
    pub command_line: Vec<String>,
}

/// Name of the MCAP metadata record holding the provenance.
pub const PROVENANCE_RECORD: &str = "fluid_node";
/// Media type of the scene attachment.
pub const SCENE_MEDIA_TYPE: &str = "application/yaml";

/// The `W` the mcap writer writes to: a buffered file that publishes its length, so the writer
/// can split parts by size without asking the file system on every message.
struct Sink {
    file: BufWriter<File>,
    pos: u64,
    len: Arc<AtomicU64>,
    /// Bytes the file may grow to: `u64::MAX`, except in tests that simulate a full disk.
    limit: Arc<AtomicU64>,
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let room = self.limit.load(Ordering::Relaxed).saturating_sub(self.pos);
        if room == 0 && !buf.is_empty() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "no space left on device",
            ));
        }
        let n = self.file.write(&buf[..buf.len().min(room as usize)])?;
        self.pos += n as u64;
        self.len.fetch_max(self.pos, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Seek for Sink {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.pos = self.file.seek(to)?;
        Ok(self.pos)
    }
}

/// The part being written.
struct Part {
    writer: mcap::Writer<Sink>,
    path: PathBuf,
    len: Arc<AtomicU64>,
    /// Channel id per topic name.
    channels: HashMap<String, u16>,
    stats: FileStats,
}

struct Topic {
    spec: TopicSpec,
    schema: String,
    qos_yaml: String,
    count: u64,
}

/// Writes a rosbag2 bag: `dir/metadata.yaml` and `dir/<name>_<k>.mcap`, `<name>` being the
/// directory's last component.
///
/// After an I/O error (disk full, ...) every call returns an error and none panics; the parts
/// flushed before it stay readable, and [`BagWriter::finish`] still writes what it can. Dropping
/// the writer without `finish` finishes it too (ignoring errors), so an unwinding panic still
/// leaves a complete bag.
pub struct BagWriter {
    dir: PathBuf,
    name: String,
    max_bytes: u64,
    provenance: Provenance,
    topics: Vec<Topic>,
    part: Option<Part>,
    /// Parts already finished.
    done: Vec<FileStats>,
    messages: u64,
    last_flush: Instant,
    /// The first error, after which nothing more is written.
    broken: Option<String>,
    finished: bool,
    /// See [`Sink::limit`].
    disk_limit: Arc<AtomicU64>,
}

fn file_name(name: &str, k: usize) -> String {
    format!("{name}_{k}.mcap")
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

/// The scene attachment's name: the scene file's base name.
pub(crate) fn scene_attachment_name(scene_file: &str) -> String {
    Path::new(scene_file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene.yaml".into())
}

/// Writer options shared by recording and recovery. zstd: both Python readers (`mcap` with
/// `zstandard`, `rosbags`) and rosbag2 read it, and point clouds compress several-fold.
pub(crate) fn write_options() -> WriteOptions {
    WriteOptions::new()
        .profile("ros2")
        .library(format!("fluid_node {}", env!("CARGO_PKG_VERSION")))
        .compression(Some(mcap::Compression::Zstd))
}

impl BagWriter {
    /// Creates the rosbag2 directory `dir` (parents too) and `<name>_0.mcap`, `<name>` = dir's
    /// last component. An existing `dir` is an error (as in rosbag2); so is an unwritable
    /// location. Errors name the path. `max_bytes` splits parts (0: never).
    pub fn create(
        dir: &Path,
        max_bytes: u64,
        provenance: &Provenance,
    ) -> anyhow::Result<BagWriter> {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| anyhow!("bag path {} has no directory name", dir.display()))?;
        if dir.exists() {
            bail!("bag directory {} already exists", dir.display());
        }
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating bag directory {}", dir.display()))?;
        }
        std::fs::create_dir(dir)
            .with_context(|| format!("creating bag directory {}", dir.display()))?;
        let mut w = BagWriter {
            dir: dir.to_path_buf(),
            name,
            max_bytes,
            provenance: provenance.clone(),
            topics: Vec::new(),
            part: None,
            done: Vec::new(),
            messages: 0,
            last_flush: Instant::now(),
            broken: None,
            finished: false,
            disk_limit: Arc::new(AtomicU64::new(u64::MAX)),
        };
        let part = w.open_part(0)?;
        w.part = Some(part);
        w.write_metadata_yaml()?;
        Ok(w)
    }

    /// Starts part `k`: the file, the provenance, and a channel for every topic known so far.
    fn open_part(&self, k: usize) -> anyhow::Result<Part> {
        let file_name = file_name(&self.name, k);
        let path = self.dir.join(&file_name);
        let ctx = || format!("writing bag file {}", path.display());
        // create_new: never truncate an existing file.
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .with_context(ctx)?;
        let len = Arc::new(AtomicU64::new(0));
        let sink = Sink {
            file: BufWriter::new(file),
            pos: 0,
            len: len.clone(),
            limit: self.disk_limit.clone(),
        };
        let mut writer = write_options().create(sink).with_context(ctx)?;
        let p = &self.provenance;
        let mut meta = BTreeMap::new();
        meta.insert("scene_file".to_string(), p.scene_file.clone());
        meta.insert("command_line".to_string(), p.command_line.join(" "));
        for (k, v) in &p.parameters {
            meta.insert(format!("param.{k}"), v.clone());
        }
        writer
            .write_metadata(&Metadata {
                name: PROVENANCE_RECORD.into(),
                metadata: meta,
            })
            .with_context(ctx)?;
        if !p.scene_file.is_empty() || !p.scene_yaml.is_empty() {
            writer
                .attach(&Attachment {
                    log_time: 0,
                    create_time: now_ns(),
                    name: scene_attachment_name(&p.scene_file),
                    media_type: SCENE_MEDIA_TYPE.into(),
                    data: p.scene_yaml.as_bytes().into(),
                })
                .with_context(ctx)?;
        }
        let mut part = Part {
            writer,
            path: path.clone(),
            len,
            channels: HashMap::new(),
            stats: FileStats::new(file_name),
        };
        for t in &self.topics {
            add_channel(&mut part, t).with_context(ctx)?;
        }
        Ok(part)
    }

    fn check_usable(&self) -> anyhow::Result<()> {
        if self.finished {
            bail!("bag {} is already finished", self.dir.display());
        }
        if let Some(e) = &self.broken {
            bail!(
                "recording to {} stopped after an earlier error: {e}",
                self.dir.display()
            );
        }
        Ok(())
    }

    /// Records a failure so later calls stop early; returns it.
    fn fail(&mut self, e: anyhow::Error) -> anyhow::Error {
        if self.broken.is_none() {
            self.broken = Some(format!("{e:#}"));
        }
        e
    }

    /// Adds a topic (idempotent per name); its schema comes from [`msgdef`].
    pub fn add_topic(&mut self, spec: &TopicSpec) -> anyhow::Result<()> {
        self.check_usable()?;
        if let Some(t) = self.topics.iter().find(|t| t.spec.name == spec.name) {
            if t.spec.type_name != spec.type_name {
                bail!(
                    "topic {} is already recorded as {}, not {}",
                    spec.name,
                    t.spec.type_name,
                    spec.type_name
                );
            }
            return Ok(());
        }
        let schema = msgdef(&spec.type_name).ok_or_else(|| {
            anyhow!(
                "no message definition for {} (topic {})",
                spec.type_name,
                spec.name
            )
        })?;
        let topic = Topic {
            spec: spec.clone(),
            schema,
            qos_yaml: spec.qos.to_rosbag2_yaml(),
            count: 0,
        };
        // A part opened later adds every known topic itself.
        let r = match &mut self.part {
            Some(part) => add_channel(part, &topic)
                .with_context(|| format!("writing bag file {}", part.path.display())),
            None => Ok(()),
        };
        self.topics.push(topic);
        r.map_err(|e| self.fail(e))
    }

    /// Writes one message. `log_time = publish_time = time_ns` (simulated time, ns); `cdr` is
    /// the wire bytes (4-byte encapsulation header + CDR little endian).
    pub fn write(&mut self, topic: &str, time_ns: u64, cdr: &[u8]) -> anyhow::Result<()> {
        self.check_usable()?;
        let ti = self
            .topics
            .iter()
            .position(|t| t.spec.name == topic)
            .ok_or_else(|| anyhow!("topic {topic} was not added to bag {}", self.dir.display()))?;
        let sequence = self.topics[ti].count as u32;
        let part = self.part_mut()?;
        let header = MessageHeader {
            channel_id: part.channels[topic],
            // Per-topic sequence, as a subscriber would number them.
            sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        if let Err(e) = part.writer.write_to_known_channel(&header, cdr) {
            let e = anyhow!(e).context(format!("writing bag file {}", part.path.display()));
            return Err(self.fail(e));
        }
        part.stats.add(time_ns);
        self.topics[ti].count += 1;
        self.messages += 1;
        self.split_if_full()
    }

    /// The part being written, opening the next one if a split closed the last: opening it
    /// lazily means a split never leaves an empty part at the end of a bag.
    fn part_mut(&mut self) -> anyhow::Result<&mut Part> {
        if self.part.is_none() {
            match self.open_part(self.done.len()) {
                Ok(p) => self.part = Some(p),
                Err(e) => return Err(self.fail(e)),
            }
        }
        Ok(self.part.as_mut().expect("just opened"))
    }

    /// Finishes the current part once it is over `max_bytes`; the next write opens the next.
    fn split_if_full(&mut self) -> anyhow::Result<()> {
        let Some(part) = &self.part else {
            return Ok(());
        };
        // A part holds at least one message: its provenance alone may exceed a tiny limit,
        // and empty parts would only multiply.
        if self.max_bytes == 0
            || part.stats.message_count == 0
            || part.len.load(Ordering::Relaxed) <= self.max_bytes
        {
            return Ok(());
        }
        self.finish_part().map_err(|e| self.fail(e))
    }

    /// Writes the current part's summary and footer and moves it to `done`.
    fn finish_part(&mut self) -> anyhow::Result<()> {
        let Some(mut part) = self.part.take() else {
            return Ok(());
        };
        self.done.push(part.stats.clone());
        // The mcap writer panics on any call after finish(), failed or not, so it is dropped
        // here whatever the outcome (its Drop is a no-op after finish).
        part.writer
            .finish()
            .with_context(|| format!("finishing bag file {}", part.path.display()))?;
        Ok(())
    }

    /// Flushes (closes the current chunk, and flushes the file) if at least `every` of wall
    /// time passed since the last flush; returns `Some(total messages written so far)` when it
    /// flushed.
    pub fn flush_if_due(&mut self, every: Duration) -> anyhow::Result<Option<u64>> {
        if self.last_flush.elapsed() < every {
            return Ok(None);
        }
        self.flush().map(Some)
    }

    /// Closes the current chunk, flushes the file to the OS and rewrites `metadata.yaml`, so
    /// everything written so far survives a kill. Returns the total messages written.
    pub fn flush(&mut self) -> anyhow::Result<u64> {
        self.check_usable()?;
        self.last_flush = Instant::now();
        if let Some(part) = &mut self.part {
            if let Err(e) = part.writer.flush() {
                let e = anyhow!(e).context(format!("flushing bag file {}", part.path.display()));
                return Err(self.fail(e));
            }
        }
        self.write_metadata_yaml().map_err(|e| self.fail(e))?;
        self.split_if_full()?;
        Ok(self.messages)
    }

    /// Messages written so far, all parts.
    pub fn messages_written(&self) -> u64 {
        self.messages
    }

    /// Simulates a disk that fills up once the current part reaches `bytes`.
    #[cfg(test)]
    pub(crate) fn fill_disk_at(&self, bytes: u64) {
        self.disk_limit.store(bytes, Ordering::Relaxed);
    }

    /// Bytes in the current part so far.
    #[cfg(test)]
    pub(crate) fn part_len(&self) -> u64 {
        self.part
            .as_ref()
            .map_or(0, |p| p.len.load(Ordering::Relaxed))
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The counts so far, as `metadata.yaml` states them.
    pub fn summary(&self) -> BagSummary {
        let mut files = self.done.clone();
        if let Some(p) = &self.part {
            files.push(p.stats.clone());
        }
        BagSummary {
            files,
            topics: self
                .topics
                .iter()
                .map(|t| TopicStats {
                    name: t.spec.name.clone(),
                    type_name: t.spec.type_name.clone(),
                    offered_qos_profiles: t.qos_yaml.clone(),
                    message_count: t.count,
                })
                .collect(),
        }
    }

    fn write_metadata_yaml(&self) -> anyhow::Result<()> {
        self.summary().write_to(&self.dir)
    }

    /// Finishes the current part (summary, footer) and writes `metadata.yaml`; returns the
    /// counts. After an earlier error it still writes what it can and returns the first error.
    pub fn finish(mut self) -> anyhow::Result<BagSummary> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> anyhow::Result<BagSummary> {
        if self.finished {
            return Ok(self.summary());
        }
        self.finished = true;
        let part_result = if self.broken.is_some() {
            // The mcap writer is in its failed state; finishing it would only report that.
            // Keep its stats so metadata.yaml still lists the part for recovery.
            if let Some(p) = self.part.take() {
                self.done.push(p.stats);
            }
            Ok(())
        } else {
            self.finish_part()
        };
        let summary = self.summary();
        let meta_result = summary.write_to(&self.dir);
        if let Some(e) = &self.broken {
            bail!(
                "recording to {} stopped after an error: {e}; run recovery on it",
                self.dir.display()
            );
        }
        part_result?;
        meta_result?;
        Ok(summary)
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        let _ = self.finish_inner();
    }
}

fn add_channel(part: &mut Part, t: &Topic) -> mcap::McapResult<()> {
    let schema_id = part
        .writer
        .add_schema(&t.spec.type_name, "ros2msg", t.schema.as_bytes())?;
    let mut meta = BTreeMap::new();
    meta.insert("offered_qos_profiles".to_string(), t.qos_yaml.clone());
    let id = part
        .writer
        .add_channel(schema_id, &t.spec.name, "cdr", &meta)?;
    part.channels.insert(t.spec.name.clone(), id);
    Ok(())
}
