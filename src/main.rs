//! fluid_node: runs a scene headless (the ROS 2 side arrives in a later release) and prints
//! progress and a summary. Command line in the `ros2 run` style (`fluid_node --help`; parsed by
//! `fluid_node::ros`): `scene`, `duration` (s, simulated; 0 = until stopped) and `threads` are
//! honoured here, and any name that is not a node parameter is a dotted scene field.

use anyhow::{bail, Context};
use fluid_node::ros::Invocation;
use fluid_node::scene::{build, Scene};
use fluid_node::with_world;
use std::time::Instant;

const DEFAULT_SCENE: &str = include_str!("../config/default.yaml");

fn main() {
    // A clear one-line error and a non-zero exit, never a backtrace.
    if let Err(e) = run() {
        eprintln!("fluid_node: error: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> anyhow::Result<()> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match fluid_node::ros::from_command_line(&argv)? {
        Invocation::Run(cfg) => cfg,
        Invocation::Help => {
            print!("{}", fluid_node::ros::help_text());
            return Ok(());
        }
        Invocation::Bag(_) => bail!("'fluid_node bag' is not implemented yet"),
        Invocation::Render(_) => bail!("'fluid_node render' is not implemented yet"),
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
    let scene = Scene::from_yaml(&text, &file, &args.scene_overrides)?;
    // 0 = until stopped (Ctrl-C).
    let duration = match args.duration_or(scene.time.duration) {
        d if d > 0.0 => d,
        _ => f64::INFINITY,
    };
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
