//! Pictures of recorded runs: `fluid_node render` turns the fluid and body
//! clouds of one bag into PNG frames and a contact sheet, or two or more bags (turbulence off /
//! on, dissipation off / on) into side-by-side frames and sheets at matching simulated times.
//! Particles are splatted as discs coloured by |ω| from blue (0) through yellow to red (large),
//! as in the paper's Fig. 5; bodies are drawn near black.
//!
//! Two passes over each bag, one part in memory at a time:
//! 1. [`survey`](mod@survey): topics, fluid-cloud times, the bounding box and an |ω| sample, so
//!    that every frame (and every run of a comparison) shares one camera and one colour scale;
//! 2. the frames, each drawn ([`frame`]) from its fluid cloud and the latest body cloud at or
//!    before its time, and encoded in parallel.
//!
//! With several bags each run's frames go to `<out>/<label>/` and the combined frames
//! ([`sheet::side_by_side`]) to `<out>/`; the combining reads the PNGs back, so memory does not
//! grow with the number of frames.

pub mod args;
pub mod colormap;
pub mod frame;
pub mod points;
pub mod sheet;
pub mod survey;
pub mod text;

pub use frame::{Camera, Look, View};
pub use survey::Topics;

use crate::bag::for_each_message;
use anyhow::{bail, Context};
use frame::{draw_plot, with_caption};
use image::RgbImage;
use indicatif::{ProgressBar, ProgressStyle};
use points::{decode, Particle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use survey::{median_spacing, quantile, survey, BagSurvey, CLOUD_TYPE};

/// Which fluid clouds become frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Selection {
    /// Every k-th cloud in the time window (1: all).
    Every(usize),
    /// One cloud per 1/hz of simulated time: the first at or after each tick.
    Fps(f64),
}

/// What to render and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output directory (created).
    pub out: PathBuf,
    /// One label per bag (side-by-side headers and sub-directories); empty: the bags' names.
    pub labels: Vec<String>,
    pub selection: Selection,
    /// Simulated-time window (s).
    pub start: Option<f64>,
    pub end: Option<f64>,
    /// Width of one run's frame (px).
    pub width: u32,
    pub view: View,
    /// |ω| (1/s) at the red end; `None`: the 99th percentile of the non-zero |ω| of all runs.
    pub color_max: Option<f32>,
    /// Disc radius (m) of fluid and body particles; `None`: 0.75 × the median particle spacing
    /// of the first fluid cloud, and of the first body cloud for the bodies.
    pub radius: Option<f32>,
    pub topics: Topics,
    /// Frames on the contact sheet (0: no sheet).
    pub sheet_frames: usize,
    /// Columns of a one-run contact sheet (a side-by-side sheet has one column per run).
    pub sheet_columns: usize,
    /// Bodies drawn over all fluid particles, whatever their depth (3D scenes).
    pub bodies_on_top: bool,
    /// Only fluid particles with their coordinate along the viewing axis in [lo, hi] (m).
    pub slab: Option<(f32, f32)>,
    /// Show a progress bar on stderr (indicatif hides it when stderr is not a terminal).
    pub progress: bool,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            out: PathBuf::from("render"),
            labels: vec![],
            selection: Selection::Every(1),
            start: None,
            end: None,
            width: 960,
            view: View::Xz,
            color_max: None,
            radius: None,
            topics: Topics::default(),
            sheet_frames: 8,
            sheet_columns: 4,
            bodies_on_top: false,
            slab: None,
            progress: true,
        }
    }
}

/// What a render wrote.
#[derive(Clone, Debug)]
pub struct RenderReport {
    /// The frames in `out` (side by side when several bags), in time order.
    pub frames: Vec<PathBuf>,
    /// Simulated time (s) of each frame (of the first bag's cloud).
    pub times: Vec<f64>,
    /// Per bag with several bags: its own frames under `out/<label>/`; empty with one bag.
    pub panels: Vec<Vec<PathBuf>>,
    pub labels: Vec<String>,
    pub contact_sheet: Option<PathBuf>,
    /// Camera, disc radius and colour scale shared by every frame.
    pub look: Look,
    /// The fluid and body topics of each bag.
    pub topics: Vec<(String, Option<String>)>,
}

impl std::fmt::Display for RenderReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let out = self
            .frames
            .first()
            .and_then(|p| p.parent())
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        write!(f, "{} frames", self.frames.len())?;
        if let (Some(a), Some(b)) = (self.times.first(), self.times.last()) {
            write!(f, " (t = {a:.3} .. {b:.3} s)")?;
        }
        write!(
            f,
            " in {out}, {}×{} px per run, |ω| scale 0..{} 1/s, disc radius {:.4} m (bodies {:.4} m)",
            self.look.camera.width,
            self.look.camera.height + frame::STRIP,
            frame::short(self.look.color_max),
            self.look.radius,
            self.look.body_radius
        )?;
        for (label, (points, solid)) in self.labels.iter().zip(&self.topics) {
            write!(
                f,
                "\n  {label}: {points}, bodies {}",
                solid.as_deref().unwrap_or("none")
            )?;
        }
        if let Some(s) = &self.contact_sheet {
            write!(f, "\ncontact sheet {}", s.display())?;
        }
        Ok(())
    }
}

/// The file name of frame `k`.
pub fn frame_name(k: usize) -> String {
    format!("frame_{k:04}.png")
}

/// Frame `k`'s times: indices into `times` (ns) picked by `selection`.
pub fn select(times: &[u64], selection: Selection) -> Vec<usize> {
    match selection {
        Selection::Every(k) => (0..times.len()).step_by(k.max(1)).collect(),
        Selection::Fps(hz) => {
            let period = 1e9 / hz;
            let Some(&t0) = times.first() else {
                return vec![];
            };
            let mut next = t0 as f64;
            let mut out = vec![];
            for (i, &t) in times.iter().enumerate() {
                // 1 µs of slack: recorded stamps are rounded to the nanosecond.
                if t as f64 >= next - 1e3 {
                    out.push(i);
                    while next - 1e3 <= t as f64 {
                        next += period;
                    }
                }
            }
            out
        }
    }
}

/// For each frame time, the index of the nearest of `times` within `tolerance` ns.
fn match_times(frames: &[u64], times: &[u64], tolerance: u64) -> Vec<Option<usize>> {
    frames
        .iter()
        .map(|&t| {
            let i = times.partition_point(|&x| x < t);
            [i.checked_sub(1), (i < times.len()).then_some(i)]
                .into_iter()
                .flatten()
                .min_by_key(|&j| times[j].abs_diff(t))
                .filter(|&j| times[j].abs_diff(t) <= tolerance)
        })
        .collect()
}

fn median_gap(times: &[u64]) -> Option<u64> {
    let gaps: Vec<f32> = times.windows(2).map(|w| (w[1] - w[0]) as f32).collect();
    quantile(&gaps, 0.5).map(|g| g as u64)
}

/// A label usable as a directory name.
fn dir_name(label: &str) -> String {
    let s: String = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with('.') {
        format!("_{s}")
    } else {
        s
    }
}

/// Removes `frame_NNNN.png` files of an earlier render from `dir`, so the directory holds this
/// render's frames only.
fn clear_frames(dir: &Path) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let digits = name
            .strip_prefix("frame_")
            .and_then(|n| n.strip_suffix(".png"));
        if digits.is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit())) {
            std::fs::remove_file(e.path())
                .with_context(|| format!("removing old frame {}", e.path().display()))?;
        }
    }
    Ok(())
}

fn bar(progress: bool, len: u64, what: &str) -> ProgressBar {
    if !progress {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} frames, {eta} left")
            .expect("progress template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn save(img: &RgbImage, path: &Path) -> anyhow::Result<()> {
    img.save(path)
        .with_context(|| format!("writing {}", path.display()))
}

fn load(path: &Path) -> anyhow::Result<RgbImage> {
    Ok(image::open(path)
        .with_context(|| format!("reading {}", path.display()))?
        .to_rgb8())
}

/// One frame waiting to be drawn.
struct Job {
    time: u64,
    fluid: Vec<Particle>,
    bodies: Arc<Vec<Particle>>,
    paths: Vec<PathBuf>,
}

/// Draws and writes a batch of frames in parallel.
fn draw_batch(jobs: &mut Vec<Job>, look: &Look, progress: &ProgressBar) -> anyhow::Result<()> {
    jobs.par_iter()
        .map(|job| {
            let img = with_caption(
                &draw_plot(look, &job.fluid, &job.bodies),
                job.time as f64 * 1e-9,
                look.color_max,
            );
            for p in &job.paths {
                save(&img, p)?;
            }
            progress.inc(job.paths.len() as u64);
            Ok(())
        })
        .collect::<anyhow::Result<()>>()?;
    jobs.clear();
    Ok(())
}

/// The second pass over one bag: writes `paths[i]` (one or more files) for each fluid cloud `i`
/// in the window that has any.
fn render_bag(
    s: &BagSurvey,
    window: (u64, u64),
    paths: &[Vec<PathBuf>],
    look: &Look,
    progress: &ProgressBar,
) -> anyhow::Result<()> {
    let batch = 2 * rayon::current_num_threads();
    let mut jobs: Vec<Job> = Vec::with_capacity(batch);
    let mut pending: Option<(u64, Vec<u8>, usize)> = None;
    let mut bodies: Arc<Vec<Particle>> = Arc::new(vec![]);
    let mut bodies_raw: Option<(u64, Vec<u8>)> = None;
    let mut bodies_decoded = true;
    let mut index = 0usize;
    let what = |topic: &str, t: u64| {
        let bag = s.bag.display().to_string();
        let topic = topic.to_string();
        move || format!("{bag}: {topic} at t = {:.6} s", t as f64 * 1e-9)
    };
    // A frame is drawn once a later message shows that no body cloud of its time is to come.
    let flush = |pending: &mut Option<(u64, Vec<u8>, usize)>,
                 bodies_raw: &Option<(u64, Vec<u8>)>,
                 bodies: &mut Arc<Vec<Particle>>,
                 bodies_decoded: &mut bool,
                 jobs: &mut Vec<Job>|
     -> anyhow::Result<()> {
        let Some((time, data, i)) = pending.take() else {
            return Ok(());
        };
        if !*bodies_decoded {
            if let (Some((t, raw)), Some(topic)) = (bodies_raw, &s.solid_topic) {
                *bodies = Arc::new(decode(raw, &what(topic, *t))?);
            }
            *bodies_decoded = true;
        }
        jobs.push(Job {
            time,
            fluid: decode(&data, &what(&s.points_topic, time))?,
            bodies: Arc::clone(bodies),
            paths: paths[i].clone(),
        });
        if jobs.len() >= batch {
            draw_batch(jobs, look, progress)?;
        }
        Ok(())
    };
    for_each_message(&s.bag, |m| {
        if m.type_name != CLOUD_TYPE {
            return Ok(());
        }
        if pending.as_ref().is_some_and(|p| m.log_time > p.0) {
            flush(
                &mut pending,
                &bodies_raw,
                &mut bodies,
                &mut bodies_decoded,
                &mut jobs,
            )?;
        }
        if Some(&m.topic) == s.solid_topic.as_ref() && m.log_time <= window.1 {
            bodies_raw = Some((m.log_time, m.data));
            bodies_decoded = false;
        } else if m.topic == s.points_topic && (window.0..=window.1).contains(&m.log_time) {
            let i = index;
            index += 1;
            if paths.get(i).is_some_and(|p| !p.is_empty()) {
                flush(
                    &mut pending,
                    &bodies_raw,
                    &mut bodies,
                    &mut bodies_decoded,
                    &mut jobs,
                )?;
                pending = Some((m.log_time, m.data, i));
            }
        }
        Ok(())
    })?;
    flush(
        &mut pending,
        &bodies_raw,
        &mut bodies,
        &mut bodies_decoded,
        &mut jobs,
    )?;
    draw_batch(&mut jobs, look, progress)
}

/// Renders `bags` as [`RenderOptions`] says; see the module documentation.
pub fn render(bags: &[PathBuf], opts: &RenderOptions) -> anyhow::Result<RenderReport> {
    if bags.is_empty() {
        bail!("no bag to render");
    }
    match opts.selection {
        Selection::Every(0) => bail!("--every must be at least 1"),
        Selection::Fps(hz) if !(hz > 0.0 && hz.is_finite()) => {
            bail!("--fps {hz}: expected a positive rate")
        }
        _ => {}
    }
    if opts.width < 64 {
        bail!("--width {}: at least 64 pixels", opts.width);
    }
    let labels: Vec<String> = if opts.labels.is_empty() {
        bags.iter()
            .map(|b| {
                let name = b.file_stem().unwrap_or(b.as_os_str());
                name.to_string_lossy().into_owned()
            })
            .collect()
    } else if opts.labels.len() == bags.len() {
        opts.labels.clone()
    } else {
        bail!(
            "--labels: {} labels for {} bags",
            opts.labels.len(),
            bags.len()
        );
    };
    let dirs: Vec<String> = labels.iter().map(|l| dir_name(l)).collect();
    for (i, d) in dirs.iter().enumerate() {
        if dirs[..i].contains(d) {
            bail!("two bags are both labelled {d:?}; give each its own with --labels a,b,...");
        }
    }
    let sec = |s: f64| (s.max(0.0) * 1e9).round() as u64;
    let window = (opts.start.map_or(0, sec), opts.end.map_or(u64::MAX, sec));
    if window.0 > window.1 {
        bail!("--start is after --end");
    }

    // Pass 1: what every frame shares.
    let spinner = if opts.progress {
        let s = ProgressBar::new_spinner();
        s.enable_steady_tick(std::time::Duration::from_millis(200));
        s
    } else {
        ProgressBar::hidden()
    };
    let mut surveys = Vec::with_capacity(bags.len());
    for b in bags {
        spinner.set_message(format!("reading {}", b.display()));
        spinner.tick();
        surveys.push(survey(b, &opts.topics, window)?);
    }
    spinner.finish_and_clear();
    let mut min = surveys[0].min;
    let mut max = surveys[0].max;
    for s in &surveys[1..] {
        for k in 0..3 {
            min[k] = min[k].min(s.min[k]);
            max[k] = max[k].max(s.max[k]);
        }
    }
    let diagonal = (0..3)
        .map(|k| (max[k] - min[k]).powi(2))
        .sum::<f32>()
        .sqrt();
    // 0.75 spacings: neighbours' discs overlap, so a lattice, and a lattice turned by 45°,
    // reads as a continuum, while single particles stay visible.
    let radius = opts.radius.unwrap_or_else(|| {
        median_spacing(&surveys[0].first_cloud).map_or(diagonal / 400.0, |s| 0.75 * s)
    });
    if !(radius > 0.0 && radius.is_finite()) {
        bail!("--radius {radius}: expected a positive length in m");
    }
    let body_radius = match opts.radius {
        Some(r) => r,
        None => surveys
            .iter()
            .find_map(|s| median_spacing(&s.first_bodies))
            .map_or(radius, |s| 0.75 * s),
    };
    let color_max = match opts.color_max {
        Some(c) if c > 0.0 && c.is_finite() => c,
        Some(c) => bail!("--color-max {c}: expected a positive |ω| in 1/s"),
        None => {
            // Most fluid carries no vorticity; the scale follows the particles that do.
            let nonzero: Vec<f32> = surveys
                .iter()
                .flat_map(|s| s.omega_samples.iter().copied().filter(|w| *w > 0.0))
                .collect();
            quantile(&nonzero, 0.99).filter(|c| *c > 0.0).unwrap_or(1.0)
        }
    };
    let look = Look {
        camera: Camera::new(opts.view, min, max, radius.max(body_radius), opts.width),
        radius,
        body_radius,
        color_max,
        bodies_on_top: opts.bodies_on_top,
        slab: opts.slab,
    };

    // Which cloud of each bag goes into which frame.
    let first = &surveys[0].fluid_times;
    let frame_times: Vec<u64> = select(first, opts.selection)
        .into_iter()
        .map(|i| first[i])
        .collect();
    let picks: Vec<Vec<Option<usize>>> = surveys
        .iter()
        .map(|s| {
            let tolerance = median_gap(&s.fluid_times)
                .or_else(|| median_gap(first))
                .map_or(u64::MAX, |g| g / 2);
            match_times(&frame_times, &s.fluid_times, tolerance)
        })
        .collect();

    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating output directory {}", opts.out.display()))?;
    clear_frames(&opts.out)?;
    let compare = bags.len() > 1;
    let frames: Vec<PathBuf> = (0..frame_times.len())
        .map(|k| opts.out.join(frame_name(k)))
        .collect();
    let mut panels: Vec<Vec<PathBuf>> = vec![];
    let total = (frame_times.len() * bags.len()) as u64;
    let progress = bar(opts.progress, total, "rendering");
    for (b, s) in surveys.iter().enumerate() {
        let dir = if compare {
            opts.out.join(&dirs[b])
        } else {
            opts.out.clone()
        };
        if compare {
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("creating output directory {}", dir.display()))?;
            clear_frames(&dir)?;
        }
        let mut paths: Vec<Vec<PathBuf>> = vec![vec![]; s.fluid_times.len()];
        for (k, pick) in picks[b].iter().enumerate() {
            if let Some(i) = pick {
                paths[*i].push(dir.join(frame_name(k)));
            }
        }
        if compare {
            panels.push(
                (0..frame_times.len())
                    .map(|k| dir.join(frame_name(k)))
                    .collect(),
            );
        }
        progress.set_message(labels[b].clone());
        render_bag(s, window, &paths, &look, &progress)?;
        // Frames with no cloud of this bag near their time.
        progress.inc(picks[b].iter().filter(|p| p.is_none()).count() as u64);
    }
    progress.finish_and_clear();

    let panel_size = (look.camera.width, look.camera.height + frame::STRIP);
    let panel = |b: usize, k: usize| -> anyhow::Result<RgbImage> {
        match picks[b][k] {
            Some(_) => load(&panels[b][k]),
            None => Ok(sheet::blank(
                panel_size.0,
                panel_size.1,
                &format!("no cloud near t = {:.3} s", frame_times[k] as f64 * 1e-9),
            )),
        }
    };
    if compare {
        let progress = bar(opts.progress, frames.len() as u64, "side by side");
        (0..frames.len())
            .into_par_iter()
            .map(|k| {
                let row = (0..bags.len())
                    .map(|b| panel(b, k))
                    .collect::<anyhow::Result<Vec<_>>>()?;
                save(&sheet::side_by_side(&row, &labels, color_max), &frames[k])?;
                progress.inc(1);
                Ok(())
            })
            .collect::<anyhow::Result<()>>()?;
        progress.finish_and_clear();
    }

    let contact_sheet = if opts.sheet_frames > 0 && !frames.is_empty() {
        let chosen = sheet::evenly_spaced(frames.len(), opts.sheet_frames);
        let plot_only = |img: RgbImage| {
            image::imageops::crop_imm(&img, 0, 0, img.width(), look.camera.height).to_image()
        };
        let mut cells = vec![];
        for &k in &chosen {
            for b in 0..bags.len() {
                let img = if compare {
                    panel(b, k)?
                } else {
                    load(&frames[k])?
                };
                let t = match picks[b][k] {
                    Some(i) => surveys[b].fluid_times[i],
                    None => frame_times[k],
                };
                cells.push((plot_only(img), format!("t = {:.3} s", t as f64 * 1e-9)));
            }
        }
        let (columns, header) = if compare {
            (bags.len(), Some(labels.as_slice()))
        } else {
            (opts.sheet_columns.clamp(1, cells.len().max(1)), None)
        };
        let tile = (look.camera.width / 2).max(64);
        let img = sheet::contact_sheet(&cells, columns, tile, header, color_max);
        let path = opts.out.join("contact_sheet.png");
        save(&img, &path)?;
        Some(path)
    } else {
        None
    };

    Ok(RenderReport {
        frames,
        times: frame_times.iter().map(|&t| t as f64 * 1e-9).collect(),
        panels,
        labels,
        contact_sheet,
        look,
        topics: surveys
            .iter()
            .map(|s| (s.points_topic.clone(), s.solid_topic.clone()))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections() {
        let t: Vec<u64> = (0..10).map(|k| k * 100_000_000).collect(); // 10 Hz
        assert_eq!(select(&t, Selection::Every(3)), vec![0, 3, 6, 9]);
        assert_eq!(select(&t, Selection::Fps(5.0)), vec![0, 2, 4, 6, 8]);
        assert_eq!(select(&t, Selection::Fps(100.0)).len(), 10);
        // 3 Hz from 10 Hz: the first cloud at or after each tick.
        assert_eq!(select(&t, Selection::Fps(3.0)), vec![0, 4, 7]);
    }

    #[test]
    fn matching_times_take_the_nearest_within_tolerance() {
        let a = [0, 100, 200, 300];
        let b = [2, 98, 210];
        assert_eq!(
            match_times(&a, &b, 50),
            vec![Some(0), Some(1), Some(2), None]
        );
    }

    #[test]
    fn labels_become_directory_names() {
        assert_eq!(dir_name("turbulence on"), "turbulence_on");
        assert_eq!(dir_name(".."), "_..");
        assert_eq!(dir_name("a/b"), "a_b");
    }
}
