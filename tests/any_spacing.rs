//! Any spacing in any tank: a spacing that does not divide a fluid block starts every particle at
//! least r0/2 from the walls, and the water settles; a start that is still unsafe (overlapping
//! blocks, a block too thin for one particle, a block longer than a periodic tank) is a clear
//! error before the first step.

use crate::util::set;
use fluid_node::scene::{build, build_dim, embedded, Scene, SceneError};
use fluid_node::sim::World;

/// The embedded default scene without its arm (and the probe on it) and without turbulence,
/// with `extra` overrides.
fn default_tank(extra: &[(&str, &str)]) -> Result<Scene, SceneError> {
    let mut over = vec![
        set("bodies", "[]"),
        set("probes", "[]"),
        set("turbulence.enabled", "false"),
    ];
    over.extend(extra.iter().map(|(k, v)| set(k, v)));
    Scene::from_yaml(embedded::DEFAULT_SCENE, "config/default.yaml", &over)
}

fn default_tank_world(spacing: f64) -> World<2> {
    let scene = default_tank(&[("fluid.spacing", &spacing.to_string())]).unwrap();
    build_dim::<2>(&scene, "config/default.yaml").unwrap_or_else(|e| panic!("{e}"))
}

fn build_error(extra: &[(&str, &str)]) -> SceneError {
    let scene = default_tank(extra).unwrap();
    match build(&scene, "config/default.yaml") {
        Ok(_) => panic!("built a world from an unsafe start: {extra:?}"),
        Err(e) => e,
    }
}

/// Every particle starts at least r0/2 from every tank face, and the lattice fills the tank's
/// width: the gap to each side wall is under one spacing (the most particles that fit).
fn assert_start_clear_of_the_walls(w: &World<2>) {
    let r0 = w.params.spacing as f64;
    let (lo, hi) = (&w.domain.lo, &w.domain.hi);
    for x in &w.fluid.x {
        for k in 0..2 {
            let gap = (x[k] as f64 - lo[k] as f64).min(hi[k] as f64 - x[k] as f64);
            assert!(
                gap >= 0.5 * r0 - 1e-9,
                "r0 = {r0}: a particle at {x:?} starts {gap} m from a wall"
            );
        }
    }
    let min_x = w.fluid.x.iter().map(|x| x[0]).fold(f32::MAX, f32::min) as f64;
    let max_x = w.fluid.x.iter().map(|x| x[0]).fold(f32::MIN, f32::max) as f64;
    assert!(
        min_x - lo[0] as f64 <= r0 && hi[0] as f64 - max_x <= r0,
        "r0 = {r0}: fluid spans x {min_x}..{max_x}, leaving more than a spacing at a wall"
    );
}

/// One second of settling with the scene's own solver: no guard trip, and at rest at the end.
/// (A deep column at the default scene's η can still stop a solve at `max_iterations` now and
/// then; the count is printed.)
fn settles_for_one_second(spacing: f64) {
    let mut w = default_tank_world(spacing);
    assert_eq!(w.removed_at_spawn, 0, "no particle placed outside the tank");
    assert_start_clear_of_the_walls(&w);
    let (mut steps, mut iterations, mut peak, mut unconverged) = (0usize, 0usize, 0.0f32, 0);
    while w.time() < 1.0 {
        let st = match w.step() {
            Ok(st) => *st,
            Err(e) => panic!("r0 = {spacing}: {e}"),
        };
        if st.hit_max_iterations {
            unconverged += 1;
        }
        steps += 1;
        iterations += st.iterations;
        peak = peak.max(st.max_speed);
    }
    eprintln!(
        "r0 = {spacing}: {} particles, {steps} steps, {:.1} iterations a step, {unconverged} stopped at max_iterations, peak speed {peak} m/s",
        w.fluid.len(),
        iterations as f64 / steps as f64
    );
    // At rest: the last step's fastest particle is slow.
    assert!(
        w.last.max_speed < 0.5,
        "r0 = {spacing}: still moving at {} m/s after 1 s",
        w.last.max_speed
    );
}

#[test]
fn default_tank_settles_at_spacing_0_007() {
    settles_for_one_second(0.007);
}

#[test]
fn default_tank_settles_at_spacing_0_009() {
    settles_for_one_second(0.009);
}

#[test]
fn default_tank_settles_at_spacing_0_011() {
    settles_for_one_second(0.011);
}

#[test]
fn default_tank_settles_at_spacing_0_015() {
    settles_for_one_second(0.015);
}

#[test]
fn overlapping_blocks_are_an_error_naming_the_blocks_and_the_spacing() {
    let e = build_error(&[
        ("fluid.spacing", "0.01"),
        (
            "fluid_blocks",
            "[{min: [0, 0], max: [1.0, 0.3]}, {min: [0.2, 0.25], max: [0.5, 0.4]}]",
        ),
    ]);
    assert_eq!(e.field, "fluid_blocks[1]", "{e}");
    let msg = e.to_string();
    for part in [
        "fluid_blocks[1] ([0.2, 0.25]–[0.5, 0.4])",
        "overlaps fluid_blocks[0] ([0, 0]–[1, 0.3])",
        "fluid.spacing 0.01 m",
        "make the blocks disjoint",
    ] {
        assert!(msg.contains(part), "{part:?} missing in: {msg}");
    }
}

#[test]
fn blocks_that_touch_are_not_an_overlap() {
    let scene = default_tank(&[
        ("fluid.spacing", "0.01"),
        (
            "fluid_blocks",
            "[{min: [0, 0], max: [1.0, 0.2]}, {min: [0, 0.2], max: [1.0, 0.3]}]",
        ),
    ])
    .unwrap();
    let w = build_dim::<2>(&scene, "config/default.yaml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(w.fluid.len(), 100 * 30);
}

#[test]
fn a_block_too_thin_for_one_particle_is_an_error() {
    let e = build_error(&[
        ("fluid.spacing", "0.01"),
        (
            "fluid_blocks",
            "[{min: [0, 0], max: [1.0, 0.3]}, {min: [0, 0.5], max: [1.0, 0.503]}]",
        ),
    ]);
    assert_eq!(e.field, "fluid_blocks[1]", "{e}");
    let msg = e.to_string();
    for part in ["holds no particle", "fluid.spacing 0.01 m", "along z"] {
        assert!(msg.contains(part), "{part:?} missing in: {msg}");
    }
}

#[test]
fn a_block_longer_than_a_periodic_tank_is_an_error() {
    let e = build_error(&[
        ("fluid.spacing", "0.01"),
        ("tank.periodic", "[x]"),
        ("fluid_blocks", "[{min: [0, 0], max: [1.5, 0.3]}]"),
    ]);
    assert_eq!(e.field, "fluid_blocks[0]", "{e}");
    let msg = e.to_string();
    for part in [
        "overlaps itself across the periodic tank",
        "fluid.spacing 0.01 m",
    ] {
        assert!(msg.contains(part), "{part:?} missing in: {msg}");
    }
}

/// The particles of a world, as sorted bit patterns.
fn lattice_bits(x: impl Iterator<Item = [f32; 2]>) -> Vec<[u32; 2]> {
    let mut v: Vec<[u32; 2]> = x.map(|p| p.map(f32::to_bits)).collect();
    v.sort_unstable();
    v
}

/// Starts that keep r0/2 keep their lattice, min + (i + ½)·r0, bit for bit: a spacing that
/// divides the block, and a block reaching behind a wall (whose particles there are removed).
#[test]
fn a_lattice_that_keeps_clear_of_the_walls_is_unchanged() {
    for (block, columns, behind) in [
        ("[{min: [0, 0], max: [1.0, 0.3]}]", 0..100, 0),
        ("[{min: [-0.05, 0], max: [0.5, 0.3]}]", 5..55, 5),
    ] {
        let scene = default_tank(&[("fluid.spacing", "0.01"), ("fluid_blocks", block)]).unwrap();
        let w = build_dim::<2>(&scene, "config/default.yaml").unwrap_or_else(|e| panic!("{e}"));
        let (r0, x0) = (0.01f32, if behind > 0 { -0.05f32 } else { 0.0 });
        let want = lattice_bits(
            columns
                .flat_map(|i| (0..30).map(move |j| (i, j)))
                .map(|(i, j)| [x0 + (i as f32 + 0.5) * r0, (j as f32 + 0.5) * r0]),
        );
        let got = lattice_bits(w.fluid.x.iter().map(|x| [x[0], x[1]]));
        assert_eq!(got, want, "{block}");
        assert_eq!(w.removed_at_spawn, behind * 30, "{block}");
    }
}
