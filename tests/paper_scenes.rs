//! The paper's scenes as cases: `propeller2d` (Fig. 6), `dolphin3d` (Fig. 7), `elastic_bar2d` and
//! `elastic_bar3d` (Fig. 1 a and c). Smoke tests: each case builds from its config, runs a handful
//! of steps at a reduced resolution on 2 threads, and keeps the state finite with its bodies doing
//! what the scene scripts (a hub held, a path followed, a bar towed by its top). How long each
//! scene stays stable at full resolution is measured with `fluid_bench` and reported in
//! docs/benchmarks.md, not asserted here.

use crate::util::{field, pool, run_case};
use fluid_node::cases::{self, RunOptions};
use fluid_node::scene::{build, AnyWorld};
use fluid_node::sim::bodies::Body;
use fluid_node::sim::World;
use nalgebra::Vector3;

/// The case's world at about `particles` fluid particles.
fn world(name: &str, particles: Option<usize>, turbulence: Option<bool>) -> AnyWorld {
    let case = cases::find(name).expect("case exists");
    let opts = RunOptions {
        particles,
        turbulence,
        ..Default::default()
    };
    let scene = case.scene(&opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    build(&scene, &format!("config/{name}.yaml")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `k` steps on 2 threads; a guard trip fails the test with its message.
fn steps<const D: usize>(w: &mut World<D>, k: usize, what: &str) {
    pool(2).install(|| {
        for _ in 0..k {
            w.step()
                .unwrap_or_else(|e| panic!("{what}: guard tripped: {e}"));
        }
    });
}

/// Every fluid position and velocity finite, and no particle faster than `vmax` (m/s).
fn assert_fluid_sane<const D: usize>(w: &World<D>, vmax: f32, what: &str) {
    assert!(
        w.fluid.x.iter().all(|x| x.iter().all(|c| c.is_finite())),
        "{what}: non-finite fluid position"
    );
    let v = w.fluid.v.iter().map(|v| v.norm()).fold(0.0f32, f32::max);
    assert!(v.is_finite() && v <= vmax, "{what}: fluid speed {v} m/s");
}

/// Fluid count within 10% of the target the spacing was scaled for (fluid inside the bodies is
/// removed at spawn; the lattice count is a step function of the spacing).
fn assert_count_near<const D: usize>(w: &World<D>, target: usize, what: &str) {
    let n = w.fluid.len() as f64;
    assert!(
        (n - target as f64).abs() <= 0.1 * target as f64,
        "{what}: {n} fluid particles for a target of {target}"
    );
}

/// Each particle's distance from where the body's best-fit rigid motion puts it, m.
fn deformation(b: &Body) -> f64 {
    b.particle_positions()
        .iter()
        .zip(&b.local)
        .map(|(x, l)| (x - (b.pose * nalgebra::Point3::from(*l)).coords).norm())
        .fold(0.0, f64::max)
}

/// A deformable body's pinned particles and their positions.
fn pinned(b: &Body) -> Vec<Vector3<f64>> {
    let d = b.deformable.as_ref().expect("deformable");
    d.x.iter()
        .zip(d.model.pinned())
        .filter(|(_, &p)| p)
        .map(|(x, _)| *x)
        .collect()
}

#[test]
fn propeller2d_is_held_at_its_hub() {
    const N: usize = 2600;
    const K: usize = 10;
    let mut w = world("propeller2d", Some(N), None);
    let AnyWorld::D2(w) = &mut w else {
        panic!("propeller2d is 2D")
    };
    assert_count_near(w, N, "propeller2d");
    assert!(w.turbulence().is_some(), "turbulence on by default");
    let b = &w.bodies.list[0];
    assert!(b.deformable.is_some(), "the propeller is deformable");
    assert!(b.local.len() > 10, "{} propeller particles", b.local.len());
    let hub0 = pinned(b);
    assert!(
        !hub0.is_empty() && hub0.len() < b.local.len() / 2,
        "{} of {} particles pinned at the hub",
        hub0.len(),
        b.local.len()
    );
    steps(w, K, "propeller2d");
    assert_fluid_sane(w, 3.0, "propeller2d");
    let b = &w.bodies.list[0];
    // Held: the hub does not move; the stream pushes the blades, a little in K steps.
    for (a, c) in hub0.iter().zip(pinned(b)) {
        assert!((a - c).norm() < 1e-9, "hub particle moved from {a} to {c}");
    }
    let r0 = w.params.spacing as f64;
    let def = deformation(b);
    assert!(def < 0.25 * r0, "deformation {def} m after {K} steps");
    // The stream pushes the propeller downstream.
    let f = b.wrench.force;
    assert!(
        f.x > 0.0,
        "fluid force {f} N on the propeller in a stream along +x"
    );
}

#[test]
fn dolphin3d_follows_its_path_and_beats_its_tail() {
    // 25k fluid particles, r0 ≈ 0.03 m; at 15k (r0 ≈ 0.036 m) the guard trips at step 1
    // (measured): the 0.04 m fluke is then thinner than two spacings.
    const N: usize = 25000;
    const K: usize = 10;
    let mut w = world("dolphin3d", Some(N), None);
    let AnyWorld::D3(w) = &mut w else {
        panic!("dolphin3d is 3D")
    };
    assert_count_near(w, N, "dolphin3d");
    let t = w
        .params
        .turbulence
        .as_ref()
        .expect("turbulence on by default");
    assert!(t.dissipation, "dissipation on by default");
    assert_eq!(w.bodies.list.len(), 2, "body and fluke");
    assert!(w.walls.len() > w.first_body_particle(), "solid particles");
    let (c0, q0) = (w.bodies.list[0].pose, w.bodies.list[1].pose);
    steps(w, K, "dolphin3d");
    assert_fluid_sane(w, 5.0, "dolphin3d");
    let time = w.time();
    // The path: the root at 1 m/s along +x (config/dolphin3d.yaml).
    let d = w.bodies.list[0].pose.translation.vector - c0.translation.vector;
    assert!(
        (d - Vector3::new(time, 0.0, 0.0)).norm() < 1e-6,
        "body moved {d} in {time} s"
    );
    // The tail: the fluke's pitch relative to the body is 0.3·sin(2π·2·t) rad about y.
    let rel = w.bodies.list[0].pose.rotation.inverse() * w.bodies.list[1].pose.rotation;
    let pitch = rel.scaled_axis().y;
    let want = 0.3 * (2.0 * std::f64::consts::PI * 2.0 * time).sin();
    assert!(
        (pitch - want).abs() < 1e-6,
        "fluke pitch {pitch} rad, scripted {want} rad"
    );
    let rel0 = c0.rotation.inverse() * q0.rotation;
    assert!(rel0.angle() < 1e-9, "the fluke starts straight");
    // The moving body sets the water moving.
    let v = w.fluid.v.iter().map(|v| v.norm()).fold(0.0f32, f32::max);
    assert!(v > 0.1, "fluid max speed {v} m/s behind a 1 m/s body");
}

#[test]
fn dolphin3d_dissipation_switch() {
    let opts = |d| RunOptions {
        particles: Some(25000),
        steps: Some(2),
        dissipation: Some(d),
        ..Default::default()
    };
    let off = run_case("dolphin3d", opts(false), 2).unwrap();
    assert_eq!(off["dissipation"], serde_json::json!(false));
    assert!(field(&off, "solid_particles") > 0.0);
    let no_turbulence = RunOptions {
        turbulence: Some(false),
        ..opts(false)
    };
    let e = run_case("dolphin3d", no_turbulence, 2).unwrap_err();
    assert!(e.to_string().contains("without turbulence"), "{e}");
}

/// A bar towed by its top: the pinned top follows the tow exactly, the body exists, is
/// deformable, moves with the tow, and deforms little in a few steps.
fn towed_bar<const D: usize>(w: &mut World<D>, target: Option<usize>, what: &str) {
    const K: usize = 10;
    const TOW: f64 = 0.5; // m/s, config/elastic_bar*.yaml
    if let Some(n) = target {
        assert_count_near(w, n, what);
    }
    let b = &w.bodies.list[0];
    assert!(b.deformable.is_some(), "{what}: the bar is deformable");
    assert!(
        b.local.len() >= 20,
        "{what}: {} bar particles",
        b.local.len()
    );
    let top0 = pinned(b);
    assert!(!top0.is_empty(), "{what}: no pinned particles");
    let c0 = b.com_world();
    steps(w, K, what);
    assert_fluid_sane(w, 3.0, what);
    let time = w.time();
    let b = &w.bodies.list[0];
    for (a, c) in top0.iter().zip(pinned(b)) {
        let d = c - a;
        assert!(
            (d - Vector3::new(TOW * time, 0.0, 0.0)).norm() < 1e-9,
            "{what}: pinned particle moved {d} in {time} s"
        );
    }
    let dx = b.com_world().x - c0.x;
    assert!(
        dx > 0.0 && dx <= TOW * time * (1.0 + 1e-9),
        "{what}: bar moved {dx} m against a tow of {} m",
        TOW * time
    );
    // The tow starts impulsively: the free end lags the towed top, by less than the distance
    // the top has been towed.
    let def = deformation(b);
    assert!(
        def > 0.0 && def < TOW * time,
        "{what}: deformation {def} m after a tow of {} m",
        TOW * time
    );
}

#[test]
fn elastic_bar2d_is_towed_turbulence_off_and_on() {
    for t in [false, true] {
        let mut w = world("elastic_bar2d", None, Some(t));
        let AnyWorld::D2(w) = &mut w else {
            panic!("elastic_bar2d is 2D")
        };
        assert_eq!(w.turbulence().is_some(), t);
        towed_bar(w, None, &format!("elastic_bar2d, turbulence {t}"));
    }
}

#[test]
fn elastic_bar3d_is_towed() {
    let mut w = world("elastic_bar3d", Some(20000), None);
    let AnyWorld::D3(w) = &mut w else {
        panic!("elastic_bar3d is 3D")
    };
    assert!(w.turbulence().is_some(), "turbulence on by default");
    towed_bar(w, Some(20000), "elastic_bar3d");
}
