//! `fluid_bench sweep`: a grid of runs of the benchmark cases, one CSV row per run, and charts.
//! A tool layer over [`crate::cases`] (it writes files; the physics does not):
//!
//! - [`spec`]: the sweep file (YAML) and its checks;
//! - [`run`]: the cells of a spec and running one, timed, on its own thread pool;
//! - [`table`]: the row of a run and `runs.csv`;
//! - [`pareto`], [`fit`]: the Pareto front of accuracy against cost, the scaling exponent;
//! - [`charts`]: accuracy against cost, stability heat maps, largest stable Δt, scaling.

pub mod charts;
pub mod fit;
pub mod pareto;
pub mod run;
pub mod spec;
pub mod table;

use charts::{HeatMap, Lines, Series};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plotters::style::RGBColor;
use serde_json::{json, Map, Value};
use spec::Spec;
use std::collections::BTreeMap;
use std::path::Path;
use table::{Outcome, Row};

/// Runs every cell of `spec`, writing `runs.csv` after each run (a long sweep stopped early keeps
/// its rows), then the Pareto columns, the charts and `summary.json` into `out`. Returns the
/// summary. `progress`: a bar on stderr.
pub fn run(spec: &Spec, out: &Path, progress: bool) -> anyhow::Result<Value> {
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("--out {}: {e}", out.display()))?;
    let cells = run::cells(spec);
    let bar = ProgressBar::with_draw_target(
        Some(cells.len() as u64),
        if progress {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} (eta {eta}) {wide_msg}")
            .expect("template"),
    );
    let mut error_names: Vec<String> = Vec::new();
    for c in &cells {
        for e in &c.errors {
            if !error_names.contains(&e.name()) {
                error_names.push(e.name());
            }
        }
    }
    let csv_path = out.join("runs.csv");
    let write_csv = |rows: &[Row]| {
        std::fs::write(&csv_path, table::csv(rows, &error_names))
            .map_err(|e| anyhow::anyhow!("{}: {e}", csv_path.display()))
    };
    let mut rows = Vec::with_capacity(cells.len());
    for cell in &cells {
        rows.push(run::run_cell(cell, &bar));
        write_csv(&rows)?;
        bar.inc(1);
    }
    bar.finish_and_clear();

    let mut summary = Map::new();
    let mut files = Vec::new();
    summary.insert("runs".into(), json!(rows.len()));
    summary.insert("pareto".into(), Value::Object(mark_pareto(&mut rows)));
    write_csv(&rows)?;

    if let Some(a) = &spec.accuracy {
        for c in &a.cases {
            for e in &c.errors {
                let name = e.name();
                let of_case = |r: &&Row| r.study == "accuracy" && r.case == c.case;
                let series: Vec<Series> = a
                    .series
                    .iter()
                    .map(|s| Series {
                        name: s.name.clone(),
                        points: rows
                            .iter()
                            .filter(of_case)
                            .filter(|r| r.variant == s.name)
                            .filter_map(|r| Some((r.wall_per_sim_s, *r.errors.get(&name)?)))
                            .collect(),
                    })
                    .collect();
                let front: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(of_case)
                    .filter(|r| r.pareto.get(&name) == Some(&true))
                    .map(|r| (r.wall_per_sim_s, r.errors[&name]))
                    .collect();
                files.extend(charts::accuracy(
                    out,
                    &format!("accuracy_{}_{name}", c.case),
                    &format!("{}: {name} against cost", c.case),
                    &name,
                    &series,
                    &front,
                )?);
            }
        }
    }

    let mut stability = Map::new();
    for m in &spec.stability {
        let of_map: Vec<&Row> = rows
            .iter()
            .filter(|r| r.study == "stability" && r.map == m.name)
            .collect();
        let (chart_files, s) = stability_charts(out, m, &of_map)?;
        files.extend(chart_files);
        stability.insert(m.name.clone(), s);
    }
    summary.insert("stability".into(), Value::Object(stability));

    if let Some(s) = &spec.scaling {
        let (chart_files, fits) = scaling_chart(out, s, &rows)?;
        files.extend(chart_files);
        summary.insert("scaling".into(), fits);
    }
    summary.insert("csv".into(), json!(csv_path.display().to_string()));
    summary.insert(
        "charts".into(),
        json!(files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()),
    );
    let summary = Value::Object(summary);
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(summary)
}

/// Sets each accuracy row's `pareto[error]`: on the front of its case's (cost, error) points.
/// Returns, per `case/error`, the CSV data-row indices (from 0) on the front.
fn mark_pareto(rows: &mut [Row]) -> Map<String, Value> {
    let mut groups: BTreeMap<(String, String), Vec<usize>> = BTreeMap::new();
    for (i, r) in rows.iter().enumerate() {
        if r.study == "accuracy" {
            for e in r.errors.keys() {
                groups
                    .entry((r.case.clone(), e.clone()))
                    .or_default()
                    .push(i);
            }
        }
    }
    let mut out = Map::new();
    for ((case, e), idx) in groups {
        let pts: Vec<(f64, f64)> = idx
            .iter()
            .map(|&i| (rows[i].wall_per_sim_s, rows[i].errors[&e]))
            .collect();
        let front = pareto::front(&pts);
        for (k, &i) in idx.iter().enumerate() {
            rows[i].pareto.insert(e.clone(), front.contains(&k));
        }
        let on: Vec<usize> = front.iter().map(|&k| idx[k]).collect();
        out.insert(format!("{case}/{e}"), json!(on));
    }
    out
}

const OUTCOMES: [(Outcome, RGBColor); 5] = [
    (Outcome::Stable, RGBColor(0, 158, 115)),
    (Outcome::Compression, RGBColor(240, 190, 40)),
    (Outcome::Leak, RGBColor(120, 60, 170)),
    (Outcome::Guard, RGBColor(213, 60, 0)),
    (Outcome::Failed, RGBColor(150, 150, 150)),
];

/// The heat map of one stability map (Δt across, variant × spacing down) and, when it has more
/// than one spacing, the largest stable Δt against spacing (or against the body's thickness in
/// r0, when the map names it); with one spacing, each variant's iterations per step against Δt.
fn stability_charts(
    out: &Path,
    m: &spec::StabilityMap,
    rows: &[&Row],
) -> anyhow::Result<(Vec<std::path::PathBuf>, Value)> {
    let mut spacings: Vec<f64> = Vec::new();
    for r in rows {
        if !spacings
            .iter()
            .any(|s| (s - r.spacing).abs() <= 1e-12 * s.abs())
        {
            spacings.push(r.spacing);
        }
    }
    let several = spacings.len() > 1;
    let mut row_names = Vec::new();
    let mut cells = Vec::new();
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut largest = Vec::new();
    let mut max_dt_series = Vec::new();
    let mut iteration_series = Vec::new();
    for v in &m.variants {
        let mut pts = Vec::new();
        for &s in &spacings {
            let of = |r: &&&Row| r.variant == v.name && (r.spacing - s).abs() <= 1e-12 * s.abs();
            row_names.push(if let Some(t) = m.thickness.filter(|_| several) {
                format!("{}, {:.2} r0 thick", v.name, t / s)
            } else if several {
                format!("{}, r0 = {:.4} m", v.name, s)
            } else {
                v.name.clone()
            });
            let mut line = Vec::new();
            for &dt in &m.dt {
                let o = rows
                    .iter()
                    .filter(of)
                    .find(|r| r.dt_set == dt)
                    .map_or(Outcome::Failed, |r| r.outcome);
                *counts.entry(o.name()).or_default() += 1;
                line.push(OUTCOMES.iter().position(|(k, _)| *k == o).unwrap());
            }
            cells.push(line);
            let best = rows
                .iter()
                .filter(of)
                .filter(|r| r.outcome == Outcome::Stable)
                .map(|r| r.dt_set)
                .fold(f64::NAN, f64::max);
            let mut entry = json!({"variant": v.name, "spacing": s,
                                "largest_stable_dt": if best.is_finite() { json!(best) } else { Value::Null }});
            if let Some(t) = m.thickness {
                entry["thickness_r0"] = json!(t / s);
            }
            largest.push(entry);
            if best.is_finite() {
                pts.push((m.thickness.map_or(s, |t| t / s), best));
            }
            if !several {
                let its =
                    m.dt.iter()
                        .filter_map(|&dt| {
                            let r = rows.iter().filter(of).find(|r| r.dt_set == dt)?;
                            let ran = matches!(
                                r.outcome,
                                Outcome::Stable | Outcome::Compression | Outcome::Leak
                            );
                            (ran && r.iterations.is_finite()).then_some((dt, r.iterations))
                        })
                        .collect();
                iteration_series.push(Series {
                    name: v.name.clone(),
                    points: its,
                });
            }
        }
        max_dt_series.push(Series {
            name: v.name.clone(),
            points: pts,
        });
    }
    let title = format!("{}: outcome over {} s per cell", m.name, m.duration);
    let map = HeatMap {
        title: &title,
        x_desc: "Δt (s)",
        y_desc: "",
        cols: m.dt.iter().map(|d| format!("{d}")).collect(),
        rows: row_names,
        cells,
        legend: OUTCOMES
            .iter()
            .map(|(o, c)| {
                let name = match o {
                    Outcome::Stable => "stable",
                    Outcome::Compression => "mean compression > η",
                    Outcome::Leak => "fluid through the body",
                    Outcome::Guard => "guard tripped",
                    Outcome::Failed => "failed / not run",
                };
                (name, *c)
            })
            .collect(),
    };
    let mut files = charts::heat_map(out, &format!("stability_{}", m.name), &map)?;
    if several {
        let against = if m.thickness.is_some() {
            "body thickness"
        } else {
            "spacing"
        };
        let t = format!("{}: largest stable Δt against {against}", m.name);
        files.extend(charts::lines(
            out,
            &format!("max_dt_{}", m.name),
            &Lines {
                title: &t,
                x_desc: if m.thickness.is_some() {
                    "body thickness (particle spacings r0)"
                } else {
                    "particle spacing r0 (m)"
                },
                y_desc: "largest stable Δt (s)",
                log_x: false,
                series: max_dt_series,
                fits: Vec::new(),
            },
        )?);
    }
    if iteration_series.iter().any(|s| !s.points.is_empty()) {
        let t = format!("{}: pressure iterations per step against Δt", m.name);
        files.extend(charts::lines(
            out,
            &format!("iterations_{}", m.name),
            &Lines {
                title: &t,
                x_desc: "Δt (s)",
                y_desc: "mean iterations per step",
                log_x: true,
                series: iteration_series,
                fits: Vec::new(),
            },
        )?);
    }
    Ok((
        files,
        json!({"cells": counts, "largest_stable_dt": largest}),
    ))
}

/// ms per step against fluid particles, log-log, one series per thread count with its fitted
/// power law; returns the fits.
fn scaling_chart(
    out: &Path,
    s: &spec::Scaling,
    rows: &[Row],
) -> anyhow::Result<(Vec<std::path::PathBuf>, Value)> {
    let mut series = Vec::new();
    let mut fits = Vec::new();
    let mut summary = Map::new();
    for &t in &s.threads {
        let name = format!("threads={t}");
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.study == "scaling" && r.variant == name)
            .map(|r| (r.fluid_particles, r.ms_per_step))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let fit = fit::power_law(&pts);
        let label = match fit {
            Some((k, _)) => format!("{t} thread{}: ms ∝ N^{k:.2}", if t == 1 { "" } else { "s" }),
            None => format!("{t} threads: no fit"),
        };
        let curve = match fit {
            Some((k, c)) => {
                let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
                let hi = pts.iter().map(|p| p.0).fold(0.0, f64::max);
                vec![(lo, c * lo.powf(k)), (hi, c * hi.powf(k))]
            }
            None => Vec::new(),
        };
        summary.insert(
            name,
            json!({"exponent": fit.map(|f| f.0), "prefactor_ms": fit.map(|f| f.1), "points": pts.len()}),
        );
        series.push(Series {
            name: label,
            points: pts,
        });
        fits.push(curve);
    }
    let title = format!("{}: ms per step against particle count", s.case);
    let files = charts::lines(
        out,
        "scaling",
        &Lines {
            title: &title,
            x_desc: "fluid particles",
            y_desc: "ms per step (median)",
            log_x: true,
            series,
            fits,
        },
    )?;
    Ok((files, Value::Object(summary)))
}
