//! Measurements on bodies: settled buoyancy against Archimedes, and leaks through a thin plate.

use crate::sim::axes::from_sim;
use crate::sim::bodies::Body;
use crate::sim::World;
use nalgebra::Vector3;

/// Averages a body's fluid wrench over time and compares it with ρ0·g·V.
#[derive(Default)]
pub struct BuoyancyAverager {
    force: Vector3<f64>,
    torque: Vector3<f64>,
    n: usize,
}

pub struct BuoyancyReport {
    /// |F̄_up − ρ0 g V| / (ρ0 g V).
    pub buoyancy_error: f64,
    /// |τ̄| about the centre of buoyancy / (ρ0 g V · body size).
    pub torque_error: f64,
    pub force: Vector3<f64>,
    pub expected: f64,
}

impl BuoyancyAverager {
    /// Adds the current wrench of body `k`, its torque taken about `centre` (world).
    pub fn add<const D: usize>(&mut self, w: &World<D>, k: usize, centre: &Vector3<f64>) {
        let b = &w.bodies.list[k];
        let o = b.pose.translation.vector;
        // τ about c = τ about o − (c − o) × F.
        let t = b.wrench.torque - (centre - o).cross(&b.wrench.force);
        self.force += b.wrench.force;
        self.torque += t;
        self.n += 1;
    }

    pub fn report<const D: usize>(&self, w: &World<D>, k: usize) -> BuoyancyReport {
        let b = &w.bodies.list[k];
        let n = self.n.max(1) as f64;
        let (f, t) = (self.force / n, self.torque / n);
        let g = from_sim::<D>(&w.params.gravity);
        let expected = w.params.rest_density as f64 * g.norm() * b.volume;
        let up = -g.normalize();
        BuoyancyReport {
            buoyancy_error: (f.dot(&up) - expected).abs() / expected,
            torque_error: t.norm() / (expected * body_size(b)),
            force: f,
            expected,
        }
    }
}

/// Largest extent of a body's particles, m.
pub fn body_size(b: &Body) -> f64 {
    let p = b.particle_positions();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for x in &p {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    (hi - lo).max()
}

/// Counts fluid particles whose path over a step, taken in a plate's frame (so that the plate's
/// own motion counts), crosses its mid-plane inside its outline. The plate is the body's bounding
/// box in its link frame: the mid-plane is normal to its thinnest axis through its centre.
pub struct LeakTracker {
    /// Each particle's (by id) position in the plate frame at the last update, while near it.
    last: Vec<Option<Vector3<f64>>>,
    /// Centre of the outline, link frame; the plate's normal axis; half extents of the outline.
    centre: Vector3<f64>,
    normal: usize,
    half: Vector3<f64>,
    pub leaks: usize,
}

impl LeakTracker {
    pub fn new(plate: &Body) -> Self {
        let (lo, hi) = plate.aabb;
        let size = hi - lo;
        Self {
            last: Vec::new(),
            centre: (lo + hi) * 0.5,
            normal: size.imin(),
            half: size * 0.5,
            leaks: 0,
        }
    }

    pub fn update<const D: usize>(&mut self, w: &World<D>, body: usize) {
        let b = &w.bodies.list[body];
        let inv = b.pose.inverse();
        let period_x = if w.domain.periodic[0] {
            w.domain.length(0) as f64
        } else {
            f64::INFINITY
        };
        let n = w
            .fluid
            .id
            .iter()
            .map(|&i| i as usize + 1)
            .max()
            .unwrap_or(0);
        if self.last.len() < n {
            self.last.resize(n, None);
        }
        let k = self.normal;
        // In-plane axes of the outline (in 2D only the one in the x–z plane).
        let axes: Vec<usize> = (0..3).filter(|&a| a != k && (D == 3 || a != 1)).collect();
        for (x, &id) in w.fluid.x.iter().zip(&w.fluid.id) {
            let mut p = from_sim::<D>(x);
            // Nearest periodic image to the plate along x.
            let dx = p.x - b.pose.translation.vector.x;
            if period_x.is_finite() {
                p.x -= period_x * (dx / period_x).round();
            }
            let l = (inv * nalgebra::Point3::from(p)).coords - self.centre;
            let slot = &mut self.last[id as usize];
            if l[k].abs() > 0.25 * period_x.min(1.0) {
                *slot = None;
                continue;
            }
            if let Some(l0) = *slot {
                if l0[k] * l[k] < 0.0 {
                    let t = l0[k] / (l0[k] - l[k]);
                    let q = l0 + (l - l0) * t;
                    if axes.iter().all(|&a| q[a].abs() < self.half[a]) {
                        self.leaks += 1;
                    }
                }
            }
            *slot = Some(l);
        }
    }
}
