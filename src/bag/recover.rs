//! Recovery of a recording that was killed (SIGKILL, power cut) before it could finish.
//!
//! Such a part has no summary and no footer, and its last chunk still has the placeholder length
//! the mcap writer puts there until the chunk closes, so no standard reader opens it. Every chunk
//! closed before the kill is intact (the writer closes one at each [`super::BagWriter::flush`]),
//! so we stream the records from the start, decode each complete chunk, stop at the first
//! incomplete or corrupt record, and write what we read into a new, valid file.
//!
//! The damaged original is kept beside it as `<name>_K.mcap.broken`: our salvage drops the whole
//! of the last, unclosed chunk, and a deeper tool (the `mcap recover` CLI decodes partial chunks)
//! may still get a few more messages out of it. Delete it once the bag is checked.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use mcap::records::Record;
use mcap::Attachment;

use super::metadata::{BagSummary, FileStats, TopicStats};
use super::read::{bag_files, read_file};
use super::writer::write_options;

/// What recovery did to one part.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileReport {
    pub path: PathBuf,
    /// Messages in the part after recovery.
    pub messages: u64,
    /// The part was a valid MCAP and was left alone.
    pub was_valid: bool,
    /// Where the damaged original was kept, if the part was rewritten.
    pub original: Option<PathBuf>,
    /// Why the salvage stopped reading, if the part was rewritten.
    pub stopped: Option<String>,
}

/// What [`recover`] did to a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecoverReport {
    pub files: Vec<FileReport>,
    /// Messages over all parts after recovery.
    pub messages: u64,
    /// How many parts were rewritten.
    pub rewritten: usize,
}

impl fmt::Display for RecoverReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for r in &self.files {
            if r.was_valid {
                writeln!(f, "{}: valid, {} messages", r.path.display(), r.messages)?;
            } else {
                write!(f, "{}: recovered {} messages", r.path.display(), r.messages)?;
                if let Some(why) = &r.stopped {
                    write!(f, " (stopped at: {why})")?;
                }
                if let Some(orig) = &r.original {
                    write!(f, "; original kept as {}", orig.display())?;
                }
                writeln!(f)?;
            }
        }
        write!(
            f,
            "{} messages in {} files, {} rewritten",
            self.messages,
            self.files.len(),
            self.rewritten
        )
    }
}

/// How a linear salvage ended.
pub(crate) struct Salvage {
    /// `None` if the file read to its data end cleanly, else why reading stopped.
    pub stopped: Option<String>,
}

/// Streams the records of a possibly damaged MCAP file to `visit`: header, schemas, channels,
/// metadata, attachments and messages, with chunks unpacked. A chunk is passed on only once it
/// decoded whole (length, CRC, every inner record), so a half-written chunk yields nothing.
/// Stops at the first incomplete or corrupt record, or at the data end.
pub(crate) fn salvage(
    bytes: &[u8],
    visit: &mut dyn FnMut(Record<'_>) -> anyhow::Result<()>,
) -> anyhow::Result<Salvage> {
    let reader = match mcap::read::LinearReader::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    ) {
        Ok(r) => r,
        Err(e) => {
            return Ok(Salvage {
                stopped: Some(e.to_string()),
            })
        }
    };
    for rec in reader {
        match rec {
            Err(e) => {
                return Ok(Salvage {
                    stopped: Some(e.to_string()),
                })
            }
            Ok(Record::DataEnd(_)) => return Ok(Salvage { stopped: None }),
            Ok(Record::Chunk { header, data }) => {
                let inner: Result<Vec<Record<'_>>, _> = mcap::read::ChunkReader::new(header, &data)
                    .and_then(|r| r.collect::<Result<Vec<_>, _>>());
                match inner {
                    Ok(records) => {
                        for r in records {
                            visit(r)?;
                        }
                    }
                    Err(e) => {
                        return Ok(Salvage {
                            stopped: Some(format!("corrupt chunk: {e}")),
                        })
                    }
                }
            }
            Ok(r) => visit(r)?,
        }
    }
    Ok(Salvage {
        stopped: Some("end of file before the data end record".into()),
    })
}

/// Per-part counts gathered while reading a part.
#[derive(Default)]
struct Tally {
    /// channel id → (topic, type, qos yaml)
    channels: BTreeMap<u16, (String, String, String)>,
    /// schema id → name
    schemas: BTreeMap<u16, String>,
    per_channel: BTreeMap<u16, u64>,
    stats: Option<FileStats>,
}

impl Tally {
    fn new(name: String) -> Tally {
        Tally {
            stats: Some(FileStats::new(name)),
            ..Default::default()
        }
    }

    /// Notes a record; returns false for a message whose channel is unknown (to be dropped).
    fn note(&mut self, r: &Record<'_>) -> bool {
        match r {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name.clone());
            }
            Record::Channel(c) => {
                let ty = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                let qos = c
                    .metadata
                    .get("offered_qos_profiles")
                    .cloned()
                    .unwrap_or_default();
                self.channels.insert(c.id, (c.topic.clone(), ty, qos));
            }
            Record::Message { header, .. } => {
                if !self.channels.contains_key(&header.channel_id) {
                    return false;
                }
                *self.per_channel.entry(header.channel_id).or_default() += 1;
                if let Some(s) = &mut self.stats {
                    s.add(header.log_time);
                }
            }
            _ => {}
        }
        true
    }
}

/// Counts of a part, valid or damaged (up to the damage); `Salvage::stopped` says which.
pub(crate) fn tally_file(bytes: &[u8], name: String) -> (TallyView, Salvage) {
    let mut t = Tally::new(name);
    let s = salvage(bytes, &mut |r| {
        t.note(&r);
        Ok(())
    })
    .expect("the tally visitor never fails");
    (TallyView::from(t), s)
}

/// A part's counts, by topic in channel id order.
pub(crate) struct TallyView {
    pub file: FileStats,
    pub topics: Vec<TopicStats>,
}

impl From<Tally> for TallyView {
    fn from(t: Tally) -> TallyView {
        let topics = t
            .channels
            .iter()
            .map(|(id, (topic, ty, qos))| TopicStats {
                name: topic.clone(),
                type_name: ty.clone(),
                offered_qos_profiles: qos.clone(),
                message_count: t.per_channel.get(id).copied().unwrap_or(0),
            })
            .collect();
        TallyView {
            file: t.stats.expect("a tally has stats"),
            topics,
        }
    }
}

/// Whether `bytes` is a complete MCAP that the standard readers open and read to the end.
fn is_valid(bytes: &[u8]) -> bool {
    if mcap::read::footer(bytes).is_err() {
        return false;
    }
    match mcap::MessageStream::new(bytes) {
        Ok(s) => s.into_iter().all(|m| m.is_ok()),
        Err(_) => false,
    }
}

/// Rewrites the intact records of the damaged part `bytes` into a new valid MCAP at `out`.
fn rewrite(bytes: &[u8], out: &Path, name: String) -> anyhow::Result<(TallyView, Salvage)> {
    let ctx = || format!("writing recovered bag file {}", out.display());
    let file = std::fs::File::create(out).with_context(ctx)?;
    let mut profile = "ros2".to_string();
    let mut w: Option<mcap::Writer<std::io::BufWriter<std::fs::File>>> = None;
    let mut file = Some(std::io::BufWriter::new(file));
    let mut t = Tally::new(name);
    let s = salvage(bytes, &mut |r| {
        if let Record::Header(h) = &r {
            // Keep the recording's profile; the header comes first, before the writer exists.
            profile = h.profile.clone();
            return Ok(());
        }
        if w.is_none() {
            let f = file.take().expect("the file is taken once");
            w = Some(write_options().profile(profile.clone()).create(f)?);
        }
        let w = w.as_mut().expect("just created");
        if !t.note(&r) {
            return Ok(()); // a message on an unknown channel cannot be written
        }
        match r {
            Record::Schema { header, data } => {
                w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
            }
            Record::Channel(c) => {
                w.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )?;
            }
            Record::Message { header, data } => w.write_to_known_channel(&header, &data)?,
            Record::Metadata(m) => w.write_metadata(&m)?,
            Record::Attachment { header, data, .. } => w.attach(&Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })?,
            _ => {}
        }
        Ok(())
    })
    .with_context(ctx)?;
    let mut w = match w {
        Some(w) => w,
        None => write_options()
            .create(file.take().expect("not taken"))
            .with_context(ctx)?,
    };
    w.finish().with_context(ctx)?;
    Ok((TallyView::from(t), s))
}

/// Recovers a killed recording in place: each part of `dir` that is not a valid MCAP is
/// rewritten with every message of its complete chunks (see the module docs); valid parts are
/// left alone. Then `metadata.yaml` is rewritten from what the parts actually hold.
pub fn recover(dir: &Path) -> anyhow::Result<RecoverReport> {
    if !dir.is_dir() {
        return Err(anyhow!("{} is not a bag directory", dir.display()));
    }
    let mut report = RecoverReport {
        files: Vec::new(),
        messages: 0,
        rewritten: 0,
    };
    let mut summary = BagSummary::default();
    for path in bag_files(dir)? {
        let bytes = read_file(&path)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (view, file_report) = if is_valid(&bytes) {
            let (view, _) = tally_file(&bytes, name);
            let r = FileReport {
                path: path.clone(),
                messages: view.file.message_count,
                was_valid: true,
                original: None,
                stopped: None,
            };
            (view, r)
        } else {
            let tmp = path.with_extension("mcap.recovering");
            let (view, s) = rewrite(&bytes, &tmp, name)?;
            drop(bytes);
            let orig = path.with_extension("mcap.broken");
            let _ = std::fs::remove_file(&orig);
            // A hard link keeps the original without copying it; the rename then replaces
            // the part atomically, so the part's name never points at nothing.
            if std::fs::hard_link(&path, &orig).is_err() {
                std::fs::copy(&path, &orig)
                    .with_context(|| format!("keeping {} as {}", path.display(), orig.display()))?;
            }
            std::fs::rename(&tmp, &path)
                .with_context(|| format!("replacing {} with {}", path.display(), tmp.display()))?;
            report.rewritten += 1;
            let r = FileReport {
                path: path.clone(),
                messages: view.file.message_count,
                was_valid: false,
                original: Some(orig),
                stopped: s.stopped,
            };
            (view, r)
        };
        report.messages += file_report.messages;
        report.files.push(file_report);
        merge(&mut summary, view);
    }
    summary.write_to(dir)?;
    Ok(report)
}

/// Adds a part's counts to the bag's, topics merged by name in first-seen order.
pub(crate) fn merge(summary: &mut BagSummary, view: TallyView) {
    summary.files.push(view.file);
    for t in view.topics {
        match summary.topics.iter_mut().find(|s| s.name == t.name) {
            Some(s) => s.message_count += t.message_count,
            None => summary.topics.push(t),
        }
    }
}
