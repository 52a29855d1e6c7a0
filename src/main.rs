//! fluid_node: runs a scene headless (the ROS 2 side arrives in a later release) and prints
//! progress and a summary. Command line in the `ros2 run` style:
//! `fluid_node [--ros-args -p name:=value ...]`, where `scene` names a scene file, `duration`
//! (s, simulated) and `threads` are node parameters, and any other name is a dotted scene field.

use anyhow::{bail, Context};
use fluid_node::scene::{build, Scene};
use fluid_node::with_world;
use std::time::Instant;

const DEFAULT_SCENE: &str = include_str!("../config/default.yaml");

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
    let Some(args) = parse_args(&argv)? else {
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
        None => (
            DEFAULT_SCENE.to_string(),
            "config/default.yaml (embedded)".to_string(),
        ),
    };
    let scene = Scene::from_yaml(&text, &file, &args.overrides)?;
    let duration = args.duration.unwrap_or(scene.time.duration);
    let mut world = build(&scene, &file)?;
    with_world!(&mut world, w => {
        eprintln!(
            "fluid_node: {file}: {}D, {} fluid and {} wall particles, {} s",
            scene.dim, w.fluid.len(), w.walls.len(), duration
        );
        if w.removed_at_spawn > 0 {
            eprintln!("fluid_node: removed {} fluid particles spawned inside walls", w.removed_at_spawn);
        }
        let start = Instant::now();
        let mut last = Instant::now();
        let (mut iters, mut err, mut hits) = (0.0f64, 0.0f64, 0u64);
        let mut peak_floor = 0.0f64;
        while w.time() < duration - 1e-9 {
            let st = *w.step()?;
            iters += st.iterations as f64;
            err += st.density_error_avg as f64;
            if st.hit_max_iterations {
                hits += 1;
                eprintln!("fluid_node: warning: step {} hit the PCISPH iteration limit", st.step);
            }
            if scene.tank.forces {
                let f = w.wall_group_forces();
                let floor = f[2 * (scene.dim as usize - 1)];
                peak_floor = peak_floor.max(floor.iter().map(|c| c * c).sum::<f64>().sqrt());
            }
            if last.elapsed().as_secs_f64() >= 1.0 {
                eprintln!(
                    "t = {:.3} s  step {}  dt {:.2e} s  {} iterations  compression {:.5}  max speed {:.3} m/s",
                    st.time, st.step, st.dt, st.iterations, st.density_error_avg, st.max_speed
                );
                last = Instant::now();
            }
        }
        let wall = start.elapsed().as_secs_f64();
        let n = w.steps().max(1) as f64;
        println!("simulated {:.3} s in {:.2} s of wall time (real-time factor {:.3})", w.time(), wall, w.time() / wall);
        println!("steps {}, {:.2} ms per step, {:.2} PCISPH iterations per step, mean compression {:.5}, iteration-limit steps {}",
            w.steps(), 1e3 * wall / n, iters / n, err / n, hits);
        if scene.tank.forces {
            println!("peak force on the tank floor {peak_floor:.2} N");
        }
    });
    Ok(())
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
