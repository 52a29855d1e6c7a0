//! salva_peer: the `dambreak3d` case run with the salva3d crate's DFSPH, for the side-by-side
//! table of tests/peers/sph_peers.sh. Built only with `--features peers`.
//!
//! The scene is fluid-node's own: `config/dambreak3d.yaml` with `--particles` applied as
//! `fluid_bench` applies it, built by fluid-node, and its fluid and wall particle positions handed
//! to salva (same lattice, same two wall layers, same Δt, gravity, XSPH ε and solver tolerance).
//! salva's own settings: particle radius = spacing / 2, kernel radius = fluid-node's support
//! (cubic spline), DFSPH with `max_density_error` = η (a fraction), `min_pressure_iter` = the
//! scene's minimum iterations, salva's default divergence solve. salva gives fluid particles the
//! volume 0.8 (2r)^3 and walls Akinci volumes; compression is measured from the density salva
//! computes for its own particles at the start of each step (handed to non-pressure forces), as
//! fluid-node measures its own. salva does not report its iteration count.
//!
//! Prints one JSON object like `fluid_bench --json`.

use anyhow::Context;
use clap::Parser;
use fluid_node::cases::{self, RunOptions};
use fluid_node::scene::build_dim;
use salva3d::geometry::ParticlesContacts;
use salva3d::math::{Real, Vector};
use salva3d::object::{Boundary, Fluid};
use salva3d::solver::{DFSPHSolver, NonPressureForce, XSPHViscosity};
use salva3d::{LiquidWorld, TimestepManager};
use serde_json::json;
use std::sync::{Arc, Mutex};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "salva_peer",
    about = "dambreak3d with salva3d DFSPH (JSON on stdout)"
)]
struct Args {
    /// Target fluid particle count (the spacing is scaled as fluid_bench scales it).
    #[arg(long, default_value_t = 24_000)]
    particles: usize,
    /// Timed steps.
    #[arg(long, default_value_t = 100)]
    steps: u64,
    /// Untimed steps before the timed ones.
    #[arg(long, default_value_t = 20)]
    warmup_steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Accepted for scripts that pass it (JSON is the only output).
    #[arg(long)]
    json: bool,
}

/// A non-pressure force that applies nothing and keeps a copy of the densities salva computed
/// at the start of the step (salva keeps them private to its solver).
struct DensityProbe {
    out: Arc<Mutex<Vec<Real>>>,
}

impl NonPressureForce for DensityProbe {
    fn solve(
        &mut self,
        _timestep: &TimestepManager,
        _kernel_radius: Real,
        _fluid_fluid_contacts: &ParticlesContacts,
        _fluid_boundaries_contacts: &ParticlesContacts,
        _fluid: &mut Fluid,
        _boundaries: &[Boundary],
        densities: &[Real],
    ) {
        let mut out = self.out.lock().unwrap();
        out.clear();
        out.extend_from_slice(densities);
    }
}

fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    if let Err(e) = run() {
        eprintln!("salva_peer: error: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> anyhow::Result<()> {
    let args = Args::parse();
    if let Some(t) = args.threads.filter(|&t| t > 0) {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("thread pool")?;
    }
    let case = cases::find("dambreak3d").context("no dambreak3d case")?;
    let opts = RunOptions {
        particles: Some(args.particles),
        ..Default::default()
    };
    let scene = case.scene(&opts)?;
    let ours = build_dim::<3>(&scene, "config/dambreak3d.yaml")?;
    let p = &ours.params;
    let (spacing, support, rho0) = (p.spacing, p.support, p.rest_density);
    let dt = p.dt_max;
    let gravity = Vector::new(p.gravity[0], p.gravity[1], p.gravity[2]);
    let v3 = |x: &fluid_node::sim::Vect<3>| Vector::new(x[0], x[1], x[2]);
    let fluid_x: Vec<Vector<Real>> = ours.fluid.x.iter().map(v3).collect();
    let wall_x: Vec<Vector<Real>> = ours.walls.x.iter().map(v3).collect();
    let (n_fluid, n_walls) = (fluid_x.len(), wall_x.len());

    let radius = spacing / 2.0;
    let smoothing = support / (2.0 * radius);
    let mut solver: DFSPHSolver = DFSPHSolver::new();
    solver.max_density_error = p.solve.eta;
    solver.min_pressure_iter = p.solve.min_iterations;
    solver.max_pressure_iter = p.solve.max_iterations;
    let mut world = LiquidWorld::new(solver, radius, smoothing, 1.0);
    let densities = Arc::new(Mutex::new(Vec::new()));
    let mut fluid = Fluid::new(fluid_x, radius, rho0, Default::default());
    if p.xsph > 0.0 {
        fluid
            .nonpressure_forces
            .push(Box::new(XSPHViscosity::new(p.xsph, 0.0)));
    }
    fluid.nonpressure_forces.push(Box::new(DensityProbe {
        out: densities.clone(),
    }));
    let _ = world.add_fluid(fluid);
    let _ = world.add_boundary(Boundary::new(wall_x, Default::default()));
    drop(ours);

    let mut step_ms = Vec::new();
    let (mut err_avg, mut err_max, mut timed) = (0.0f64, 0.0f64, 0u64);
    let mut last_report = Instant::now();
    for step in 0..args.warmup_steps + args.steps {
        let t0 = Instant::now();
        world.step(dt, &gravity);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if step >= args.warmup_steps {
            let d = densities.lock().unwrap();
            let n = d.len().max(1) as f64;
            let avg =
                d.iter().map(|&r| (r - rho0).max(0.0) as f64).sum::<f64>() / (n * rho0 as f64);
            let max = d.iter().fold(f64::MIN, |m, &r| m.max(r as f64)) / rho0 as f64 - 1.0;
            err_avg += avg;
            err_max += max;
            timed += 1;
            step_ms.push(ms);
        }
        if last_report.elapsed().as_secs_f64() > 2.0 {
            eprintln!("[salva_peer] step {} {:.1} ms/step", step + 1, ms);
            last_report = Instant::now();
        }
    }
    let n = timed.max(1) as f64;
    let out = json!({
        "case": "dambreak3d",
        "solver": "salva3d",
        "method": "dfsph",
        "fluid_particles": n_fluid,
        "boundary_particles": n_walls,
        "spacing": spacing,
        "dt": dt,
        "steps": timed,
        "warmup_steps": args.warmup_steps,
        "sim_time": (args.warmup_steps + args.steps) as f64 * dt as f64,
        "ms_per_step": median(&mut step_ms),
        "iterations": null,
        "density_error_avg": err_avg / n,
        "density_error_max": err_max / n,
        "threads": rayon::current_num_threads(),
        "peak_rss_mb": peak_rss_mb(),
    });
    println!("{out}");
    Ok(())
}
