//! Particle shifting (`fluid.shifting`): it evens out a disordered fluid, the pressure solve
//! corrects the compression the shifts make (the settled tank stays within η), and a bad
//! coefficient is an error naming the key.

use crate::fluid_core::assert_hydrostatic_with;
use crate::util::{pool, set};
use fluid_node::cases::RunOptions;
use fluid_node::scene::{build, AnyWorld, Scene};
use fluid_node::sim::World;

/// A periodic box 0.2 m across at r0 = 4 mm (2500 particles), at rest, no gravity, PCISPH at
/// η = 0.1% with the scene's `extra` fluid keys.
fn box_scene(extra: &str) -> Scene {
    let text = format!(
        "dim: 2\nfluid: {{spacing: 0.004, viscosity: 0.001{extra}}}\n\
         solver: {{method: pcisph, eta: 0.001, min_iterations: 2}}\n\
         time: {{dt: 0.002, duration: 1}}\ngravity: [0, 0]\n\
         tank: {{min: [0, 0], max: [0.2, 0.2], periodic: [x, z]}}\n\
         fluid_blocks: [{{min: [0, 0], max: [0.2, 0.2]}}]\n"
    );
    Scene::from_yaml(&text, "shifting_box.yaml", &[]).expect("scene")
}

/// The RMS pressure, Pa, after `steps` steps from the lattice with every particle moved by up
/// to 0.15 r0 in a fixed pseudo-random direction (at rest with no gravity and no background
/// pressure the exact pressure is 0: what is left holds the disorder), and the largest mean
/// compression any step reached after the first five (which take out the start's disorder).
fn disorder_after(extra: &str, steps: usize) -> (f64, f64) {
    let mut world = build(&box_scene(extra), "shifting_box.yaml").expect("world");
    let AnyWorld::D2(w) = &mut world else {
        panic!("2D")
    };
    let r0 = w.params.spacing;
    for (i, x) in w.fluid.x.iter_mut().enumerate() {
        // A fixed hash of the index: the same disorder in both runs.
        let a = ((i as f64 * 12.9898).sin() * 43758.5453).fract() * std::f64::consts::TAU;
        let m = ((i as f64 * 78.233).sin() * 12543.127).fract().abs() * 0.15;
        x[0] += (a.cos() * m) as f32 * r0;
        x[1] += (a.sin() * m) as f32 * r0;
    }
    let mut worst = 0.0f64;
    pool(2).install(|| {
        for k in 0..steps {
            let st = w.step().expect("no guard trip");
            if k > 5 {
                worst = worst.max(st.density_error_avg as f64);
            }
        }
    });
    (rms_pressure(w), worst)
}

fn rms_pressure(w: &World<2>) -> f64 {
    let p = &w.fluid.pressure;
    let s: f64 = p.iter().map(|&q| (q as f64).powi(2)).sum();
    (s / p.len() as f64).sqrt()
}

#[test]
fn shifting_evens_out_a_disordered_fluid_and_the_solve_absorbs_it() {
    let (off, worst_off) = disorder_after("", 100);
    let (on, worst_on) = disorder_after(", shifting: 0.02", 100);
    eprintln!(
        "RMS pressure after 100 steps: {off:.2} Pa without shifting, {on:.2} Pa with C = 0.02; \
         worst mean compression {worst_off:.2e} / {worst_on:.2e}"
    );
    assert!(
        on < 0.1 * off,
        "RMS pressure {on:.2} Pa with shifting against {off:.2} Pa without"
    );
    // The shifts enter the solve's prediction: the compression they make is corrected in the
    // step that makes it, so no step ends more compressed than the same fluid's without them.
    assert!(
        worst_on <= worst_off,
        "mean compression {worst_on:.2e} with shifting against {worst_off:.2e} without"
    );
}

/// The settled 2D tank with shifting: mean compression within η, pressure bins and floor force
/// as without it. Shifted after the update instead of inside the solve's prediction, this tank
/// ended above η.
#[test]
fn hydrostatic_tank_2d_with_shifting() {
    let opts = RunOptions {
        overrides: vec![set("fluid.shifting", "0.02")],
        ..Default::default()
    };
    assert_hydrostatic_with("hydrostatic2d", opts);
}

#[test]
fn a_bad_shifting_coefficient_names_the_key() {
    for bad in ["-0.1", "0.03", ".nan"] {
        let text = format!(
            "dim: 2\nfluid: {{spacing: 0.004, shifting: {bad}}}\ngravity: [0, 0]\n\
             time: {{dt: 0.002, duration: 1}}\n\
             tank: {{min: [0, 0], max: [0.2, 0.2]}}\n\
             fluid_blocks: [{{min: [0, 0], max: [0.1, 0.1]}}]\n"
        );
        let e = Scene::from_yaml(&text, "bad.yaml", &[]).expect_err(bad);
        assert!(e.to_string().contains("fluid.shifting"), "{bad}: {e}");
    }
}
