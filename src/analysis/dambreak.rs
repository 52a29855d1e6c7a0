//! Dam break against Martin & Moyce 1952 (n² = 2): surge front Z = x/a against T = t·sqrt(2g/a),
//! residual column height H = η/(2a) against τ = t·sqrt(g/a). The two time scales differ by √2.

use super::reference::{two_columns, MARTIN_MOYCE_FRONT_CSV, MARTIN_MOYCE_HEIGHT_CSV};
use crate::sim::World;

/// A particle counts towards the front or the column only with at least this many fluid
/// neighbours (itself included) within h: isolated spray is not the front.
const MIN_NEIGHBOURS: usize = 4;

/// (t, front x from the back wall, column height at the back wall), m.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub front: f64,
    pub height: f64,
}

/// Front and column height of the current state. The front is the rightmost non-spray particle
/// plus r0/2 (a particle stands for a cell of width r0); the height likewise, among particles
/// within h of the back wall.
pub fn measure<const D: usize>(w: &World<D>) -> Sample {
    let up = D - 1;
    let r0 = w.params.spacing as f64;
    let h = w.params.support as f64;
    let (x0, z0) = (w.domain.lo[0] as f64, w.domain.lo[up] as f64);
    let mut front = 0.0f64;
    let mut height = 0.0f64;
    for (i, x) in w.fluid.x.iter().enumerate() {
        if w.fluid_neighbour_count(i) < MIN_NEIGHBOURS {
            continue;
        }
        let px = x[0] as f64 - x0 + 0.5 * r0;
        front = front.max(px);
        if (x[0] as f64) - x0 < h {
            height = height.max(x[up] as f64 - z0 + 0.5 * r0);
        }
    }
    Sample {
        t: w.time(),
        front,
        height,
    }
}

/// Comparison with the experiment after fitting one delay.
#[derive(Clone, Copy, Debug)]
pub struct DamBreakErrors {
    /// Delay of the simulation, s (one value for both curves).
    pub delay: f64,
    /// Largest relative front error for 1 ≤ T ≤ 3.
    pub front_error: f64,
    /// Largest relative height error for 0.5 ≤ τ ≤ 3.
    pub height_error: f64,
    /// The same with no delay: the height curve on the experiment's own time origin.
    pub height_error_undelayed: f64,
}

fn interp(samples: &[(f64, f64)], t: f64) -> f64 {
    if t <= samples[0].0 {
        return samples[0].1;
    }
    for w in samples.windows(2) {
        if t <= w[1].0 {
            let f = (t - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + f * (w[1].1 - w[0].1);
        }
    }
    samples.last().unwrap().1
}

/// Fits the delay Δt ∈ [0, 0.2·sqrt(a/2g)] (the simulation shifted later, for the gate's opening)
/// that minimises the front error, and applies it to both curves; the height is also compared
/// with no delay (`height_error_undelayed`): the front's lead does not shrink with resolution,
/// so the two curves are compared on different time origins. `samples` must start at t = 0
/// and cover τ = 3.
pub fn compare(samples: &[Sample], a: f64, g: f64, initial_height: f64) -> DamBreakErrors {
    let front_ref: Vec<(f64, f64)> = two_columns(MARTIN_MOYCE_FRONT_CSV)
        .into_iter()
        .filter(|&(t, _)| (1.0..=3.0).contains(&t))
        .collect();
    let height_ref: Vec<(f64, f64)> = two_columns(MARTIN_MOYCE_HEIGHT_CSV)
        .into_iter()
        .filter(|&(t, _)| (0.5..=3.0).contains(&t))
        .collect();
    let t_front = (2.0 * g / a).sqrt();
    let t_height = (g / a).sqrt();
    let z: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, s.front / a)).collect();
    let hh: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.t, s.height / initial_height))
        .collect();
    let max_delay = 0.2 / t_front;
    let front_err = |delay: f64| {
        front_ref
            .iter()
            .map(|&(tt, zz)| (interp(&z, tt / t_front - delay) - zz).abs() / zz)
            .fold(0.0, f64::max)
    };
    let mut best = (0.0, f64::INFINITY);
    for k in 0..=200 {
        let d = max_delay * k as f64 / 200.0;
        let e = front_err(d);
        if e < best.1 {
            best = (d, e);
        }
    }
    let height_err = |delay: f64| {
        height_ref
            .iter()
            .map(|&(tau, hv)| (interp(&hh, tau / t_height - delay) - hv).abs() / hv)
            .fold(0.0, f64::max)
    };
    DamBreakErrors {
        delay: best.0,
        front_error: best.1,
        height_error: height_err(best.0),
        height_error_undelayed: height_err(0.0),
    }
}
