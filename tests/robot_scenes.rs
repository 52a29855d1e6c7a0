//! The default scene as robots use it: turbulence beside the moving arm adds no force the flow
//! does not explain.

use fluid_node::scene::{build_dim, embedded, Scene};
use fluid_node::sim::world::World;

/// RMS of |u^v| over the fluid, averaged over the steps of the default scene's 6 s, measured
/// before the pressure solve saw u^v (u^v then moved particles after the solve).
const UV_RMS_BEFORE: f64 = 0.01186;

/// The default scene as it was when `UV_RMS_BEFORE` was recorded: the blade out of the water
/// (a blade in the water sheds more vorticity: RMS |u^v| 0.0158 m/s).
fn default_world(turbulence: bool) -> World<2> {
    let dir = env!("CARGO_MANIFEST_DIR");
    let over = vec![
        ("packages.fluid_node".to_string(), format!("'{dir}/urdf'")),
        ("turbulence.enabled".to_string(), turbulence.to_string()),
        (
            "bodies.0.links".to_string(),
            "{blade: {fluid: false}}".to_string(),
        ),
    ];
    let scene = Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over).unwrap();
    build_dim::<2>(&scene, "config/default.yaml").unwrap()
}

/// |F| on the forearm each step over the scene's duration, and the mean over steps of the RMS
/// of |u^v| (0 without turbulence).
fn forearm_forces(turbulence: bool) -> (Vec<f64>, f64) {
    let mut w = default_world(turbulence);
    let forearm = w
        .bodies
        .list
        .iter()
        .position(|b| b.name == "forearm")
        .expect("the default scene has a forearm link");
    let (mut forces, mut uv_rms, mut steps) = (Vec::new(), 0.0, 0usize);
    while w.time() < 6.0 - 1e-9 {
        if let Err(e) = w.step() {
            panic!("turbulence {turbulence}: {e}");
        }
        forces.push(w.bodies.list[forearm].wrench.force.norm());
        if let Some(t) = w.turbulence() {
            let uv = t.uv();
            let ms = uv.iter().map(|u| u.norm_squared() as f64).sum::<f64>() / uv.len() as f64;
            uv_rms += ms.sqrt();
        }
        steps += 1;
    }
    (forces, uv_rms / steps as f64)
}

fn p99(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * 0.99).round() as usize]
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn turbulence_adds_no_unexplained_force_on_the_forearm() {
    let (on, uv_rms) = forearm_forces(true);
    let (off, _) = forearm_forces(false);
    let (p_on, p_off, m_on, m_off) = (p99(&on), p99(&off), mean(&on), mean(&off));
    eprintln!(
        "forearm |F|: p99 {p_on:.2} N on, {p_off:.2} N off; mean {m_on:.3} N on, {m_off:.3} N off; RMS |u^v| {uv_rms:.5} m/s"
    );
    assert!(
        p_on <= 1.5 * p_off,
        "99th percentile of |F| with turbulence"
    );
    assert!(
        (m_on - m_off).abs() <= 0.1 * m_off,
        "mean |F| with turbulence within 10%"
    );
    assert!(
        (uv_rms - UV_RMS_BEFORE).abs() <= 0.1 * UV_RMS_BEFORE,
        "the turbulence is as strong as before"
    );
}

/// The product's main job: the embedded default scene for 60 s of simulated time with no guard
/// trip and no solve stopped at `max_iterations`, the blade in the water. It runs as its own step
/// of `.ci/run` (`--ignored`): a minute or more of wall time.
#[test]
#[ignore = "the 60 s main job: its own .ci/run step"]
fn default_scene_runs_sixty_seconds() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let over = vec![
        ("packages.fluid_node".to_string(), format!("'{dir}/urdf'")),
        ("time.duration".to_string(), "60.0".to_string()),
    ];
    let scene = Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over).unwrap();
    let mut w = build_dim::<2>(&scene, "config/default.yaml").unwrap();
    let mut unconverged = Vec::new();
    while w.time() < 60.0 - 1e-9 {
        let st = match w.step() {
            Ok(st) => *st,
            Err(e) => panic!("{e} (solves stopped at max_iterations before: {unconverged:?})"),
        };
        if st.hit_max_iterations {
            unconverged.push(st.step);
        }
    }
    assert!(
        unconverged.is_empty(),
        "solves stopped at max_iterations at steps {unconverged:?}"
    );
}
