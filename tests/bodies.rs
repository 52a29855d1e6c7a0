//! Bodies from URDF: Archimedes, the floating block of Qiu et al. 2017, a floating sphere, a
//! sinking box, no leak through a towed plate, thread independence of the wrenches, a pinned
//! elastic bar in a stream, and the scene errors bodies can cause.

use crate::util::{field, pool, run_case, set};
use fluid_node::cases::{self, Case, Measure, RunOptions};
use fluid_node::scene::{build, AnyWorld, Scene};
use fluid_node::sim::World;
use fluid_node::with_world;

/// A scene given as text, built as if it were the file `config/<name>.yaml`.
fn world_from(name: &str, yaml: &str, overrides: &[(String, String)]) -> AnyWorld {
    let file = format!("config/{name}.yaml");
    let scene = Scene::from_yaml(yaml, &file, overrides).unwrap_or_else(|e| panic!("{e}"));
    build(&scene, &file).unwrap_or_else(|e| panic!("{e}"))
}

fn case_from(name: &'static str, yaml: String, measure: Measure) -> Case {
    Case {
        name,
        description: "test",
        scene: Box::leak(yaml.into_boxed_str()),
        measure,
        steady_from: None,
    }
}

fn assert_archimedes(out: &serde_json::Map<String, serde_json::Value>, what: &str) {
    eprintln!("{what}: {out:?}");
    let e = field(out, "buoyancy_error");
    let t = field(out, "buoyancy_torque_error");
    assert!(e <= 0.03, "{what}: buoyancy error {e} above 3%");
    assert!(t <= 0.01, "{what}: torque {t} of ρ0·g·V·size above 1%");
}

#[test]
fn archimedes_box_3d() {
    let out = run_case("buoyancy3d", RunOptions::default(), 2).unwrap();
    assert!(field(&out, "solid_particles") > 0.0);
    assert_archimedes(&out, "box 3D");
}

#[test]
fn archimedes_sphere_3d() {
    let yaml = cases::find("buoyancy3d")
        .unwrap()
        .scene
        .replace("box.urdf", "sphere.urdf")
        // A sphere does not line up with the fluid lattice: its start-up is rougher than the
        // box's, and at η = 0.5% PCISPH lets it blow up in the first 0.04 s (measured). At
        // η = 0.2% it runs, in 92 s against 168 s at 0.1% (buoyancy error 0.45%).
        .replace("eta: 0.005", "eta: 0.002");
    let case = case_from("archimedes_sphere", yaml, Measure::Buoyancy);
    let out = pool(2)
        .install(|| cases::run(&case, &RunOptions::default(), &mut |_, _| {}))
        .unwrap();
    assert_archimedes(&out, "sphere 3D");
}

#[test]
fn archimedes_disc_2d() {
    // The y = 0 cross-section of urdf/sphere.urdf: a disc 0.1 m across, 20 particles.
    let yaml = "dim: 2
fluid: {spacing: 0.005, viscosity: 0.01}
solver: {eta: 0.001, warm_start: 0.5}
time: {dt: 0.0015, cfl: 0.4, duration: 2.5}
tank: {min: [0, 0], max: [0.2, 0.2], periodic: [x]}
fluid_blocks: [{min: [0, 0], max: [0.2, 0.14]}]
settle: {time: 2.0, damping: 5.0}
bodies:
  - {name: disc, urdf: package://fluid_node/sphere.urdf, pose: {xyz: [0.1, 0, 0.07]}}
";
    let case = case_from("archimedes_disc", yaml.into(), Measure::Buoyancy);
    let out = pool(2)
        .install(|| cases::run(&case, &RunOptions::default(), &mut |_, _| {}))
        .unwrap();
    assert_archimedes(&out, "disc 2D");
}

/// The floating block of Qiu, Liu & Han 2017, Sec. 3.3 (block 49 × 24 mm, 800.52 kg/m³, tank
/// 150 mm wide with 52 mm of water), held at centre height `z0` while the water settles for
/// 0.5 s, then free for `motion` s: the centre height against the time since release. The
/// support is 2.75 r0, not the paper's 2 r0, and the pressure force has the gradient
/// correction: eq. 5's zeroth-order residue drags a moving body in proportion to the pressure
/// (see `slow_body_feels_its_buoyancy`), and both take some of that off here.
fn floating_block(z0: f64, motion: f64) -> Vec<(f64, f64)> {
    let settle = 0.5;
    let yaml = format!(
        "dim: 2
fluid: {{spacing: 0.0012, support: 0.0033, viscosity: 0.001, xsph: 0.02}}
solver: {{eta: 0.001, gradient_correction: true}}
time: {{dt: 0.0003, cfl: 0.4, duration: {}}}
tank: {{min: [0, 0], max: [0.15, 0.1]}}
fluid_blocks: [{{min: [0, 0], max: [0.15, 0.052]}}]
settle: {{time: {settle}, damping: 5.0}}
bodies:
  - name: block
    urdf: package://fluid_node/floating_block.urdf
    pose: {{xyz: [0.075, 0, {z0}]}}
    kind: dynamic
    density: 800.52
    release_time: {settle}
",
        settle + motion
    );
    let mut w = world_from("floating_block", &yaml, &[]);
    let AnyWorld::D2(w) = &mut w else {
        unreachable!()
    };
    let across = 0.024 / w.params.spacing as f64;
    assert!(
        across >= 19.999,
        "{across} particles across the block height"
    );
    let mut series: Vec<(f64, f64)> = Vec::new();
    pool(2).install(|| {
        while w.time() < settle + motion {
            w.step().unwrap();
            if w.time() >= settle {
                series.push((w.time() - settle, w.bodies.list[0].com_world().z));
            }
        }
    });
    series
}

/// Qiu et al. 2017's experiment (Math. Probl. Eng. 2017, Sec. 3.3, its digitized height curve):
/// released from the floor, the block rises, overshoots and oscillates. The block starts two
/// particle spacings (2.4 mm) above the floor: with no fluid under it, no pressure can act on
/// its underside and it would stay pressed to the floor (the experiment's block has a water film
/// under it). Measured with 2 threads: first peak at 0.543 s at 42.8 mm (the experiment:
/// 0.37 s, 51 mm), mean 41.8 mm, period 0.386 s; with 2 r0 and eq. 5 a one-particle film never
/// lifts off, a two-particle film trips the guard while settling.
///
/// Why the first peak cannot pass in 2D: 2D potential flow of this scene
/// (tests/reference/floating_block_potential_flow.py `rise`: inviscid, linear free surface,
/// the block's geometry exact) released from rest at 14.4 mm is at 36.9 mm at 0.37 s, still
/// under the surface and rising at 0.116 m/s, where the experiment's block is at its 51 mm peak.
/// The squeeze flow under a 2D block near the floor gives it 7.5 kg/m of added mass at a 2.4 mm
/// gap (8× its mass); from the experiment's own state at 0.138 s (16.5 mm, 0.1 m/s) the model
/// follows the data within 11 ms up to 40 mm, so it is the lift-off that is faster than 2D
/// hydrodynamics allows (a block of finite length sheds that added mass through its ends).
/// This simulation is 10–14% behind the model (20, 30, 35 mm at 0.215, 0.35, 0.404 s against
/// 0.194, 0.310, 0.354 s), most of it at lift-off: its acceleration at the 2.4 mm gap, where the
/// film is two particles thick, is 0.215 m/s² against the model's 0.273, at 24 and 30 mm
/// within 3–9% of it. Then it surfaces through a water layer (118 particles, 0.17 kg/m, on the
/// block's top face when released at 36 mm; 73 at its peak) that drains slowly and damps the
/// first overshoot; released above the surface the heave is lightly damped
/// (`floating_block_heave_matches_2d_potential_flow`).
///
/// So, as decided: the mean height (within 5% of 43.2 mm) and the period (within 10% of 0.37 s)
/// are asserted, and the first peak's time is reported, not asserted.
#[test]
fn floating_block_qiu_2017() {
    let series = floating_block(0.0144, 1.5);
    let mean: f64 = {
        let v: Vec<f64> = series
            .iter()
            .filter(|(t, _)| (0.5..=1.5).contains(t))
            .map(|s| s.1)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    // Maxima of the centre height (smoothed over 5 ms against particle noise).
    let peaks = maxima(&series, 0.005);
    eprintln!("floating block: mean {mean:.5} m, maxima {peaks:?}");
    assert!(
        (mean - 0.0432).abs() <= 0.05 * 0.0432,
        "mean centre height {mean:.5} m, Archimedes 0.0432 m"
    );
    assert!(peaks.len() >= 2, "no two maxima: {peaks:?}");
    let (t1, t2) = (peaks[0].0, peaks[1].0);
    eprintln!(
        "floating block: first peak at {t1:.3} s, {:.5} m (data 0.37 s, 51 mm; reported, not asserted)",
        peaks[0].1
    );
    assert!(
        ((t2 - t1) - 0.37).abs() <= 0.037,
        "period {:.3} s, data 0.37 s",
        t2 - t1
    );
}

/// The same block released floating, 3.2 mm below its equilibrium (centre at 40 mm, top 2 mm
/// above the water), against 2D potential flow of the tank
/// (tests/reference/floating_block_potential_flow.py `heave`, linearised about the floating
/// position): maxima at 0.194 and 0.587 s (period 0.393 s), undamped, as the tank's walls send
/// every wave back. Period within 10% (as `floating_block_qiu_2017` allows the experiment's).
/// Damping: the experiment's ratio is about ζ = 0.055 (its second trough to peak, 36.4 → 48.8
/// mm after a swing of 14.8 mm); at most twice that, ζ ≤ 0.11, is a swing ratio over one
/// period of at least exp(−2π·0.11) = 0.50. Measured: maxima at 0.20 and 0.60 s (44.8 and
/// 44.4 mm), minimum 40.6 mm, swing ratio 0.79 (ζ ≈ 0.04).
#[test]
fn floating_block_heave_matches_2d_potential_flow() {
    let z0 = 0.040;
    let series = floating_block(z0, 0.75);
    let peaks = maxima(&series, 0.005);
    let negated: Vec<(f64, f64)> = series.iter().map(|&(t, z)| (t, -z)).collect();
    let troughs: Vec<(f64, f64)> = maxima(&negated, 0.005)
        .into_iter()
        .map(|(t, z)| (t, -z))
        .collect();
    eprintln!("floating block heave: maxima {peaks:?}, minima {troughs:?}");
    assert!(peaks.len() >= 2, "no two maxima: {peaks:?}");
    let period = peaks[1].0 - peaks[0].0;
    assert!(
        (period - 0.393).abs() <= 0.1 * 0.393,
        "period {period:.3} s, 2D potential flow 0.393 s"
    );
    let trough = troughs
        .iter()
        .find(|t| t.0 > peaks[0].0 && t.0 < peaks[1].0)
        .unwrap_or_else(|| panic!("no minimum between the maxima: {troughs:?}"));
    let ratio = (peaks[1].1 - trough.1) / (peaks[0].1 - z0);
    assert!(
        ratio >= 0.5,
        "swing ratio over one period {ratio:.3}: damping ratio above 0.11"
    );
}

/// A body that starts over a water film of one or two particles gets a warning naming the face;
/// resting on the face, three spacings off, or near a face with no water, none (see
/// `thin_film` in scene/bodies.rs).
#[test]
fn thin_film_under_a_body_is_warned() {
    let warnings = |z: f64| {
        let yaml = format!(
            "dim: 2
fluid: {{spacing: 0.0024}}
time: {{dt: 0.0006, duration: 0.1}}
tank: {{min: [0, 0], max: [0.15, 0.1]}}
fluid_blocks: [{{min: [0, 0], max: [0.15, 0.052]}}]
bodies:
  - name: block
    urdf: package://fluid_node/floating_block.urdf
    pose: {{xyz: [0.075, 0, {z}]}}
    kind: dynamic
    density: 800.52
"
        );
        match world_from("thin_film", &yaml, &[]) {
            AnyWorld::D2(w) => w.warnings,
            AnyWorld::D3(_) => unreachable!(),
        }
    };
    // The block is 24 mm tall: its centre at 12 mm puts it on the floor.
    for (z, film) in [
        (0.012, false),
        (0.0144, true),
        (0.0168, true),
        (0.0192, false),
    ] {
        let w = warnings(z);
        let warned = w
            .iter()
            .any(|m| m.contains("z-min face") && m.contains("'block'"));
        assert_eq!(warned, film, "centre at {z} m: {w:?}");
    }
    // At 85.6 mm the block is 1 r0 under the tank's top, in air (the water is 52 mm deep).
    let w = warnings(0.0856);
    assert!(w.is_empty(), "{w:?}");
}

/// Mean vertical fluid force, N/m, on the floating block moving upward at `speed` (kinematic)
/// in 220 mm of water, over 0.33–0.6 s, its centre then at 86.6–92 mm when it starts at `z0`.
fn block_force_while_moving(z0: f64, speed: f64) -> f64 {
    let yaml = format!(
        "dim: 2
fluid: {{spacing: 0.0024, viscosity: 0.001, xsph: 0.0}}
solver: {{eta: 0.002, gradient_correction: true}}
time: {{dt: 0.0006, duration: 0.6}}
tank: {{min: [0, 0], max: [0.15, 0.25]}}
fluid_blocks: [{{min: [0, 0], max: [0.15, 0.22]}}]
settle: {{time: 0.3, damping: 5.0}}
bodies:
  - name: block
    urdf: package://fluid_node/floating_block.urdf
    pose: {{xyz: [0.075, 0, {z0}]}}
    kind: kinematic
    velocity: [0, 0, {speed}]
"
    );
    let mut w = world_from("slow_body", &yaml, &[]);
    let AnyWorld::D2(w) = &mut w else {
        unreachable!()
    };
    let (mut sum, mut n) = (0.0, 0);
    while w.time() < 0.6 {
        w.step().unwrap();
        if w.time() >= 0.33 {
            sum += w.bodies.list[0].wrench.force.z;
            n += 1;
        }
    }
    sum / n as f64
}

/// A body moving slowly through water at rest feels its buoyancy less a drag of about
/// ½ρU²·b·C_d: 0.025 N/m for the block at 0.02 m/s (C_d ≈ 2.5), 0.2% of it. With eq. 5 as it
/// stands it does not: 8.80 N/m moving against 11.51 held at the window's mean height
/// (Archimedes 11.54), 24% less. That deficit is eq. 5's zeroth-order residue,
/// 2 p_i Σ_j V_j ∇W_ij, which resists every change a moving body makes to the particle
/// arrangement in proportion to the pressure: it was the same for μ = 0, 10⁻³ and 10⁻², for
/// η = 0.0003 and 0.001, with or without side walls, halved with half gravity, and with no
/// gravity a uniform 1400 Pa gave 2–4 N/m where 0 Pa gave 0.05–0.2. A wider kernel has less
/// of it (held − moving by support in r0: 2 → 2.89 N/m, 2.5 → 1.16, 2.75 → 0.70, 3 → 1.97).
/// So the scene runs with `solver.gradient_correction`, which removes the residue
/// (see `sim::pressure::gradient_correction`): measured 11.455 N/m moving against 11.493 held
/// (at η = 0.001, 11.480 against 11.469, in 30 s instead of 16).
#[test]
fn slow_body_feels_its_buoyancy() {
    // The two runs side by side, one thread each (one run does not keep two cores busy).
    let (moving, held) = std::thread::scope(|s| {
        let m = s.spawn(|| pool(1).install(|| block_force_while_moving(0.08, 0.02)));
        let h = pool(1).install(|| block_force_while_moving(0.0893, 0.0));
        (m.join().unwrap(), h)
    });
    eprintln!("slow body: {moving:.3} N/m moving at 0.02 m/s, {held:.3} N/m held");
    assert!(
        (moving - held).abs() <= 0.02 * held,
        "moving {moving:.3} N/m, held {held:.3} N/m: a drag of {:.3} N/m where about 0.025 is physical",
        held - moving
    );
    // Held, the corrected block still feels Archimedes' force, ρ0·g·V = 11.54 N/m.
    assert!((held - 11.54).abs() <= 0.03 * 11.54, "held {held:.3} N/m");
}

/// A dynamic body lighter than the water it pushes aside, released fully submerged, feels a
/// force that does not alternate from step to step. Coupled explicitly (the fluid predicted
/// against the body's start-of-step velocity) the floating block's force alternated by about
/// ±100 N/m about its weight of 9.2 N/m, so consecutive deviations were anti-correlated
/// (lag-1 autocorrelation near −1); noise has about 0 and a smooth force about +1. Measured on
/// this scene: −0.993 (rms 78 N/m) coupled explicitly, 0.759 (rms 3.5 N/m) with the body in the
/// pressure solve. The alternation needs the deep water and this resolution: at 2.4 mm, or in
/// 80 mm of water, the explicit coupling did not alternate either.
#[test]
fn light_body_force_does_not_alternate() {
    let yaml = "dim: 2
fluid: {spacing: 0.0012, viscosity: 0.001}
solver: {eta: 0.001}
time: {dt: 0.0003, cfl: 0.4, duration: 0.5}
tank: {min: [0, 0], max: [0.15, 0.25]}
fluid_blocks: [{min: [0, 0], max: [0.15, 0.22]}]
settle: {time: 0.06, damping: 5.0}
bodies:
  - name: block
    urdf: package://fluid_node/floating_block.urdf
    pose: {xyz: [0.075, 0, 0.08]}
    kind: dynamic
    density: 800.52
    release_time: 0.06
";
    let mut w = world_from("light_body", yaml, &[]);
    let AnyWorld::D2(w) = &mut w else {
        unreachable!()
    };
    let mut f: Vec<f64> = Vec::new();
    pool(2).install(|| {
        while w.time() < 0.1 {
            w.step().unwrap();
            if w.time() > 0.065 {
                f.push(w.bodies.list[0].wrench.force.z);
            }
        }
    });
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let d: Vec<f64> = f.iter().map(|x| x - mean).collect();
    let var = d.iter().map(|x| x * x).sum::<f64>();
    let lag1 = d.windows(2).map(|p| p[0] * p[1]).sum::<f64>() / var;
    let rms = (var / d.len() as f64).sqrt();
    eprintln!("light body: mean force {mean:.3} N/m, rms deviation {rms:.3}, lag-1 autocorrelation {lag1:.3}");
    assert!(
        lag1 > -0.5,
        "the force alternates step to step: lag-1 autocorrelation {lag1:.3} (rms {rms:.3} N/m about {mean:.3})"
    );
}

/// Local maxima (time, value) of a series after a moving average over `window` seconds,
/// ignoring wiggles smaller than 0.5 mm.
fn maxima(s: &[(f64, f64)], window: f64) -> Vec<(f64, f64)> {
    let dt = (s[1].0 - s[0].0).max(1e-9);
    let k = ((window / dt) as usize).max(1);
    let sm: Vec<(f64, f64)> = (0..s.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(k), (i + k + 1).min(s.len()));
            (
                s[i].0,
                s[a..b].iter().map(|p| p.1).sum::<f64>() / (b - a) as f64,
            )
        })
        .collect();
    let mut out = Vec::new();
    let mut last_min = f64::INFINITY;
    let mut cand: Option<(f64, f64)> = None;
    for p in &sm {
        last_min = last_min.min(p.1);
        match cand {
            Some(c) if p.1 > c.1 => cand = Some(*p),
            Some(c) if c.1 - p.1 > 0.0005 => {
                out.push(c);
                cand = None;
                last_min = p.1;
            }
            None if p.1 - last_min > 0.0005 => cand = Some(*p),
            _ => {}
        }
    }
    out
}

/// Draft of a floating sphere from volume conservation: the fluid's lattice volume plus the
/// submerged cap fill the tank's cross-section up to the water level.
fn sphere_draft(w: &World<3>, radius: f64) -> f64 {
    let r0 = w.params.spacing as f64;
    let area = w.domain.length(0) as f64 * w.domain.length(1) as f64;
    let vf = w.fluid.len() as f64 * r0.powi(3);
    let zb = w.bodies.list[0].com_world().z - radius;
    let cap = |d: f64| {
        let d = d.clamp(0.0, 2.0 * radius);
        std::f64::consts::PI * d * d * (3.0 * radius - d) / 3.0
    };
    let mut d = radius;
    for _ in 0..50 {
        d = (vf + cap(d)) / area - zb;
    }
    d
}

#[test]
fn floating_sphere_3d_ten_seconds() {
    // η = 0.2%: mean draft 0.05132 m in 78 s; at 0.1% 0.05110 m in 160 s, at 0.5% 0.05170 m.
    let yaml = "dim: 3
fluid: {spacing: 0.01, viscosity: 0.01}
solver: {eta: 0.002, warm_start: 0.5}
time: {dt: 0.002, cfl: 0.4, duration: 10}
tank: {min: [0, 0, 0], max: [0.2, 0.2, 0.3], periodic: [x, y]}
fluid_blocks: [{min: [0, 0, 0], max: [0.2, 0.2, 0.16]}]
settle: {time: 0.5, damping: 5.0}
bodies:
  - name: ball
    urdf: package://fluid_node/sphere.urdf
    pose: {xyz: [0.1, 0.1, 0.185]}
    kind: dynamic
    density: 500
    release_time: 0.5
";
    let mut w = world_from("floating_sphere", yaml, &[]);
    let AnyWorld::D3(w) = &mut w else {
        unreachable!()
    };
    let radius = 0.05;
    let (mut drafts, mut early, mut late) = (Vec::new(), Vec::new(), Vec::new());
    pool(2).install(|| {
        while w.time() < 10.0 {
            w.step().unwrap_or_else(|e| panic!("guard tripped: {e}"));
            let (t, z) = (w.time(), w.bodies.list[0].com_world().z);
            if t >= 8.0 {
                drafts.push(sphere_draft(w, radius));
            }
            if (1.0..3.0).contains(&t) {
                early.push(z);
            }
            if t >= 8.0 {
                late.push(z);
            }
        }
    });
    let mean = drafts.iter().sum::<f64>() / drafts.len() as f64;
    let amp = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    eprintln!(
        "floating sphere: mean draft {mean:.5} m (Archimedes {radius}), heave {:.5} → {:.5} m",
        amp(&early),
        amp(&late)
    );
    // 500 kg/m³ is half of ρ0: Archimedes puts the waterline at the equator, draft = R.
    assert!(
        (mean - radius).abs() <= 0.05 * radius,
        "mean draft {mean:.5} m"
    );
    assert!(amp(&late) < amp(&early), "heave amplitude not decreasing");
}

/// A dynamic box in a 2D tank sinks, lands and comes to rest on the floor: no guard trip, no
/// body particle through the floor, no fluid particle out of the tank, the bottom within r0 of
/// the floor, and at rest by the criterion, below 5 mm/s over the last 0.2 s. `half`: the box's half height, m. The solves start from the hydrostatic column
/// (`solver.hydrostatic_start`), as a scene with a body resting on the floor should: from their
/// default starts PCISPH rocks the dense box at 5–14 mm/s and trips the guard as the heavy box
/// lands, and DFSPH rocks the dense box at 5–22 mm/s and takes its 100-iteration limit every
/// step of the heavy box's run.
fn box_lands(name: &str, yaml: &str, method: &str, half: f64, until: f64) {
    let overrides = [
        set("solver.method", method),
        set("solver.hydrostatic_start", "true"),
    ];
    let mut w = world_from(name, yaml, &overrides);
    let AnyWorld::D2(w) = &mut w else {
        unreachable!()
    };
    let r0 = w.params.spacing as f64;
    let (mut lowest, mut last_moving) = (f64::INFINITY, 0.0);
    pool(2).install(|| {
        while w.time() < until {
            w.step()
                .unwrap_or_else(|e| panic!("{name}, {method}: guard tripped: {e}"));
            let b = &w.bodies.list[0];
            let z = b
                .particle_positions()
                .iter()
                .map(|p| p.z)
                .fold(f64::INFINITY, f64::min);
            lowest = lowest.min(z);
            if b.velocity.norm() >= 0.005 {
                last_moving = w.time();
            }
        }
    });
    let b = &w.bodies.list[0];
    let bottom = b.com_world().z - half;
    eprintln!(
        "{name}, {method}: bottom {bottom:.5} m, lowest particle {lowest:.5} m, speed {:.4} m/s, last above 5 mm/s at t = {last_moving:.3} s",
        b.velocity.norm()
    );
    // Past the wall's first layer of particles: through the wall, not pressed against it.
    let (lo, hi, m) = (w.domain.lo, w.domain.hi, w.params.spacing / 2.0);
    let out = w
        .fluid
        .x
        .iter()
        .filter(|x| (0..2).any(|k| x[k] < lo[k] - m || x[k] > hi[k] + m))
        .count();
    assert_eq!(out, 0, "{name}, {method}: fluid particles out of the tank");
    // The outermost layer is r0/2 inside the surface: a particle below 0 is through the floor.
    assert!(
        lowest > 0.0,
        "{name}, {method}: body particle at z = {lowest} passed the floor"
    );
    assert!(
        bottom.abs() < r0,
        "{name}, {method}: box bottom at {bottom} m, not on the floor"
    );
    assert!(
        last_moving <= until - 0.2,
        "{name}, {method}: above 5 mm/s at t = {last_moving:.3} s, within the last 0.2 s (speed now {:.4} m/s)",
        b.velocity.norm()
    );
}

/// A 2500 kg/m³ box released in a 2D tank at the default CFL 0.4, with every pressure method
/// but WCSPH. The water squeezed out from under it runs along the floor through a gap of one
/// or two particles; the fluid is kept out of the box's geometry (`body_collision`). The issue's
/// rest criterion: below 5 mm/s over the last 0.2 s (measured: from 1.13 s with PCISPH, 0.82 s
/// with DFSPH).
fn dense_box_lands(method: &str) {
    let yaml = "dim: 2
fluid: {spacing: 0.005, viscosity: 0.01}
solver: {eta: 0.001}
time: {dt: 0.0005, cfl: 0.4, duration: 2.0}
tank: {min: [0, 0], max: [0.3, 0.3]}
fluid_blocks: [{min: [0, 0], max: [0.3, 0.22]}]
settle: {time: 0.3, damping: 5.0}
bodies:
  - name: weight
    urdf: package://fluid_node/box.urdf
    pose: {xyz: [0.15, 0, 0.14]}
    kind: dynamic
    density: 2500
    release_time: 0.3
";
    box_lands("sinking_box", yaml, method, 0.05, 2.0);
}

#[test]
fn dense_box_sinks_and_rests_on_the_floor_pcisph() {
    dense_box_lands("pcisph");
}

#[test]
fn dense_box_sinks_and_rests_on_the_floor_dfsph() {
    dense_box_lands("dfsph");
}

/// The landing case: a 20 mm box of 2120 kg/m³ (20 r0 across, r0 = 1 mm) released at
/// the free surface of a 2D tank 7.5 box widths wide and 6.5 deep (19,300 fluid particles), at
/// CFL 0.4 with Δt at most 0.5 ms. The tank is 130 r0 deep; from the hydrostatic column both
/// solves take a few iterations a step (about 13 s each on 2 cores).
fn heavy_box_lands(method: &str) {
    let yaml = "dim: 2
fluid: {spacing: 0.001, viscosity: 0.01}
solver: {eta: 0.001}
time: {dt: 0.0005, cfl: 0.4, duration: 1.0}
tank: {min: [0, 0], max: [0.15, 0.16]}
fluid_blocks: [{min: [0, 0], max: [0.15, 0.13]}]
settle: {time: 0.1, damping: 5.0}
bodies:
  - name: weight
    urdf: package://fluid_node/cube20mm.urdf
    pose: {xyz: [0.075, 0, 0.13]}
    kind: dynamic
    density: 2120
    release_time: 0.1
";
    box_lands("heavy_box", yaml, method, 0.01, 1.0);
}

#[test]
fn heavy_box_released_at_the_surface_rests_on_the_floor_pcisph() {
    heavy_box_lands("pcisph");
}

#[test]
fn heavy_box_released_at_the_surface_rests_on_the_floor_dfsph() {
    heavy_box_lands("dfsph");
}

#[test]
fn towed_plate_does_not_leak() {
    let out = run_case("towed_body3d", RunOptions::default(), 2).unwrap();
    eprintln!("towed plate: {out:?}");
    assert!(field(&out, "sim_time") >= 1.0 - 1e-6);
    assert_eq!(
        field(&out, "leaked_particles"),
        0.0,
        "fluid crossed the plate"
    );
}

#[test]
fn wrenches_are_thread_independent() {
    let run = |threads: usize| {
        let mut w = world_from(
            "towed_body3d",
            cases::find("towed_body3d").unwrap().scene,
            &[set("fluid.spacing", "0.02")],
        );
        pool(threads).install(|| {
            with_world!(&mut w, w => {
                let mut v = Vec::new();
                for _ in 0..20 {
                    w.step().unwrap();
                    let wr = w.bodies.list[0].wrench;
                    v.push((wr.force, wr.torque));
                }
                v
            })
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(
        a.iter().any(|(f, _)| f.norm() > 0.0),
        "no force on the plate"
    );
    assert_eq!(a, b, "wrenches differ between 1 and 2 threads");
}

/// A bar pinned at its foot in a 1 m/s stream (periodic tank, no gravity) bends downstream. The
/// bar (urdf/elastic_bar.urdf, 0.2 × 0.02 m in 2D, 1200 kg/m³) stands on the floor of a channel
/// twice its height, its bottom 0.02 m pinned; the drive holds the mean stream at 1 m/s and its
/// damping zone clears the wake before the period brings it round. Overlapping clusters (radius
/// 0.03 m) give the bar bending; one cluster would turn it about its foot as a rigid rod.
#[test]
fn pinned_bar_bends_downstream() {
    let yaml = "dim: 2
fluid: {spacing: 0.005, viscosity: 0.01}
solver: {eta: 0.001}
time: {dt: 0.0005, cfl: 0.2, duration: 0.3}
gravity: [0, 0, 0]
tank: {min: [0, 0], max: [0.6, 0.4], periodic: [x]}
fluid_blocks: [{min: [0, 0], max: [0.6, 0.4], velocity: [1.0, 0]}]
drive: {velocity: [1.0, 0], time_constant: 0.1, damping_zone: {min: [0.45, 0], max: [0.6, 0.4], time_constant: 0.05}}
bodies:
  - name: bar
    urdf: package://fluid_node/elastic_bar.urdf
    pose: {xyz: [0.2, 0, 0.1], rpy: [0, -1.5707963267948966, 0]}
    kind: deformable
    density: 1200
    msm: {alpha: 0.3, damping: 5, cluster_radius: 0.03, pinned: {min: [-1, -1, -1], max: [-0.08, 1, 1]}}
";
    let mut w = world_from("pinned_bar", yaml, &[]);
    let AnyWorld::D2(w) = &mut w else {
        unreachable!()
    };
    let rest = w.bodies.list[0].particle_positions();
    pool(2).install(|| {
        while w.time() < 0.3 {
            w.step().unwrap_or_else(|e| panic!("guard tripped: {e}"));
        }
    });
    // Deflection along the bar: mean downstream displacement in five bins of rest height (the
    // bar's arc length: it stood from z = 0 to 0.2).
    let pts = w.bodies.list[0].particle_positions();
    let mut bins = [(0.0f64, 0usize); 5];
    for (p0, p) in rest.iter().zip(&pts) {
        let k = ((p0.z / 0.2 * 5.0).floor() as isize).clamp(0, 4) as usize;
        bins[k].0 += p.x - p0.x;
        bins[k].1 += 1;
    }
    let w_of: Vec<f64> = bins.iter().map(|(s, n)| s / *n as f64).collect();
    eprintln!("pinned bar deflection by height: {w_of:?}");
    let tip = w_of[4];
    assert!(tip > 0.0, "tip deflection {tip} not downstream");
    let curv: Vec<f64> = (1..4)
        .map(|k| w_of[k + 1] - 2.0 * w_of[k] + w_of[k - 1])
        .collect();
    assert!(
        curv.iter().all(|&c| c > 0.0) || curv.iter().all(|&c| c < 0.0),
        "curvature changes sign along the bar: {curv:?}"
    );
}

#[test]
fn body_errors_name_the_file_and_the_link() {
    let base = "dim: 3
fluid: {spacing: 0.01}
time: {dt: 0.001}
tank: {min: [0, 0, 0], max: [0.3, 0.3, 0.3]}
fluid_blocks: [{min: [0, 0, 0], max: [0.3, 0.3, 0.2]}]
bodies:
  - {name: box, urdf: package://fluid_node/box.urdf, pose: {xyz: [XYZ]}}
";
    let err = |yaml: &str| {
        let file = "config/errors.yaml";
        match Scene::from_yaml(yaml, file, &[]).and_then(|s| build(&s, file).map(|_| ())) {
            Ok(()) => panic!("no error for {yaml}"),
            Err(e) => e.to_string(),
        }
    };
    let e = err(&base.replace("XYZ", "0.29, 0.15, 0.1"));
    assert!(
        e.contains("config/errors.yaml")
            && e.contains("box.urdf")
            && e.contains("link 'box'")
            && e.contains("outside the tank"),
        "{e}"
    );
    let e = err(&base
        .replace("XYZ", "0.15, 0.15, 0.1")
        .replace("box.urdf", "nothing.urdf"));
    assert!(
        e.contains("bodies[0].urdf") && e.contains("nothing.urdf"),
        "{e}"
    );
    let e = err(&base
        .replace("XYZ", "0.15, 0.15, 0.1")
        .replace("}}\n", "}, kind: dynamic, density: -3}\n"));
    assert!(e.contains("bodies[0].density"), "{e}");
}

#[test]
fn fluid_inside_a_body_is_removed_at_spawn() {
    let w = world_from("buoyancy3d", cases::find("buoyancy3d").unwrap().scene, &[]);
    let AnyWorld::D3(w) = &w else { unreachable!() };
    // The box holds 20³ lattice cells of fluid; all of them go, and nothing else does.
    assert_eq!(w.removed_at_spawn, 8000);
}
