//! Runs the cells of a spec through `cases::run`, one thread pool per cell, timing each whole
//! run, and turns each into a [`Row`].

use super::spec::{overrides, parse_method, ErrorField, Spec, Variant};
use super::table::{Outcome, Row};
use crate::cases::{self, RunOptions};
use crate::sim::timestep::GuardError;
use indicatif::ProgressBar;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::time::Instant;

/// One run to make.
pub struct Cell {
    pub study: &'static str,
    pub map: String,
    pub case: &'static cases::Case,
    pub variant: String,
    pub opts: RunOptions,
    /// 0: all cores.
    pub threads: usize,
    pub dt_set: f64,
    pub errors: Vec<ErrorField>,
}

fn options(v: &Variant, extra: Vec<(String, String)>) -> RunOptions {
    let mut o = RunOptions {
        method: v
            .method
            .as_deref()
            .map(|m| parse_method(m).expect("checked")),
        turbulence: v.turbulence,
        overrides: overrides(&[&v.set]),
        ..Default::default()
    };
    o.overrides.extend(extra);
    o
}

/// Every cell of the spec, in the order they run: accuracy, stability maps, scaling.
pub fn cells(spec: &Spec) -> Vec<Cell> {
    let threads = spec.threads.unwrap_or(0);
    let mut out = Vec::new();
    if let Some(a) = &spec.accuracy {
        for c in &a.cases {
            let case = cases::find(&c.case).expect("checked");
            let res: Vec<Option<usize>> = if c.particles.is_empty() {
                vec![None]
            } else {
                c.particles.iter().map(|&n| Some(n)).collect()
            };
            for s in &a.series {
                for &n in &res {
                    let mut opts = options(s, overrides(&[&c.set]));
                    opts.particles = n;
                    out.push(Cell {
                        study: "accuracy",
                        map: String::new(),
                        case,
                        variant: s.name.clone(),
                        opts,
                        threads,
                        dt_set: f64::NAN,
                        errors: c.errors.clone(),
                    });
                }
            }
        }
    }
    for m in &spec.stability {
        let case = cases::find(&m.case).expect("checked");
        let res: Vec<Option<usize>> = if m.particles.is_empty() {
            vec![None]
        } else {
            m.particles.iter().map(|&n| Some(n)).collect()
        };
        for &n in &res {
            for v in &m.variants {
                for &dt in &m.dt {
                    // A fixed step: the CFL limit removed (null), the duration the map's.
                    let fixed = vec![
                        ("time.dt".to_string(), format!("{dt:e}")),
                        ("time.cfl".to_string(), "null".to_string()),
                        ("time.duration".to_string(), format!("{:e}", m.duration)),
                    ];
                    let mut opts = options(v, overrides(&[&m.set]));
                    opts.overrides.extend(fixed);
                    opts.particles = n;
                    out.push(Cell {
                        study: "stability",
                        map: m.name.clone(),
                        case,
                        variant: v.name.clone(),
                        opts,
                        threads,
                        dt_set: dt,
                        errors: Vec::new(),
                    });
                }
            }
        }
    }
    if let Some(s) = &spec.scaling {
        let case = cases::find(&s.case).expect("checked");
        for &t in &s.threads {
            for &n in &s.particles {
                out.push(Cell {
                    study: "scaling",
                    map: String::new(),
                    case,
                    variant: format!("threads={t}"),
                    opts: RunOptions {
                        particles: Some(n),
                        steps: Some(s.steps),
                        warmup_steps: s.warmup_steps,
                        overrides: overrides(&[&s.set]),
                        ..Default::default()
                    },
                    threads: t,
                    dt_set: f64::NAN,
                    errors: Vec::new(),
                });
            }
        }
    }
    out
}

fn get(m: &Map<String, Value>, k: &str) -> f64 {
    m.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// Runs one cell on its own pool of `cell.threads` threads; the bar's message follows it.
pub fn run_cell(cell: &Cell, bar: &ProgressBar) -> Row {
    let label = format!(
        "{} {} {}{}",
        cell.study,
        cell.case.name,
        cell.variant,
        if cell.dt_set.is_finite() {
            format!(" dt={}", cell.dt_set)
        } else {
            cell.opts
                .particles
                .map_or(String::new(), |n| format!(" N={n}"))
        }
    );
    bar.set_message(label.clone());
    let mut row = Row {
        study: cell.study,
        map: cell.map.clone(),
        case: cell.case.name.to_string(),
        variant: cell.variant.clone(),
        method: String::new(),
        eta: f64::NAN,
        particles: cell.opts.particles.unwrap_or(0),
        fluid_particles: f64::NAN,
        spacing: f64::NAN,
        dt_set: cell.dt_set,
        dt: f64::NAN,
        threads: cell.threads,
        steps: f64::NAN,
        sim_time: f64::NAN,
        wall_s: f64::NAN,
        wall_per_sim_s: f64::NAN,
        ms_per_step: f64::NAN,
        iterations: f64::NAN,
        density_error_avg: f64::NAN,
        outcome: Outcome::Failed,
        guard_time: f64::NAN,
        message: String::new(),
        errors: BTreeMap::new(),
        pareto: BTreeMap::new(),
    };
    // The scene as the run will see it: η and spacing are known even when the run fails.
    match cell.case.scene(&cell.opts) {
        Ok(s) => {
            row.eta = s.solver.eta;
            row.spacing = s.fluid.spacing;
            row.method = s.solver.method.name().to_string();
        }
        Err(e) => {
            row.message = format!("{e:#}");
            return row;
        }
    }
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(cell.threads)
        .build()
    {
        Ok(p) => p,
        Err(e) => {
            row.message = format!("thread pool: {e}");
            return row;
        }
    };
    row.threads = pool.current_num_threads();
    let mut last = Instant::now();
    let t0 = Instant::now();
    let result = pool.install(|| {
        cases::run(cell.case, &cell.opts, &mut |st, _| {
            if last.elapsed().as_secs_f64() > 0.5 {
                bar.set_message(format!("{label} t={:.3}s", st.time));
                last = Instant::now();
            }
        })
    });
    row.wall_s = t0.elapsed().as_secs_f64();
    match result {
        Ok(out) => {
            row.fluid_particles = get(&out, "fluid_particles");
            row.dt = get(&out, "dt");
            row.steps = get(&out, "steps");
            row.sim_time = get(&out, "sim_time");
            row.ms_per_step = get(&out, "ms_per_step");
            row.iterations = get(&out, "iterations");
            row.density_error_avg = get(&out, "density_error_avg");
            row.wall_per_sim_s = row.wall_s / row.sim_time;
            row.outcome = if get(&out, "leaked_particles") > 0.0 {
                Outcome::Leak
            } else if row.density_error_avg > row.eta {
                Outcome::Compression
            } else {
                Outcome::Stable
            };
            for e in &cell.errors {
                let v = get(&out, e.field());
                if v.is_finite() {
                    row.errors.insert(e.name(), e.error(v));
                } else {
                    row.message = format!("no field {} in the case's output", e.field());
                }
            }
        }
        Err(e) => {
            if let Some(g) = e.downcast_ref::<GuardError>() {
                row.outcome = Outcome::Guard;
                row.guard_time = g.time;
                row.steps = g.step as f64;
                row.fluid_particles = g.particles as f64;
            }
            row.message = format!("{e:#}");
        }
    }
    row
}
