//! `fluid_bench sweep --quick`: the whole pipeline on small cells, through the binary's command
//! line. Checks the CSV against the spec, every chart file, the Pareto front and the scaling fit
//! recomputed here from the CSV, and that every stability cell is classified consistently with its
//! own figures.

use fluid_node::sweep::spec::{Spec, QUICK};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Splits one CSV line (fields may be quoted, with "" for a quote).
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

type Rec = BTreeMap<String, String>;

fn read_csv(path: &Path) -> (Vec<String>, Vec<Rec>) {
    let text = std::fs::read_to_string(path).expect("runs.csv");
    let mut lines = text.lines();
    let header = split_csv(lines.next().expect("a header"));
    let rows = lines
        .map(|l| {
            let cells = split_csv(l);
            assert_eq!(cells.len(), header.len(), "ragged row: {l}");
            header.iter().cloned().zip(cells).collect()
        })
        .collect();
    (header, rows)
}

fn num(r: &Rec, k: &str) -> f64 {
    r[k].parse().unwrap_or(f64::NAN)
}

fn check_png(p: &Path) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(bytes.len() > 1000, "{}: {} bytes", p.display(), bytes.len());
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        p.display()
    );
    let img = image::load_from_memory(&bytes)
        .unwrap_or_else(|e| panic!("{}: does not decode: {e}", p.display()))
        .to_rgb8();
    assert!(img.width() > 100 && img.height() > 100);
    // Something is drawn: not one flat colour.
    let first = img.get_pixel(0, 0);
    let other = img.pixels().filter(|px| *px != first).count();
    assert!(
        other > 1000,
        "{}: blank ({other} pixels drawn)",
        p.display()
    );
}

fn check_svg(p: &Path) {
    let s = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(s.contains("<svg"), "{}: not an SVG", p.display());
    assert!(s.contains("<text"), "{}: no text", p.display());
}

/// Non-dominated (cost, error) points, recomputed without the library's code.
fn on_front(pts: &[(f64, f64)], i: usize) -> bool {
    let (c, e) = pts[i];
    pts.iter()
        .all(|&(c2, e2)| !(c2 <= c && e2 <= e && (c2 < c || e2 < e)))
}

#[test]
fn quick_sweep_writes_rows_charts_front_and_fit() {
    let dir: PathBuf = std::env::temp_dir().join(format!("fluid_sweep_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let t0 = std::time::Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_fluid_bench"))
        .args(["sweep", "--quick", "--out"])
        .arg(&dir)
        .output()
        .expect("runs fluid_bench");
    eprintln!("quick sweep: {:.1} s", t0.elapsed().as_secs_f64());
    assert!(
        out.status.success(),
        "fluid_bench sweep failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("the summary JSON on stdout");
    let spec = Spec::from_yaml(QUICK, "config/sweeps/quick.yaml").unwrap();
    let (header, rows) = read_csv(&dir.join("runs.csv"));

    // Rows: one per cell of the spec, in its studies.
    let acc = spec.accuracy.as_ref().unwrap();
    let n_acc: usize = acc
        .cases
        .iter()
        .map(|c| acc.series.len() * c.particles.len().max(1))
        .sum();
    let n_stab: usize = spec
        .stability
        .iter()
        .map(|m| m.variants.len() * m.dt.len() * m.particles.len().max(1))
        .sum();
    let sc = spec.scaling.as_ref().unwrap();
    let n_scal = sc.threads.len() * sc.particles.len();
    let count = |s: &str| rows.iter().filter(|r| r["study"] == s).count();
    assert_eq!(
        (count("accuracy"), count("stability"), count("scaling")),
        (n_acc, n_stab, n_scal)
    );
    assert_eq!(rows.len(), n_acc + n_stab + n_scal);
    for col in [
        "case",
        "variant",
        "method",
        "eta",
        "fluid_particles",
        "spacing",
        "dt",
        "threads",
        "wall_s",
        "sim_time",
        "wall_per_sim_s",
        "ms_per_step",
        "density_error_avg",
        "outcome",
    ] {
        assert!(header.iter().any(|h| h == col), "no column {col}");
    }
    let mut errors = Vec::new();
    for c in &acc.cases {
        for e in &c.errors {
            errors.push((c.case.clone(), e.name()));
            assert!(header.contains(&format!("error_{}", e.name())));
            assert!(header.contains(&format!("pareto_{}", e.name())));
        }
    }

    // Every run that finished has its cost; wall per simulated second is wall / sim time.
    for r in &rows {
        if r["outcome"] == "stable" || r["outcome"] == "compression" {
            let (w, t, c) = (
                num(r, "wall_s"),
                num(r, "sim_time"),
                num(r, "wall_per_sim_s"),
            );
            assert!(w > 0.0 && t > 0.0, "{r:?}");
            assert!((c - w / t).abs() <= 1e-9 * c, "{r:?}");
        }
    }

    // The Pareto front, recomputed per case and error from the CSV's own numbers.
    for (case, e) in &errors {
        let of: Vec<&Rec> = rows
            .iter()
            .filter(|r| r["study"] == "accuracy" && &r["case"] == case)
            .filter(|r| !r[&format!("error_{e}")].is_empty())
            .collect();
        let pts: Vec<(f64, f64)> = of
            .iter()
            .map(|r| (num(r, "wall_per_sim_s"), num(r, &format!("error_{e}"))))
            .collect();
        assert!(
            !pts.is_empty(),
            "{case}: no run gave {e} (all guard-tripped?)"
        );
        for (i, r) in of.iter().enumerate() {
            let marked = &r[&format!("pareto_{e}")];
            assert_eq!(
                marked == "1",
                on_front(&pts, i),
                "{case} {e}: row {r:?} front mark wrong"
            );
        }
        let front: Vec<usize> = (0..pts.len()).filter(|&i| on_front(&pts, i)).collect();
        assert!(!front.is_empty());
        // The cheapest point and the most accurate one are always on it.
        let cheapest = (0..pts.len())
            .min_by(|&a, &b| pts[a].0.total_cmp(&pts[b].0))
            .unwrap();
        let best = (0..pts.len())
            .min_by(|&a, &b| pts[a].1.total_cmp(&pts[b].1))
            .unwrap();
        assert!(pts[front[0]].0.is_finite());
        assert!(front.iter().any(|&i| pts[i].0 == pts[cheapest].0));
        assert!(front.iter().any(|&i| pts[i].1 == pts[best].1));
    }

    // Stability cells: each classified, and the class agrees with the run's own figures.
    for r in rows.iter().filter(|r| r["study"] == "stability") {
        match r["outcome"].as_str() {
            "guard" => {
                assert!(num(r, "guard_time") >= 0.0, "{r:?}");
                assert!(r["message"].contains("guard"), "{r:?}");
            }
            o @ ("stable" | "compression") => {
                let (d, eta) = (num(r, "density_error_avg"), num(r, "eta"));
                assert_eq!(o == "compression", d > eta, "{r:?}");
                let m = spec.stability.iter().find(|m| m.name == r["map"]).unwrap();
                // Ran the whole duration, to within the last (fixed) step.
                let dt = num(r, "dt_set");
                let t = num(r, "sim_time");
                assert!(t >= m.duration - 1e-6 && t < m.duration + dt, "{r:?}");
                assert!((num(r, "dt") - dt).abs() < 1e-6 * dt, "fixed Δt: {r:?}");
            }
            o => panic!("stability cell not classified ({o}): {r:?}"),
        }
    }

    // Scaling: the exponent is finite and is the least-squares slope of the CSV's points.
    for &t in &sc.threads {
        let name = format!("threads={t}");
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r["study"] == "scaling" && r["variant"] == name)
            .map(|r| (num(r, "fluid_particles").ln(), num(r, "ms_per_step").ln()))
            .collect();
        assert_eq!(pts.len(), sc.particles.len());
        assert!(rows
            .iter()
            .filter(|r| r["variant"] == name)
            .all(|r| r["threads"] == t.to_string()));
        let n = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let k = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        let reported = summary["scaling"][&name]["exponent"]
            .as_f64()
            .unwrap_or(f64::NAN);
        assert!(reported.is_finite(), "{name}: exponent {reported}");
        assert!((reported - k).abs() < 1e-9, "{name}: {reported} vs {k}");
    }

    // Charts: every one named, as PNG and SVG, each a valid file with something drawn.
    let mut stems: Vec<String> = errors
        .iter()
        .map(|(c, e)| format!("accuracy_{c}_{e}"))
        .collect();
    for m in &spec.stability {
        stems.push(format!("stability_{}", m.name));
        if m.particles.len() > 1 {
            stems.push(format!("max_dt_{}", m.name));
        } else {
            stems.push(format!("iterations_{}", m.name));
        }
    }
    stems.push("scaling".into());
    let listed = summary["charts"].as_array().unwrap();
    assert_eq!(listed.len(), 2 * stems.len());
    for s in &stems {
        check_png(&dir.join(format!("{s}.png")));
        check_svg(&dir.join(format!("{s}.svg")));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The documented full sweep parses and names only known cases; a bad spec names its field.
#[test]
fn sweep_specs_parse_and_errors_name_the_field() {
    let text = std::fs::read_to_string("config/sweeps/full.yaml").unwrap();
    let full = Spec::from_yaml(&text, "config/sweeps/full.yaml").unwrap();
    assert_eq!(full.accuracy.unwrap().series.len(), 4);
    let text = std::fs::read_to_string("config/sweeps/robot_stability.yaml").unwrap();
    let robot = Spec::from_yaml(&text, "config/sweeps/robot_stability.yaml").unwrap();
    assert_eq!(robot.stability[0].thickness, Some(0.01));
    let e = Spec::from_yaml(
        "stability: [{name: m, case: towed_body3d, duration: 0.1, dt: [0.001], thickness: -1, variants: [{name: a}]}]\n",
        "s.yaml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("thickness must be positive"), "{e}");
    let e = Spec::from_yaml(
        "scaling: {case: dambreak3d, particles: [1], steps: 1, threads: [1], step: 2}\n",
        "s.yaml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("s.yaml") && e.contains("step"), "{e}");
    let e = Spec::from_yaml(
        "scaling: {case: nope, particles: [1], steps: 1, threads: [1]}\n",
        "s.yaml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown case 'nope'"), "{e}");
}
