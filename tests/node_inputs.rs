//! Commands from outside on the default scene, without DDS: the rig follows joint and pose
//! targets at the speed limit and the fluid stays well-behaved.

use fluid_node::scene::{build_dim, embedded, Scene};
use fluid_node::sim::world::World;

fn default_world() -> World<2> {
    let dir = env!("CARGO_MANIFEST_DIR");
    let over = vec![("packages.fluid_node".to_string(), format!("'{dir}/urdf'"))];
    let scene = Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over).unwrap();
    build_dim::<2>(&scene, "config/default.yaml").unwrap()
}

/// Steps with the rigs driving; returns the peak fluid speed and the peak speed of a link
/// origin, m/s.
fn step_driven(w: &mut World<2>, until: f64, limit: f64) -> (f64, f64) {
    let (mut peak, mut link): (f64, f64) = (0.0, 0.0);
    while w.time() < until {
        let (t, dt) = (w.time(), w.next_dt() as f64);
        let b = &mut w.bodies;
        for rig in b.rigs.iter_mut() {
            rig.drive(&mut b.list, t, dt, limit);
        }
        let before = w.bodies.rigs[0].link_poses();
        let st = match w.step() {
            Ok(s) => *s,
            Err(e) => panic!("{e}"),
        };
        let after = w.bodies.rigs[0].link_poses();
        for (a, b) in before.iter().zip(&after) {
            link = link.max((b.translation.vector - a.translation.vector).norm() / dt);
        }
        peak = peak.max(st.max_speed as f64);
    }
    (peak, link)
}

#[test]
fn commanded_joints_and_base_move_the_arm_at_the_speed_limit() {
    let mut w = default_world();
    let limit = 0.5;
    step_driven(&mut w, 0.3, limit);
    let t = w.time();
    // A reversal of the scripted swing and a jump of 0.3 rad: followed without a velocity jump.
    w.bodies.rigs[0].command_joint("shoulder", 1.2, t, 0.0);
    w.bodies.rigs[0].command_joint("elbow", -0.3, t, 0.0);
    let base0 = w.bodies.rigs[0].base();
    let target = nalgebra::Isometry3::translation(
        base0.translation.x - 0.05,
        0.0,
        base0.translation.z + 0.01,
    );
    w.bodies.rigs[0].command_base(target, t, 0.0);
    let (peak_fluid, peak_link) = step_driven(&mut w, 1.6, limit);
    let rig = &w.bodies.rigs[0];
    let q = rig.joint_positions();
    eprintln!("after 1.3 s: q {q:?}, base {:?}, peak fluid speed {peak_fluid:.3} m/s, peak link speed {peak_link:.3} m/s", rig.base().translation);
    // The follower settles to 1e-4 of a step in about 1.2 s (sim::rig::FOLLOW_OMEGA).
    assert!((q["shoulder"] - 1.2).abs() < 1e-4 && (q["elbow"] + 0.3).abs() < 1e-4);
    assert!((rig.base().translation.vector - target.translation.vector).norm() < 1e-4);
    assert!(
        peak_link <= limit * (1.0 + 1e-6),
        "link origins at most at the limit: {peak_link}"
    );
    // Fluid pushed by a link at 0.5 m/s: a few times that at most, far from the 34 m/s guard.
    assert!(peak_fluid < 3.0, "peak fluid speed {peak_fluid} m/s");
}
