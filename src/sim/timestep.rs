//! Time-step control (fixed or CFL-limited) and the guard that stops a run that has blown up.

use super::Real;

/// Δt = min(dt_max, λ h / (v_max + c)): c is WCSPH's speed of sound, 0 for PCISPH.
pub fn cfl_dt(dt_max: Real, cfl: Option<Real>, h: Real, v_max: Real, c: Real) -> Real {
    match cfl {
        Some(lambda) if lambda > 0.0 => {
            let s = v_max + c;
            if s > 0.0 {
                dt_max.min(lambda * h / s)
            } else {
                dt_max
            }
        }
        _ => dt_max,
    }
}

/// A run stopped by the guard: non-finite state or runaway speed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("simulation guard tripped at step {step}, t = {time:.6} s, {particles} fluid particles: {reason}")]
pub struct GuardError {
    pub step: u64,
    pub time: f64,
    pub particles: usize,
    pub reason: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cfl_limits_and_caps() {
        assert_eq!(cfl_dt(0.001, None, 0.04, 100.0, 0.0), 0.001);
        assert_eq!(cfl_dt(0.001, Some(0.4), 0.04, 0.0, 0.0), 0.001);
        let dt = cfl_dt(0.01, Some(0.4), 0.04, 4.0, 0.0);
        assert!((dt - 0.004).abs() < 1e-7);
        let dt = cfl_dt(0.01, Some(0.4), 0.04, 4.0, 36.0);
        assert!((dt - 0.0004).abs() < 1e-8);
    }
}
