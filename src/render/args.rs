//! The `fluid_node render` command line: bags, output directory, frame selection, camera and
//! colour scale, parsed into [`RenderOptions`].

use super::{RenderOptions, Selection, Topics, View};
use anyhow::anyhow;
use std::path::PathBuf;

/// What `fluid_node render ARGS` asks for.
#[derive(Debug)]
pub enum RenderCommand {
    /// `--help` or `--version`: the text to print on stdout.
    Help(String),
    /// Render these bags.
    Run {
        bags: Vec<PathBuf>,
        options: RenderOptions,
    },
}

#[derive(clap::Parser)]
#[command(
    name = "fluid_node render",
    about = "PNG frames and contact sheets of recorded runs; two or more bags side by side",
    long_about = "PNG frames and contact sheets of recorded runs; two or more bags side by side.\n\n\
Particles are discs coloured by |ω| (the cloud's vorticity field) from blue (0) through yellow to \
red (--color-max and above), as in the paper's Fig. 5; bodies (the solid_points cloud) are drawn \
near black on white. Each frame shows one fluid cloud with the latest body cloud at or before \
its time, its simulated time and the colour scale. All frames, and all runs of a comparison, \
share one camera (the bounding box of every cloud in the time window) and one colour scale.\n\n\
One bag writes DIR/frame_0000.png, ... and DIR/contact_sheet.png (--sheet frames evenly spaced \
in time, --columns across, each with its time).\n\n\
Two or more bags (e.g. turbulence off / on, dissipation off / on) are compared at matching \
simulated times: the first bag's selected clouds set the times, the others take their nearest \
cloud within half their recording period. Each run's own frames go to DIR/<label>/, the \
side-by-side frames (labelled panels) to DIR/frame_NNNN.png, and DIR/contact_sheet.png has one \
column per run and one row per time. Old frame_NNNN.png files in those directories are removed.\n\n\
Example: fluid_node render runs/cube_off runs/cube_on --labels \"turbulence off,turbulence on\" --fps 10 --out pictures/cube",
    after_help = "Reads bags only; it starts no ROS node and speaks no DDS."
)]
struct RenderArgs {
    /// Bags to render: rosbag2 directories or bare .mcap files. Two or more: side by side.
    #[arg(required = true, value_name = "BAG")]
    bags: Vec<std::path::PathBuf>,
    /// Output directory (created).
    #[arg(short, long, value_name = "DIR")]
    out: std::path::PathBuf,
    /// Comma-separated labels, one per bag [default: the bags' names].
    #[arg(long, value_name = "A,B,...", value_delimiter = ',')]
    labels: Vec<String>,
    /// Render every K-th fluid cloud.
    #[arg(long, value_name = "K", default_value_t = 1, conflicts_with = "fps")]
    every: usize,
    /// Render HZ frames per second of simulated time (the first cloud at or after each tick).
    #[arg(long, value_name = "HZ")]
    fps: Option<f64>,
    /// Simulated time (s) of the first frame [default: the start of the bag].
    #[arg(long, value_name = "S")]
    start: Option<f64>,
    /// Simulated time (s) after which no frame is taken [default: the end of the bag].
    #[arg(long, value_name = "S")]
    end: Option<f64>,
    /// Width (px) of one run's frame; the height follows the scene's aspect.
    #[arg(long, value_name = "PX", default_value_t = 960)]
    width: u32,
    /// The plane shown: xz (x right, z up; 2D scenes), xy (from above) or yz (from +x).
    /// 3D clouds are projected orthographically, nearer particles drawn over farther.
    #[arg(long, default_value = "xz", value_parser = ["xz", "xy", "yz"])]
    view: String,
    /// |ω| (1/s) at the red end of the colour scale [default: the 99th percentile of the
    /// non-zero |ω| over the rendered time window of all bags].
    #[arg(long, value_name = "1/S")]
    color_max: Option<f32>,
    /// Particle disc radius (m) [default: 0.75 × the median spacing of the fluid particles,
    /// and of the body particles for the bodies].
    #[arg(long, value_name = "M")]
    radius: Option<f32>,
    /// The fluid cloud topic [default: the PointCloud2 topic ending in /points].
    #[arg(long, value_name = "TOPIC")]
    points_topic: Option<String>,
    /// The body cloud topic [default: the PointCloud2 topic ending in /solid_points].
    #[arg(long, value_name = "TOPIC")]
    solid_topic: Option<String>,
    /// Frames on the contact sheet; 0 writes none.
    #[arg(long, value_name = "N", default_value_t = 8)]
    sheet: usize,
    /// Columns of a one-run contact sheet.
    #[arg(long, value_name = "C", default_value_t = 4)]
    columns: usize,
    /// Draw bodies over the fluid whatever their depth: a body submerged in a 3D scene is
    /// otherwise hidden by the water in front of it.
    #[arg(long)]
    bodies_on_top: bool,
    /// Only fluid particles whose coordinate along the viewing axis (y for xz, z for xy, x
    /// for yz) lies in [LO, HI] m: a section through a 3D scene.
    #[arg(long, value_name = "LO:HI", value_parser = parse_slab)]
    slab: Option<(f32, f32)>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// Parses the arguments after `render`. A bad argument is an error with clap's message; the
/// view is checked here, so every option error comes before any bag is read.
pub fn parse(argv: &[String]) -> anyhow::Result<RenderCommand> {
    use clap::Parser;
    let words = std::iter::once("fluid_node render".to_string()).chain(argv.iter().cloned());
    let a = match RenderArgs::try_parse_from(words) {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => return Ok(RenderCommand::Help(e.to_string())),
        Err(e) => return Err(anyhow!("{e}")),
    };
    let options = RenderOptions {
        out: a.out,
        labels: a.labels,
        selection: a.fps.map_or(Selection::Every(a.every), Selection::Fps),
        start: a.start,
        end: a.end,
        width: a.width,
        view: a.view.parse::<View>().map_err(anyhow::Error::msg)?,
        color_max: a.color_max,
        radius: a.radius,
        topics: Topics {
            points: a.points_topic,
            solid: a.solid_topic,
        },
        sheet_frames: a.sheet,
        sheet_columns: a.columns,
        bodies_on_top: a.bodies_on_top,
        slab: a.slab,
        progress: !a.quiet,
    };
    Ok(RenderCommand::Run {
        bags: a.bags,
        options,
    })
}

/// `--slab LO:HI` (m), LO ≤ HI.
fn parse_slab(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("--slab {s}: expected LO:HI in m, LO ≤ HI (e.g. -0.02:0.02)");
    let (lo, hi) = s.split_once(':').ok_or_else(bad)?;
    let (lo, hi): (f32, f32) = (
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
    );
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(bad());
    }
    Ok((lo, hi))
}
