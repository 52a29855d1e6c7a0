//! Bodies of any thickness at any resolution: the default scene's arm, blade in the water, at
//! spacings that make its links 1 to 3 particles thick (2D) and in the 3D tank of `arm3d`, and a
//! single-layer plate towed at `pose_speed_limit`, with every pressure method but WCSPH: no guard
//! trip, and no fluid particle's path over a step crosses the blade's or plate's mid-plane inside
//! its outline (`LeakTracker`, in the plate's moving frame).

use crate::util::set;
use fluid_node::analysis::bodies::LeakTracker;
use fluid_node::cases;
use fluid_node::scene::{build_dim, embedded, Scene};
use fluid_node::sim::World;

fn urdf_dir() -> String {
    format!("'{}/urdf'", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `w` to `duration`, tracking leaks through body `plate`; panics on a guard trip.
fn run_tracking<const D: usize>(
    w: &mut World<D>,
    plate: usize,
    duration: f64,
    what: &str,
) -> usize {
    let mut leak = LeakTracker::new(&w.bodies.list[plate]);
    leak.update(w, plate);
    let mut peak = 0.0f32;
    while w.time() < duration - 1e-9 {
        match w.step() {
            Ok(st) => peak = peak.max(st.max_speed),
            Err(e) => panic!("{what}: {e}"),
        }
        leak.update(w, plate);
    }
    eprintln!(
        "{what}: {} leaks, peak fluid speed {peak:.2} m/s",
        leak.leaks
    );
    leak.leaks
}

fn blade(w: &[fluid_node::sim::bodies::Body]) -> usize {
    w.iter()
        .position(|b| b.name == "blade")
        .expect("the arm has its blade in the fluid")
}

/// The default scene with the blade in the water at `spacing`, for 2 s.
fn arm_2d(method: &str) {
    // Links 0.03 m thick: 1, 1.5, 2 and 3 r0.
    for spacing in ["0.03", "0.02", "0.015", "0.01"] {
        let over = vec![
            set("packages.fluid_node", &urdf_dir()),
            set("bodies.0.links", "{}"),
            set("fluid.spacing", spacing),
            set("solver.method", method),
        ];
        let scene =
            Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over).unwrap();
        let mut w = build_dim::<2>(&scene, "config/default.yaml").unwrap();
        let k = blade(&w.bodies.list);
        let what = format!("2D arm, {method}, spacing {spacing}");
        assert_eq!(
            run_tracking(&mut w, k, 2.0, &what),
            0,
            "{what}: fluid crossed the blade"
        );
    }
}

#[test]
fn arm_2d_at_one_to_three_particles_thick_pcisph() {
    arm_2d("pcisph");
}

#[test]
fn arm_2d_at_one_to_three_particles_thick_dfsph() {
    arm_2d("dfsph");
}

/// `arm3d` at spacings 0.02 and 0.015, the shoulder starting at its peak speed, for 0.25 s.
fn arm_3d(method: &str) {
    for spacing in ["0.02", "0.015"] {
        let over = vec![
            set("packages.fluid_node", &urdf_dir()),
            set("fluid.spacing", spacing),
            set("solver.method", method),
            set("bodies.0.joint_motion.shoulder.phase", "0.0"),
        ];
        let text = cases::find("arm3d").unwrap().scene;
        let scene = Scene::from_yaml(text, "config/arm3d.yaml", &over).unwrap();
        let mut w = build_dim::<3>(&scene, "config/arm3d.yaml").unwrap();
        let k = blade(&w.bodies.list);
        let what = format!("arm3d, {method}, spacing {spacing}");
        assert_eq!(
            run_tracking(&mut w, k, 0.25, &what),
            0,
            "{what}: fluid crossed the blade"
        );
    }
}

#[test]
fn arm3d_from_peak_shoulder_speed_pcisph() {
    arm_3d("pcisph");
}

#[test]
fn arm3d_from_peak_shoulder_speed_dfsph() {
    arm_3d("dfsph");
}

/// `towed_body3d`'s plate, one spacing thick and so a single layer, towed face-on at 2 m/s
/// (`pose_speed_limit`): in 2D (its y = 0 section, 1 s) and in 3D (0.5 s).
fn towed_plate(method: &str) {
    let text = cases::find("towed_body3d").unwrap().scene;
    let base = vec![
        set("packages.fluid_node", &urdf_dir()),
        set("solver.method", method),
    ];
    let mut over2 = base.clone();
    over2.extend([set("dim", "2"), set("bodies.0.pose.xyz", "[0.1, 0, 0.12]")]);
    let scene = Scene::from_yaml(text, "config/towed_body3d.yaml", &over2).unwrap();
    let mut w = build_dim::<2>(&scene, "config/towed_body3d.yaml").unwrap();
    let what = format!("towed plate 2D, {method}");
    assert_eq!(
        run_tracking(&mut w, 0, 1.0, &what),
        0,
        "{what}: fluid crossed the plate"
    );

    let scene = Scene::from_yaml(text, "config/towed_body3d.yaml", &base).unwrap();
    let mut w = build_dim::<3>(&scene, "config/towed_body3d.yaml").unwrap();
    let what = format!("towed plate 3D, {method}");
    assert_eq!(
        run_tracking(&mut w, 0, 0.5, &what),
        0,
        "{what}: fluid crossed the plate"
    );
}

#[test]
fn single_layer_plate_towed_at_the_speed_limit_pcisph() {
    towed_plate("pcisph");
}

#[test]
fn single_layer_plate_towed_at_the_speed_limit_dfsph() {
    towed_plate("dfsph");
}
