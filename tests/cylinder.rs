//! Flow past a circular cylinder: the `cylinder2d` case. The goals (St within 8%, Cd within 15% at
//! D = 20 r0 over ≥ 10 shedding cycles) take about 13 minutes per Reynolds number on 2 cores;
//! `fluid_bench cylinder2d` measures them and VALIDATION.md gives the figures. Here, in the test
//! budget: the drive that holds the periodic stream conserves momentum exactly as it should, and
//! the drag at half the resolution, over the first 3 s, lies within the goal of the 2D literature
//! at Re = 100.

use crate::util::{field, pool, run_case, set};
use fluid_node::cases::{self, RunOptions};
use fluid_node::scene::{build, AnyWorld};

#[test]
fn drive_holds_the_stream_and_gives_back_the_cylinders_drag() {
    // D = 5 r0 (8k particles): momentum bookkeeping does not need resolution.
    let case = cases::find("cylinder2d").expect("case exists");
    let opts = RunOptions {
        overrides: vec![set("fluid.spacing", "0.02"), set("time.dt", "0.005")],
        ..Default::default()
    };
    let scene = case.scene(&opts).unwrap();
    let mut w = build(&scene, "config/cylinder2d.yaml").unwrap();
    let AnyWorld::D2(w) = &mut w else {
        panic!("cylinder2d is 2D")
    };
    let mass = w.fluid_mass();
    let momentum = |w: &fluid_node::sim::World<2>| {
        w.fluid.v.iter().map(|v| v[0] as f64).sum::<f64>() * mass / w.fluid.len() as f64
    };
    let mean_u = |w: &fluid_node::sim::World<2>| momentum(w) / mass;
    let p0 = momentum(w);
    // ∫ (F_drive − F_cylinder) dt, and the drag and drive averaged over the second half.
    let (mut impulse, mut drag, mut drive, mut k) = (0.0, 0.0, 0.0, 0);
    pool(2).install(|| {
        while w.time() < 2.0 {
            let st = *w.step().unwrap_or_else(|e| panic!("guard tripped: {e}"));
            let f_body = w.bodies.list[0].wrench.force.x;
            let f_drive = w.drive_force().expect("the scene has a drive")[0];
            impulse += (f_drive - f_body) * st.dt as f64;
            if w.time() > 1.0 {
                drag += f_body;
                drive += f_drive;
                k += 1;
            }
        }
    });
    let (drag, drive) = (drag / k as f64, drive / k as f64);
    // Newton: the fluid's momentum changes by the drive's impulse less the cylinder's (the pair
    // forces between fluid particles cancel; the cylinder's force is the reaction the fluid
    // feels). f32 state: 0.1% of the drag's impulse.
    let dp = momentum(w) - p0;
    assert!(
        (dp - impulse).abs() < 1e-3 * drag.abs() * w.time(),
        "momentum change {dp} kg·m/s, impulse {impulse} N·s"
    );
    // The drive holds the stream at U = 1 m/s and, once it has, gives back what the drag takes.
    let u = mean_u(w);
    assert!((u - 1.0).abs() < 0.01, "mean velocity {u} m/s");
    assert!(drag > 0.0, "drag {drag} N");
    assert!(
        (drive - drag).abs() < 0.05 * drag,
        "drive {drive} N against drag {drag} N"
    );
}

#[test]
fn drag_at_re_100_with_half_the_resolution_is_within_the_goal() {
    // D = 10 r0 (32k particles), 3 s (30 D/U): the mean drag settles within the first 2 s
    // (measured: Cd 1.36 from 2 s to 16 s at this resolution), so the second half of 3 s
    // gives it. The reference is the mean of the four 2D studies (1.356).
    let opts = RunOptions {
        overrides: vec![
            set("fluid.spacing", "0.01"),
            set("time.dt", "0.003"),
            set("time.duration", "3"),
        ],
        ..Default::default()
    };
    let out = run_case("cylinder2d", opts, 2).unwrap();
    assert!((field(&out, "re") - 100.0).abs() < 1e-6);
    assert!((field(&out, "blockage") - 0.05).abs() < 1e-6);
    assert!((field(&out, "d_over_r0") - 10.0).abs() < 1e-6);
    let (cd, reference) = (field(&out, "cd"), field(&out, "cd_reference"));
    assert!((reference - 1.356).abs() < 1e-9);
    assert!(
        field(&out, "cd_error") <= 0.15,
        "Cd {cd} against {reference} (2D literature, Re = 100)"
    );
}
