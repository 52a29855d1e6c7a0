//! What one step did: its solve, its errors and the wall time of each stage of the pipeline.

use super::Real;

/// What one step did.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepStats {
    pub step: u64,
    /// Time at the end of the step, s.
    pub time: f64,
    pub dt: Real,
    /// Density-solve iterations (PCISPH, DFSPH's density solve; 1 for WCSPH).
    pub iterations: usize,
    /// DFSPH's divergence-solve iterations (0 for the other methods).
    pub divergence_iterations: usize,
    /// PCISPH: mean compression of the last prediction.
    pub predicted_error: Real,
    pub hit_max_iterations: bool,
    /// Mean compression at the start of the step, mean of max(ρ − ρ0, 0)/ρ0.
    pub density_error_avg: Real,
    /// Worst particle's (ρ − ρ0)/ρ0 at the start of the step.
    pub density_error_max: Real,
    pub max_speed: Real,
    /// Fluid particles the backstop moved out of rigid links at the end of the step.
    pub kept_out: usize,
    /// Wall time of the stages, ms.
    pub neighbours_ms: f64,
    pub forces_ms: f64,
    pub pressure_ms: f64,
    pub coupling_ms: f64,
    pub integrate_ms: f64,
    /// Turbulence stages (zero without turbulence), ms.
    pub production_ms: f64,
    pub biot_savart_ms: f64,
    pub evolution_ms: f64,
    pub dissipation_ms: f64,
}
