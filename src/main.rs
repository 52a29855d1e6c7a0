//! fluid_node: the ROS 2 node. Command line in the `ros2 run` style (`fluid_node --help`, parsed by
//! `fluid_node::ros`); with no arguments it runs the embedded default scene. Everything here is
//! glue: command line → scene → world → `ros::node::run` → summary.

use anyhow::{bail, Context};
use fluid_node::bag::Provenance;
use fluid_node::ros::bridge::{to_ros, BridgeOptions, Discovery};
use fluid_node::ros::names::NodeIdentity;
use fluid_node::ros::node::{RunIo, RunSettings};
use fluid_node::ros::record::Recorder;
use fluid_node::ros::{Invocation, NodeConfig, Reliability};
use fluid_node::scene::{build, embedded, Scene};
use fluid_node::with_world;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn main() {
    // A clear one-line error and a non-zero exit, never a backtrace.
    if let Err(e) = run() {
        eprintln!("fluid_node: error: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> anyhow::Result<()> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut args = match fluid_node::ros::from_command_line(&argv)? {
        Invocation::Run(cfg) => cfg,
        Invocation::Help => {
            print!("{}", fluid_node::ros::help_text());
            return Ok(());
        }
        Invocation::Bag(a) => return bag_command(&a),
        Invocation::Render(a) => return render_command(&a),
    };
    if args.use_sim_time {
        bail!("use_sim_time:=true: fluid_node publishes /clock itself and runs on its own simulated time; leave use_sim_time false");
    }
    if args.threads > 0 {
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build_global()
            .context("thread pool")?;
    }
    let (text, file) = match &args.scene {
        Some(path) => (
            std::fs::read_to_string(path).with_context(|| format!("reading scene {path}"))?,
            path.clone(),
        ),
        None => {
            let dir = embedded::extract_package()
                .context("writing the embedded default scene's URDF to the temporary directory")?;
            args.scene_overrides.insert(
                0,
                ("packages.fluid_node".into(), format!("'{}'", dir.display())),
            );
            (
                embedded::DEFAULT_SCENE.to_string(),
                embedded::DEFAULT_SCENE_NAME.to_string(),
            )
        }
    };
    let scene = Scene::from_yaml(&text, &file, &args.scene_overrides)?;
    args.duration.get_or_insert(scene.time.duration);
    let mut settings = RunSettings {
        params: (*args).clone(),
        duration: args.duration_or(scene.time.duration),
        // `--log-level warn` (or higher) keeps the once-a-second progress lines quiet.
        progress: args
            .ros
            .log_level
            .is_none_or(|l| l <= fluid_node::ros::LogLevel::Info),
    };
    let mut world = build(&scene, &file)?;
    // The bag directory is made before the node joins the DDS graph: a bad path fails fast.
    let recorder = if args.record.enabled {
        let dir = std::path::PathBuf::from(&args.record.path);
        let mut parameters: Vec<(String, String)> = args
            .parameters()
            .into_iter()
            .map(|p| (p.name, p.value.to_string()))
            .collect();
        parameters.extend(args.scene_overrides.iter().cloned());
        let provenance = Provenance {
            scene_file: file.clone(),
            scene_yaml: text.clone(),
            parameters,
            command_line: std::env::args().collect(),
        };
        let r = Recorder::create(
            &dir,
            args.record.max_bytes,
            &args.record.topics,
            &provenance,
        )
        .with_context(|| format!("record.path {}", dir.display()))?;
        eprintln!("fluid_node: recording to {}", dir.display());
        Some(r)
    } else {
        None
    };
    // Bound before the node joins the DDS graph, like the bag: a taken port fails fast.
    let foxglove = if args.foxglove.enabled {
        let (address, port) = (&args.foxglove.address, args.foxglove.port);
        let f = fluid_node::ros::foxglove::Foxglove::start(address, port)
            .context("foxglove.address and foxglove.port")?;
        eprintln!(
            "fluid_node: Foxglove: open ws://{address}:{} in the Foxglove app",
            f.port()
        );
        Some(f)
    } else {
        None
    };
    let io = RunIo {
        recorder,
        foxglove,
        replay: args
            .replay
            .bag
            .as_ref()
            .map(|b| (std::path::PathBuf::from(b), args.replay.offset)),
    };
    // SIGINT and SIGTERM end the run between steps: outputs are finished, exit code 0.
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("installing signal handlers")?;
    }
    let discovery = Discovery::from_env(|k| std::env::var(k).ok())?;
    let summary = with_world!(&mut world, w => {
        eprintln!(
            "fluid_node: {file}: {}D, {} fluid, {} wall and {} body particles, {} s",
            scene.dim,
            w.fluid.len(),
            w.first_body_particle(),
            w.walls.len() - w.first_body_particle(),
            settings.duration
        );
        for warning in &w.warnings {
            eprintln!("fluid_node: warning: {warning}");
        }
        if w.removed_at_spawn > 0 {
            eprintln!("fluid_node: removed {} fluid particles spawned inside walls and bodies", w.removed_at_spawn);
        }
        let options = bridge_options(w, discovery.clone(), &args);
        fluid_node::ros::node::run(&mut **w, &scene, &file, &mut settings, &options, io, Arc::clone(&stop))?
    });
    let n = summary.steps.max(1) as f64;
    println!(
        "simulated {:.3} s in {:.2} s of wall time (real-time factor {:.3}), {} steps, {:.2} ms per step, {:.2} ms per step building and publishing messages",
        summary.sim_time,
        summary.wall_time,
        summary.sim_time / summary.wall_time.max(1e-9),
        summary.steps,
        1e3 * summary.wall_time / n,
        1e3 * summary.publish_time / n
    );
    if let Some(fox) = &summary.foxglove {
        if let (Some((step, work)), cloud) = (fox.medians(|_| true), fox.medians(|c| c)) {
            let mut line = format!(
                "foxglove: median {:.3} ms of Foxglove work per step, {:.2}% of the median step ({:.2} ms)",
                1e3 * work,
                100.0 * work / step.max(1e-12),
                1e3 * step
            );
            if let Some((cstep, cwork)) = cloud {
                line.push_str(&format!(
                    "; on steps with clouds, median {:.3} ms ({:.2}% of their median step, {:.2} ms)",
                    1e3 * cwork,
                    100.0 * cwork / cstep.max(1e-12),
                    1e3 * cstep
                ));
            }
            line.push_str(&format!("; {:.2}% of all step time", 100.0 * fox.share()));
            println!("{line}");
        }
    }
    for (link, f, t) in &summary.peak_wrench {
        println!("peak wrench on {link}: |F| {f:.3} N, |τ| {t:.4} N·m");
    }
    if let Some(bag) = &summary.bag {
        let counts: Vec<String> = bag.counts.iter().map(|(t, n)| format!("{t} {n}")).collect();
        match &bag.finished {
            Ok(n) => println!(
                "bag {}: {n} messages ({})",
                bag.dir.display(),
                counts.join(", ")
            ),
            Err(e) => eprintln!(
                "fluid_node: warning: bag {} could not be finished: {e}; `fluid_node bag recover {}` rewrites what was written",
                bag.dir.display(),
                bag.dir.display()
            ),
        }
    }
    if summary.stopped_by_signal {
        eprintln!("fluid_node: stopped by signal");
    }
    Ok(())
}

fn bridge_options<const D: usize>(
    w: &fluid_node::sim::world::World<D>,
    discovery: Discovery,
    cfg: &NodeConfig,
) -> BridgeOptions {
    use fluid_node::sim::bodies::BodyKind;
    let list = &w.bodies.list;
    // A rig's root link takes pose commands unless the fluid moves it (dynamic, deformable).
    let pose_links = w
        .bodies
        .rigs
        .iter()
        .filter(|r| {
            !list
                .iter()
                .any(|b| b.name == r.root_link && b.kind != BodyKind::Kinematic)
        })
        .map(|r| r.root_link.clone())
        .collect();
    let params = cfg.parameters();
    BridgeOptions {
        identity: NodeIdentity {
            name: cfg.ros.effective_node_name().to_string(),
            namespace: cfg.ros.effective_namespace().to_string(),
        },
        remaps: cfg.ros.remaps.clone(),
        discovery,
        points_reliable: cfg.points_qos.reliability == Reliability::Reliable,
        points_depth: cfg.points_qos.depth,
        runtime: params
            .iter()
            .filter(|p| !p.read_only)
            .map(|p| p.name.clone())
            .collect(),
        parameters: params
            .iter()
            .filter(|p| p.name != "use_sim_time")
            .map(|p| (p.name.clone(), to_ros(&p.value)))
            .collect(),
        wrench_links: list.iter().map(|b| b.name.clone()).collect(),
        probes: w.probes().iter().map(|p| p.name.clone()).collect(),
        pose_links,
        wrench_cmd_links: list
            .iter()
            .filter(|b| b.kind == BodyKind::Dynamic)
            .map(|b| b.name.clone())
            .collect(),
    }
}

/// `fluid_node bag info <path>` and `fluid_node bag recover <dir>`.
fn bag_command(argv: &[String]) -> anyhow::Result<()> {
    #[derive(clap::Parser)]
    #[command(
        name = "fluid_node bag",
        about = "Inspect and repair the node's rosbag2 (MCAP) bags"
    )]
    enum BagCommand {
        /// Topics, types, counts, duration, and the scene and parameters that made the bag.
        Info {
            /// A rosbag2 directory or a bare .mcap file.
            path: std::path::PathBuf,
        },
        /// Rewrites the intact chunks of a killed recording into a valid bag, in place.
        Recover {
            /// The rosbag2 directory the node was recording to.
            dir: std::path::PathBuf,
        },
    }
    use clap::Parser;
    let words = std::iter::once("fluid_node bag".to_string()).chain(argv.iter().cloned());
    match BagCommand::try_parse_from(words) {
        Ok(BagCommand::Info { path }) => say(&fluid_node::bag::info(&path)?),
        Ok(BagCommand::Recover { dir }) => say(&fluid_node::bag::recover(&dir)?),
        Err(e) if !e.use_stderr() => {
            print!("{e}");
            Ok(())
        }
        Err(e) => bail!("{e}"),
    }
}

/// `fluid_node render <bag>... --out <dir>`: PNG frames and contact sheets of recorded runs
/// (`fluid_node::render`). Reads files only; it joins no DDS graph.
fn render_command(argv: &[String]) -> anyhow::Result<()> {
    use fluid_node::render::args::{parse, RenderCommand};
    match parse(argv)? {
        RenderCommand::Help(text) => {
            print!("{text}");
            Ok(())
        }
        RenderCommand::Run { bags, options } => say(&fluid_node::render::render(&bags, &options)?),
    }
}

/// Prints to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
fn say(text: &dyn std::fmt::Display) -> anyhow::Result<()> {
    use std::io::Write;
    match writeln!(std::io::stdout().lock(), "{text}") {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
