//! Reading a bag back: its parts, its messages, its provenance.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use mcap::records::Record;

use super::metadata::{read_metadata, METADATA_FILE};
use super::writer::{PROVENANCE_RECORD, SCENE_MEDIA_TYPE};

/// One recorded message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagMessage {
    pub topic: String,
    /// `pkg/msg/Type` (the channel's schema name).
    pub type_name: String,
    /// ns.
    pub log_time: u64,
    /// ns.
    pub publish_time: u64,
    /// CDR bytes with their encapsulation header.
    pub data: Vec<u8>,
}

/// The part number `k` of a file named `<anything>_<k>.mcap`.
fn part_number(path: &Path) -> Option<u64> {
    let stem = path.file_name()?.to_str()?.strip_suffix(".mcap")?;
    stem.rsplit_once('_')?.1.parse().ok()
}

/// A bag's provenance: the `fluid_node` metadata record's keys and values, and the scene YAML
/// attachment if there is one.
pub type RecordedProvenance = (BTreeMap<String, String>, Option<String>);

/// The `.mcap` files of a bag, in order. `path` is a rosbag2 directory (the parts listed in
/// `metadata.yaml` when it parses and they all exist, else every `*.mcap` in it sorted by part
/// number) or a bare `.mcap` file.
pub fn bag_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if !path.is_dir() {
        if !path.exists() {
            bail!("no bag at {}", path.display());
        }
        return Ok(vec![path.to_path_buf()]);
    }
    if path.join(METADATA_FILE).exists() {
        if let Ok(meta) = read_metadata(path) {
            // rosbag2 and rosbags take only the file name of each entry.
            let files: Vec<PathBuf> = meta
                .relative_file_paths
                .iter()
                .filter_map(|p| p.file_name().map(|n| path.join(n)))
                .collect();
            if !files.is_empty() && files.iter().all(|f| f.is_file()) {
                return Ok(files);
            }
        }
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("listing bag directory {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort_by_key(|p| (part_number(p), p.clone()));
    if files.is_empty() {
        bail!("bag directory {} has no .mcap files", path.display());
    }
    Ok(files)
}

pub(crate) fn read_file(path: &Path) -> anyhow::Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("reading bag file {}", path.display()))
}

/// Every message of one valid `.mcap` file, in file order.
pub(crate) fn file_messages(path: &Path) -> anyhow::Result<Vec<BagMessage>> {
    let mut out = Vec::new();
    file_for_each(path, &mut |m| {
        out.push(m);
        Ok(())
    })?;
    Ok(out)
}

/// Hands each message of one valid `.mcap` file to `f`, in file order.
fn file_for_each(
    path: &Path,
    f: &mut dyn FnMut(BagMessage) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let bytes = read_file(path)?;
    let ctx = || {
        format!(
            "reading bag file {} (if the recording was killed, recover it first)",
            path.display()
        )
    };
    for m in mcap::MessageStream::new(&bytes).with_context(ctx)? {
        let m = m.with_context(ctx)?;
        f(BagMessage {
            topic: m.channel.topic.clone(),
            type_name: m
                .channel
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            log_time: m.log_time,
            publish_time: m.publish_time,
            data: m.data.into_owned(),
        })?;
    }
    Ok(())
}

/// Hands every message of a bag to `f`, part after part, each part in file order (the node
/// writes in log-time order), holding one part in memory rather than the whole bag: for tools
/// that read large bags once, such as `fluid_node render`. Errors name the file.
pub fn for_each_message(
    path: &Path,
    mut f: impl FnMut(BagMessage) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    for file in bag_files(path)? {
        file_for_each(&file, &mut f)?;
    }
    Ok(())
}

/// Every message of a bag (see [`bag_files`] for `path`), sorted by log time; the sort is
/// stable, so ties keep file order. Errors name the file.
pub fn read_messages(path: &Path) -> anyhow::Result<Vec<BagMessage>> {
    let mut all = Vec::new();
    for f in bag_files(path)? {
        all.extend(file_messages(&f)?);
    }
    all.sort_by_key(|m| m.log_time);
    Ok(all)
}

/// The provenance metadata record (`fluid_node`) and the scene YAML attachment of a bag's
/// first part; `None` if it has no such record. Every part carries the same provenance.
pub fn read_provenance(path: &Path) -> anyhow::Result<Option<RecordedProvenance>> {
    let files = bag_files(path)?;
    let first = &files[0];
    let bytes = read_file(first)?;
    Ok(provenance_of(&bytes))
}

/// Scans the records outside chunks, which is where metadata and attachments live; this works
/// on a damaged file too, up to the damage.
pub(crate) fn provenance_of(bytes: &[u8]) -> Option<RecordedProvenance> {
    let reader = mcap::read::LinearReader::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )
    .ok()?;
    let mut meta = None;
    let mut scene = None;
    for rec in reader {
        match rec {
            Ok(Record::Metadata(m)) if m.name == PROVENANCE_RECORD && meta.is_none() => {
                meta = Some(m.metadata)
            }
            Ok(Record::Attachment { header, data, .. })
                if header.media_type == SCENE_MEDIA_TYPE && scene.is_none() =>
            {
                scene = Some(String::from_utf8_lossy(&data).into_owned())
            }
            // Both are written before the first chunk, so the scan stops there (or at the
            // damage) without copying the chunks.
            Ok(Record::Chunk { .. }) | Ok(Record::DataEnd(_)) | Err(_) => break,
            _ => {}
        }
    }
    meta.map(|m| (m, scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_numbers_sort_numerically() {
        assert_eq!(part_number(Path::new("/x/bag_12.mcap")), Some(12));
        assert_eq!(part_number(Path::new("my_bag_3.mcap")), Some(3));
        assert_eq!(part_number(Path::new("bag.mcap")), None);
    }
}
