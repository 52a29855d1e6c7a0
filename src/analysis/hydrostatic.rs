//! Hydrostatic tank (Adami, Hu & Adams 2012, Sec. 6): after settling, p(d) = ρ0 g d in depth bins,
//! the floor carries the fluid's weight and the walls together carry it exactly.

use crate::sim::World;

/// Mean pressure per depth bin.
#[derive(Clone, Debug)]
pub struct PressureBin {
    /// Mean depth of the bin's particles below the surface, m.
    pub depth: f64,
    pub mean_pressure: f64,
    pub particles: usize,
}

/// Bins of 2 r0 below the surface, which is the top particle layer + r0/2.
/// Returns the bins and the depth H from the surface to the floor.
pub fn pressure_bins<const D: usize>(w: &World<D>) -> (Vec<PressureBin>, f64) {
    let up = D - 1;
    let r0 = w.params.spacing as f64;
    let top = w
        .fluid
        .x
        .iter()
        .map(|x| x[up] as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    let surface = top + 0.5 * r0;
    let floor = w.domain.lo[up] as f64;
    let height = surface - floor;
    let nbins = (height / (2.0 * r0)).ceil() as usize;
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); nbins];
    for (x, p) in w.fluid.x.iter().zip(&w.fluid.pressure) {
        let d = surface - x[up] as f64;
        let b = ((d / (2.0 * r0)) as usize).min(nbins - 1);
        sums[b].0 += d;
        sums[b].1 += *p as f64;
        sums[b].2 += 1;
    }
    let bins = sums
        .into_iter()
        .filter(|s| s.2 > 0)
        .map(|(d, p, n)| PressureBin {
            depth: d / n as f64,
            mean_pressure: p / n as f64,
            particles: n,
        })
        .collect();
    (bins, height)
}

/// Largest |p̄ − ρ0 g d| / (ρ0 g H) over bins with d ≥ 0.1 H.
pub fn pressure_error<const D: usize>(w: &World<D>) -> f64 {
    let (bins, height) = pressure_bins(w);
    let rho_g = w.params.rest_density as f64 * w.params.gravity.norm() as f64;
    bins.iter()
        .filter(|b| b.depth >= 0.1 * height)
        .map(|b| (b.mean_pressure - rho_g * b.depth).abs() / (rho_g * height))
        .fold(0.0, f64::max)
}

/// What the hydrostatic case measures.
#[derive(Clone, Debug, Default)]
pub struct HydrostaticReport {
    /// |⟨F_floor,z⟩ − W| / W, W the fluid's weight; ⟨⟩ over the averaging window.
    pub floor_force_error: f64,
    /// |⟨Σ_walls F_z⟩ − W| / W.
    pub wall_force_error: f64,
    /// Largest bin pressure error, a fraction of ρ0 g H.
    pub pressure_error: f64,
    /// Mean compression averaged over the window.
    pub density_error_avg: f64,
}

/// Accumulates the wall forces of each step of the averaging window.
#[derive(Default)]
pub struct ForceAverager {
    floor: f64,
    all: f64,
    density_error: f64,
    weight_time: f64,
}

impl ForceAverager {
    /// Adds the last step of `w`, weighted by its Δt.
    pub fn add<const D: usize>(&mut self, w: &World<D>) {
        let up = D - 1;
        let dt = w.last.dt as f64;
        let forces = w.wall_group_forces();
        // Group 2·up is the floor (the vertical axis' min face); forces point down on it.
        self.floor += -forces[2 * up][up] * dt;
        self.all += -forces.iter().map(|f| f[up]).sum::<f64>() * dt;
        self.density_error += w.last.density_error_avg as f64 * dt;
        self.weight_time += dt;
    }

    pub fn report<const D: usize>(&self, w: &World<D>) -> HydrostaticReport {
        let weight = w.fluid_mass() * w.params.gravity.norm() as f64;
        let t = self.weight_time.max(1e-30);
        HydrostaticReport {
            floor_force_error: (self.floor / t - weight).abs() / weight,
            wall_force_error: (self.all / t - weight).abs() / weight,
            pressure_error: pressure_error(w),
            density_error_avg: self.density_error / t,
        }
    }
}
