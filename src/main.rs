//! fluid_node: runs a scene headless (the ROS 2 side arrives in a later release) and prints
//! progress and a summary. Command line in the `ros2 run` style:
//! `fluid_node [--ros-args -p name:=value ...]`, where `scene` names a scene file, `duration`
//! (s, simulated) and `threads` are node parameters, and any other name is a dotted scene field.

use anyhow::{bail, Context};
use fluid_node::ros::bridge::{BridgeOptions, Discovery};
use fluid_node::ros::names::NodeIdentity;
use fluid_node::ros::node::RunSettings;
use fluid_node::scene::{build, embedded, Scene};
use fluid_node::with_world;
use ros2_client::ParameterValue;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const HELP: &str = "fluid_node: a particle fluid (PCISPH) for robots to interact with

usage: fluid_node [--ros-args (-p name:=value)... [--]]

parameters:
  scene     string  scene file (default: the embedded config/default.yaml)
  duration  double  s of simulated time (default: the scene's time.duration)
  threads   int     worker threads, 0 = all cores (default 0)
  <field>   any     a scene field by dotted name, e.g. -p fluid.viscosity:=0.3
";

struct Args {
    scene: Option<String>,
    duration: Option<f64>,
    threads: usize,
    overrides: Vec<(String, String)>,
}

fn parse_args(args: &[String]) -> anyhow::Result<Option<Args>> {
    let mut out = Args {
        scene: None,
        duration: None,
        threads: 0,
        overrides: Vec::new(),
    };
    let mut it = args.iter();
    let mut in_ros = false;
    while let Some(a) = it.next() {
        match a.as_str() {
            "-h" | "--help" => return Ok(None),
            "--ros-args" => in_ros = true,
            "--" => in_ros = false,
            "-p" | "--param" if in_ros => {
                let kv = it.next().context("-p needs name:=value")?;
                let (k, v) = kv
                    .split_once(":=")
                    .with_context(|| format!("-p {kv}: expected name:=value"))?;
                match k {
                    "scene" => out.scene = Some(v.to_string()),
                    "duration" => {
                        let d: f64 = v
                            .parse()
                            .with_context(|| format!("-p duration:={v}: not a number"))?;
                        if !(d.is_finite() && d >= 0.0) {
                            bail!("-p duration:={v}: must be ≥ 0 (s)");
                        }
                        out.duration = Some(d);
                    }
                    "threads" => {
                        out.threads = v
                            .parse()
                            .with_context(|| format!("-p threads:={v}: not an integer"))?
                    }
                    _ => out.overrides.push((k.to_string(), v.to_string())),
                }
            }
            other => bail!("unexpected argument '{other}' (see --help)"),
        }
    }
    Ok(Some(out))
}

fn main() {
    // A clear one-line error and a non-zero exit, never a backtrace.
    if let Err(e) = run() {
        eprintln!("fluid_node: error: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> anyhow::Result<()> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some(mut args) = parse_args(&argv)? else {
        print!("{HELP}");
        return Ok(());
    };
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
            args.overrides.insert(
                0,
                ("packages.fluid_node".into(), format!("'{}'", dir.display())),
            );
            (
                embedded::DEFAULT_SCENE.to_string(),
                embedded::DEFAULT_SCENE_NAME.to_string(),
            )
        }
    };
    let scene = Scene::from_yaml(&text, &file, &args.overrides)?;
    let mut settings = RunSettings {
        duration: args.duration.unwrap_or(scene.time.duration),
        ..Default::default()
    };
    let mut world = build(&scene, &file)?;
    // SIGINT and SIGTERM end the run between steps: outputs are finished, exit code 0.
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop)).context("installing signal handlers")?;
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
        let options = bridge_options(w, discovery.clone(), &settings);
        fluid_node::ros::node::run(&mut **w, &scene, &file, &mut settings, &options, Arc::clone(&stop))?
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
    for (link, f, t) in &summary.peak_wrench {
        println!("peak wrench on {link}: |F| {f:.3} N, |τ| {t:.4} N·m");
    }
    if summary.stopped_by_signal {
        eprintln!("fluid_node: stopped by signal");
    }
    Ok(())
}

fn bridge_options<const D: usize>(
    w: &fluid_node::sim::world::World<D>,
    discovery: Discovery,
    s: &RunSettings,
) -> BridgeOptions {
    use fluid_node::sim::bodies::BodyKind;
    let list = &w.bodies.list;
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
    BridgeOptions {
        identity: NodeIdentity {
            name: "fluid_node".into(),
            namespace: "/".into(),
        },
        remaps: Vec::new(),
        discovery,
        points_reliable: false,
        points_depth: 5,
        parameters: vec![
            ("duration".into(), ParameterValue::Double(s.duration)),
            ("world_frame".into(), ParameterValue::String(s.world_frame.clone())),
            ("real_time_factor".into(), ParameterValue::Double(s.real_time_factor)),
            ("cloud_rate".into(), ParameterValue::Double(s.cloud_rate)),
        ],
        runtime: vec!["real_time_factor".into(), "cloud_rate".into()],
        wrench_links: list.iter().map(|b| b.name.clone()).collect(),
        pose_links,
        wrench_cmd_links: list
            .iter()
            .filter(|b| b.kind == BodyKind::Dynamic)
            .map(|b| b.name.clone())
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn parses_ros_args() {
        let a = parse_args(&v(&[
            "--ros-args",
            "-p",
            "scene:=x.yaml",
            "-p",
            "duration:=2",
            "-p",
            "fluid.viscosity:=0.3",
        ]))
        .unwrap()
        .unwrap();
        assert_eq!(a.scene.as_deref(), Some("x.yaml"));
        assert_eq!(a.duration, Some(2.0));
        assert_eq!(
            a.overrides,
            vec![("fluid.viscosity".to_string(), "0.3".to_string())]
        );
        assert!(parse_args(&v(&["--help"])).unwrap().is_none());
        assert!(parse_args(&v(&["--ros-args", "-p", "duration"])).is_err());
        assert!(parse_args(&v(&["--ros-args", "-p", "duration:=-1"])).is_err());
        assert!(parse_args(&v(&["stray"])).is_err());
    }
}
