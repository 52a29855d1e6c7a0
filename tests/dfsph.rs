//! DFSPH (`solver.method: dfsph`) against the same references and tolerances as PCISPH:
//! hydrostatics, the dam break's surge front, thread independence.

use crate::fluid_core::assert_hydrostatic_with;
use crate::util::{field, pool, run_case, set};
use fluid_node::cases::{self, RunOptions};
use fluid_node::scene::build;
use fluid_node::sim::pressure::Method;
use fluid_node::with_world;

fn dfsph() -> RunOptions {
    RunOptions {
        method: Some(Method::Dfsph),
        ..Default::default()
    }
}

#[test]
fn dfsph_hydrostatic_tank_2d() {
    assert_hydrostatic_with("hydrostatic2d", dfsph());
}

#[test]
fn dfsph_hydrostatic_tank_3d() {
    assert_hydrostatic_with("hydrostatic3d", dfsph());
}

#[test]
fn dfsph_dam_break_2d_surge_front_within_ten_percent() {
    let out = run_case("dambreak2d", dfsph(), 2).unwrap();
    eprintln!("dambreak2d dfsph: {out:?}");
    assert_eq!(out["method"], "dfsph");
    assert!(field(&out, "front_error") <= 0.10, "surge front within 10%");
    assert!(
        field(&out, "density_error_avg") <= 0.001,
        "mean compression within η"
    );
    assert_eq!(
        field(&out, "max_iteration_steps"),
        0.0,
        "every solve converged"
    );
    assert!(
        out.contains_key("divergence_iterations"),
        "dfsph reports its divergence iterations"
    );
}

#[test]
fn dfsph_results_are_bit_identical_for_one_and_two_threads() {
    let case = cases::find("dambreak2d").unwrap();
    let scene = case
        .scene(&RunOptions {
            method: Some(Method::Dfsph),
            overrides: vec![set("fluid.spacing", "0.0073"), set("tank.forces", "true")],
            ..Default::default()
        })
        .unwrap();
    assert_eq!(scene.solver.method, Method::Dfsph);
    let run = |threads: usize| {
        pool(threads).install(|| {
            let mut w = build(&scene, "dambreak2d").unwrap();
            with_world!(&mut w, w => {
                let mut stats = Vec::new();
                for _ in 0..120 {
                    let st = *w.step().unwrap();
                    stats.push((st.density_error_avg.to_bits(), st.iterations, st.divergence_iterations));
                }
                let mut ids: Vec<usize> = (0..w.fluid.len()).collect();
                ids.sort_by_key(|&i| w.fluid.id[i]);
                let pos: Vec<u32> = ids
                    .iter()
                    .flat_map(|&i| w.fluid.x[i].iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                    .collect();
                let forces: Vec<u64> = w
                    .wall_group_forces()
                    .iter()
                    .flat_map(|f| f.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                    .collect();
                (pos, stats, forces)
            })
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.0 == b.0, "positions differ between 1 and 2 threads");
    assert_eq!(a.1, b.1, "density errors or iterations differ");
    assert_eq!(a.2, b.2, "wall forces differ");
}
