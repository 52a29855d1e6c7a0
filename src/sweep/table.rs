//! One row per run and the CSV it is written as (`runs.csv`): fixed columns, then an
//! `error_<name>` and a `pareto_<name>` column for every error any case of the spec names.

use std::collections::BTreeMap;
use std::fmt::Write as _;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Ran its whole duration with mean compression within the solver's η.
    Stable,
    /// Stopped by the blow-up guard (non-finite state or runaway speed).
    Guard,
    /// Ran to the end, but its mean compression exceeds η.
    Compression,
    /// Ran to the end, but fluid crossed a thin body (the case's `leaked_particles` > 0).
    Leak,
    /// Failed for another reason (a scene error): see `message`.
    Failed,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Stable => "stable",
            Outcome::Guard => "guard",
            Outcome::Compression => "compression",
            Outcome::Leak => "leak",
            Outcome::Failed => "failed",
        }
    }

    pub fn parse(s: &str) -> Option<Outcome> {
        [
            Outcome::Stable,
            Outcome::Guard,
            Outcome::Compression,
            Outcome::Leak,
            Outcome::Failed,
        ]
        .into_iter()
        .find(|o| o.name() == s)
    }
}

#[derive(Clone, Debug)]
pub struct Row {
    /// accuracy, stability or scaling.
    pub study: &'static str,
    /// The stability map's name; empty elsewhere.
    pub map: String,
    pub case: String,
    /// The series or map row (variant) name; `threads=T` in scaling.
    pub variant: String,
    pub method: String,
    /// The solver's η (mean compression target) as the scene sets it.
    pub eta: f64,
    /// Target fluid particle count asked for (0: the case's own).
    pub particles: usize,
    pub fluid_particles: f64,
    /// Particle spacing, m.
    pub spacing: f64,
    /// Δt fixed by a stability map, s (NaN elsewhere).
    pub dt_set: f64,
    /// Mean Δt of the timed steps, s.
    pub dt: f64,
    pub threads: usize,
    pub steps: f64,
    pub sim_time: f64,
    /// Wall seconds of the whole run (scene build included), s.
    pub wall_s: f64,
    /// Wall seconds per simulated second: the cost axis of the accuracy charts.
    pub wall_per_sim_s: f64,
    pub ms_per_step: f64,
    pub iterations: f64,
    pub density_error_avg: f64,
    pub outcome: Outcome,
    /// Simulated time at which the guard tripped, s.
    pub guard_time: f64,
    pub message: String,
    pub errors: BTreeMap<String, f64>,
    pub pareto: BTreeMap<String, bool>,
}

const FIXED: &[&str] = &[
    "study",
    "map",
    "case",
    "variant",
    "method",
    "eta",
    "particles",
    "fluid_particles",
    "spacing",
    "dt_set",
    "dt",
    "threads",
    "steps",
    "sim_time",
    "wall_s",
    "wall_per_sim_s",
    "ms_per_step",
    "iterations",
    "density_error_avg",
    "outcome",
    "guard_time",
    "message",
];

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

/// The CSV text: header, then one line per row. `errors` fixes the error columns' order.
pub fn csv(rows: &[Row], errors: &[String]) -> String {
    let mut s = String::new();
    let mut header: Vec<String> = FIXED.iter().map(|c| c.to_string()).collect();
    for e in errors {
        header.push(format!("error_{e}"));
        header.push(format!("pareto_{e}"));
    }
    s.push_str(&header.join(","));
    s.push('\n');
    for r in rows {
        let mut cells = vec![
            r.study.to_string(),
            quote(&r.map),
            quote(&r.case),
            quote(&r.variant),
            r.method.clone(),
            num(r.eta),
            r.particles.to_string(),
            num(r.fluid_particles),
            num(r.spacing),
            num(r.dt_set),
            num(r.dt),
            r.threads.to_string(),
            num(r.steps),
            num(r.sim_time),
            num(r.wall_s),
            num(r.wall_per_sim_s),
            num(r.ms_per_step),
            num(r.iterations),
            num(r.density_error_avg),
            r.outcome.name().to_string(),
            num(r.guard_time),
            quote(&r.message),
        ];
        for e in errors {
            cells.push(r.errors.get(e).map_or(String::new(), |v| num(*v)));
            cells.push(
                r.pareto
                    .get(e)
                    .map_or(String::new(), |&p| (p as u8).to_string()),
            );
        }
        let _ = write!(s, "{}", cells.join(","));
        s.push('\n');
    }
    s
}
