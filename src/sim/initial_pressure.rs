//! The pressure fluid starts with: the hydrostatic column, p = p_b + ρ0 |g| d, d the depth below
//! the top of the particle's own column of fluid.
//!
//! Water placed at rest is in hydrostatic equilibrium; started at p = p_b instead, it falls
//! freely while the mean compression stays under η (the solve stops at its minimum
//! iterations), until one step has to stop the whole column (measured in the default tank at
//! spacing 0.007: at step 5 PCISPH needed 162 iterations, and at step 16 the guard tripped).
//! The warm-started solvers start from this pressure, and DFSPH takes part of every step's start
//! from it.

use super::{Real, Vect};
use rayon::prelude::*;

/// Hydrostatic pressure of each particle at `x` (Pa; 2D: N/m), with gravity along the last
/// axis; p_b alone when gravity has another direction or none.
pub fn hydrostatic<const D: usize>(
    x: &[Vect<D>],
    gravity: &Vect<D>,
    rho0: Real,
    spacing: Real,
    background: Real,
) -> Vec<Real> {
    let mut out = Vec::new();
    let columns = &mut Columns::default();
    hydrostatic_into(x, gravity, rho0, spacing, background, columns, &mut out);
    out
}

/// The tops of the fluid's columns, one r0 wide, reused from step to step.
#[derive(Default, Debug)]
pub struct Columns {
    top: Vec<Real>,
}

/// [`hydrostatic`] into `out`, with `columns` as scratch; false (and p_b alone) where gravity is
/// not along the last axis.
pub fn hydrostatic_into<const D: usize>(
    x: &[Vect<D>],
    gravity: &Vect<D>,
    rho0: Real,
    spacing: Real,
    background: Real,
    columns: &mut Columns,
    out: &mut Vec<Real>,
) -> bool {
    out.clear();
    let up = D - 1;
    let g = -gravity[up];
    let along_up = (0..up).all(|k| gravity[k] == 0.0);
    if !(g > 0.0 && along_up) || x.is_empty() {
        out.resize(x.len(), background);
        return false;
    }
    let cell = |p: &Vect<D>, k: usize| (p[k] / spacing).floor() as i64;
    let (mut lo, mut hi) = ([i64::MAX; 2], [i64::MIN; 2]);
    for p in x {
        for k in 0..up {
            let c = cell(p, k);
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
        }
    }
    let nx = if up > 0 {
        (hi[0] - lo[0] + 1) as usize
    } else {
        1
    };
    let ny = if up > 1 {
        (hi[1] - lo[1] + 1) as usize
    } else {
        1
    };
    let column = |p: &Vect<D>| -> usize {
        let i = if up > 0 {
            (cell(p, 0) - lo[0]) as usize
        } else {
            0
        };
        let j = if up > 1 {
            (cell(p, 1) - lo[1]) as usize
        } else {
            0
        };
        i + nx * j
    };
    let top = &mut columns.top;
    top.clear();
    top.resize(nx * ny, Real::NEG_INFINITY);
    for p in x {
        let t = &mut top[column(p)];
        *t = t.max(p[up]);
    }
    let top = &columns.top;
    out.par_extend(x.par_iter().map(|p| {
        let surface = top[column(p)] + 0.5 * spacing;
        background + rho0 * g * (surface - p[up]).max(0.0)
    }));
    true
}
