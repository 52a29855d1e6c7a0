//! `bag info`: what a bag holds and how it was made, for a person to read.

use std::fmt;
use std::path::{Path, PathBuf};

use super::metadata::{BagSummary, Qos};
use super::read::{bag_files, provenance_of, read_file};
use super::recover::{merge, tally_file};

/// A bag's contents and provenance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagInfo {
    pub path: PathBuf,
    /// Counts read from the parts themselves (not from `metadata.yaml`).
    pub summary: BagSummary,
    /// Parts that are damaged (killed recording), with why reading stopped; counted up to the
    /// damage.
    pub damaged: Vec<(PathBuf, String)>,
    pub scene_file: Option<String>,
    pub command_line: Option<String>,
    /// Node parameters (`param.<name>` of the metadata record), by name.
    pub parameters: Vec<(String, String)>,
    pub scene_yaml: Option<String>,
}

/// Reads the bag at `path` (a rosbag2 directory or a bare `.mcap`), damaged parts included.
pub fn info(path: &Path) -> anyhow::Result<BagInfo> {
    let mut summary = BagSummary::default();
    let mut damaged = Vec::new();
    let mut provenance = None;
    for f in bag_files(path)? {
        let bytes = read_file(&f)?;
        if provenance.is_none() {
            provenance = provenance_of(&bytes);
        }
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (view, s) = tally_file(&bytes, name);
        // A complete file ends its data section cleanly and has its footer.
        let complete = s.stopped.is_none() && mcap::read::footer(&bytes).is_ok();
        if !complete {
            let why = s
                .stopped
                .unwrap_or_else(|| "no footer (summary missing)".into());
            damaged.push((f.clone(), why));
        }
        merge(&mut summary, view);
    }
    let (meta, scene_yaml) = match provenance {
        Some((m, s)) => (m, s),
        None => (Default::default(), None),
    };
    Ok(BagInfo {
        path: path.to_path_buf(),
        summary,
        damaged,
        scene_file: meta.get("scene_file").cloned(),
        command_line: meta.get("command_line").cloned(),
        parameters: meta
            .iter()
            .filter_map(|(k, v)| k.strip_prefix("param.").map(|k| (k.to_string(), v.clone())))
            .collect(),
        scene_yaml,
    })
}

fn secs(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

impl fmt::Display for BagInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.summary;
        writeln!(f, "bag:       {}", self.path.display())?;
        write!(f, "files:     ")?;
        for (i, file) in s.files.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            write!(f, "{sep}{} ({} messages)", file.path, file.message_count)?;
        }
        writeln!(f)?;
        writeln!(f, "messages:  {}", s.message_count())?;
        let (start, end) = s.time_range().unwrap_or((0, 0));
        writeln!(f, "duration:  {:.3} s", secs(end - start))?;
        writeln!(f, "start:     {:.3} s (simulated time)", secs(start))?;
        for (p, why) in &self.damaged {
            writeln!(
                f,
                "damaged:   {} ({why}); counted up to the damage, run recovery",
                p.display()
            )?;
        }
        writeln!(f, "topics:")?;
        let width = s.topics.iter().map(|t| t.name.len()).max().unwrap_or(0);
        let twidth = s
            .topics
            .iter()
            .map(|t| t.type_name.len())
            .max()
            .unwrap_or(0);
        for t in &s.topics {
            let qos = match Qos::from_rosbag2_yaml(&t.offered_qos_profiles) {
                Some(q) => format!(
                    "{}, {}, depth {}",
                    if q.reliable {
                        "reliable"
                    } else {
                        "best effort"
                    },
                    if q.transient_local {
                        "transient local"
                    } else {
                        "volatile"
                    },
                    q.depth
                ),
                None => "QoS unknown".into(),
            };
            writeln!(
                f,
                "  {:width$}  {:twidth$}  {:>6} messages  ({qos})",
                t.name, t.type_name, t.message_count
            )?;
        }
        writeln!(f, "made by:")?;
        match &self.scene_file {
            Some(sf) => writeln!(f, "  scene file:   {sf}")?,
            None => writeln!(f, "  (no fluid_node provenance record)")?,
        }
        if let Some(cl) = &self.command_line {
            writeln!(f, "  command line: {cl}")?;
        }
        for (k, v) in &self.parameters {
            writeln!(f, "  param {k} = {v}")?;
        }
        if let Some(y) = &self.scene_yaml {
            writeln!(f, "  scene:")?;
            for line in y.lines() {
                writeln!(f, "    {line}")?;
            }
        }
        Ok(())
    }
}
