//! The pressure fluid starts with: the hydrostatic column, p = p_b + ρ0 |g| d, d the depth below
//! the top of the particle's own column of fluid.
//!
//! Water placed at rest is in hydrostatic equilibrium; started at p = p_b instead, it falls
//! freely while the mean compression stays under η (the solve stops at its minimum
//! iterations), until one step has to stop the whole column (measured in the default tank at
//! spacing 0.007: at step 5 PCISPH needed 162 iterations, and at step 16 the guard tripped).
//! The warm-started solvers start from this pressure.

use super::{Real, Vect};
use std::collections::HashMap;

/// Hydrostatic pressure of each particle at `x` (Pa; 2D: N/m), with gravity along the last
/// axis; p_b alone when gravity has another direction or none.
pub fn hydrostatic<const D: usize>(
    x: &[Vect<D>],
    gravity: &Vect<D>,
    rho0: Real,
    spacing: Real,
    background: Real,
) -> Vec<Real> {
    let up = D - 1;
    let g = -gravity[up];
    let along_up = (0..up).all(|k| gravity[k] == 0.0);
    if !(g > 0.0 && along_up) {
        return vec![background; x.len()];
    }
    let column = |p: &Vect<D>| -> [i64; 2] {
        std::array::from_fn(|k| {
            if k < up {
                (p[k] / spacing).floor() as i64
            } else {
                0
            }
        })
    };
    let mut top: HashMap<[i64; 2], Real> = HashMap::new();
    for p in x {
        let t = top.entry(column(p)).or_insert(Real::NEG_INFINITY);
        *t = t.max(p[up]);
    }
    x.iter()
        .map(|p| {
            let surface = top[&column(p)] + 0.5 * spacing;
            background + rho0 * g * (surface - p[up]).max(0.0)
        })
        .collect()
}
