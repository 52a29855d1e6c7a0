//! Flow drive: holds a periodic stream at a set mean velocity and, optionally, wipes a body's
//! wake before it comes round again.
//!
//! A body in a stream that is periodic along the flow takes momentum out of the fluid (its drag).
//! The drive gives it back as a uniform acceleration of every fluid particle, the periodic
//! channel's equivalent of a pressure gradient: a_g = (F_solid − F_zone)/M + (U − ū)/τ, with
//! F_solid the force the fluid put on the solids in the last step, ū the fluid's mean velocity and
//! τ the time constant that corrects what the explicit feedback misses. A uniform acceleration
//! has no divergence, so it asks nothing of the pressure solver; a forcing that varies in space
//! does, and PCISPH, a local iteration, builds the domain-long pressure gradient it needs only
//! slowly (measured: 38 iterations and a blow-up at Δt 2.5 ms when a 3 D relaxation zone
//! accelerated the whole stream).
//!
//! The optional damping zone, a slab across the channel, relaxes velocities towards the mean,
//! a_i += w(x_i)(ū − u_i)/τ_z, so the wake's deficit and cross flow are gone before the stream
//! re-enters upstream of the body (the relaxation or "sponge" zones of cylinder and wave flumes).
//! w rises as sin²(π s) across the zone along each axis on which it is narrower than the domain
//! (s ∈ [0, 1] the fraction across it), so the forcing fades in and out. Both act as
//! accelerations before the pressure solve, so PCISPH keeps the forced fluid incompressible.

use super::{reduce, Real, Vect};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct FlowDrive<const D: usize> {
    /// Target mean velocity U, m/s.
    pub velocity: Vect<D>,
    /// Time constant of the mean-velocity correction τ, s.
    pub time_constant: Real,
    pub zone: Option<DampingZone<D>>,
}

#[derive(Clone, Debug)]
pub struct DampingZone<const D: usize> {
    /// The zone, m (fluid positions are wrapped into the domain before they are tested).
    pub lo: Vect<D>,
    pub hi: Vect<D>,
    /// Relaxation time τ_z at the zone's centre, s.
    pub time_constant: Real,
    /// Axes along which the weight varies (the zone is narrower than the domain there).
    pub profiled: [bool; D],
}

impl<const D: usize> DampingZone<D> {
    /// The zone's weight at x: 0 outside, sin²(π s) per profiled axis inside.
    pub fn weight(&self, x: &Vect<D>) -> Real {
        let mut w = 1.0;
        for k in 0..D {
            if x[k] < self.lo[k] || x[k] > self.hi[k] {
                return 0.0;
            }
            if self.profiled[k] {
                let s = (x[k] - self.lo[k]) / (self.hi[k] - self.lo[k]);
                let sn = (std::f32::consts::PI * s).sin();
                w *= sn * sn;
            }
        }
        w
    }
}

impl<const D: usize> FlowDrive<D> {
    /// Adds the drive to the accelerations and returns the force it applies to the fluid, N
    /// (2D: per unit depth). `solid_force`: the fluid's force on the solids in the last step.
    pub fn apply(
        &self,
        x: &[Vect<D>],
        v: &[Vect<D>],
        mass: Real,
        solid_force: &Vect<D>,
        accel: &mut [Vect<D>],
    ) -> [f64; D] {
        let n = x.len().max(1) as f64;
        let total_mass = mass as f64 * n;
        let mean = Vect::<D>::from_fn(|k, _| (reduce::sum(v, |_, vi| vi[k] as f64) / n) as Real);
        let zone_force: [f64; D] = match &self.zone {
            None => [0.0; D],
            Some(z) => {
                let rate = mass / z.time_constant;
                std::array::from_fn(|k| {
                    reduce::sum(x, |i, xi| {
                        let w = z.weight(xi);
                        if w > 0.0 {
                            ((mean[k] - v[i][k]) * w * rate) as f64
                        } else {
                            0.0
                        }
                    })
                })
            }
        };
        let uniform = Vect::<D>::from_fn(|k, _| {
            ((solid_force[k] as f64 - zone_force[k]) / total_mass) as Real
                + (self.velocity[k] - mean[k]) / self.time_constant
        });
        match &self.zone {
            None => accel.par_iter_mut().for_each(|a| *a += uniform),
            Some(z) => {
                let rate = 1.0 / z.time_constant;
                accel
                    .par_iter_mut()
                    .enumerate()
                    .with_min_len(1024)
                    .for_each(|(i, a)| {
                        *a += uniform;
                        let w = z.weight(&x[i]);
                        if w > 0.0 {
                            *a += (mean - v[i]) * (w * rate);
                        }
                    });
            }
        }
        std::array::from_fn(|k| uniform[k] as f64 * total_mass + zone_force[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive() -> FlowDrive<2> {
        FlowDrive {
            velocity: Vect::<2>::new(1.0, 0.0),
            time_constant: 0.5,
            zone: Some(DampingZone {
                lo: Vect::<2>::new(0.0, 0.0),
                hi: Vect::<2>::new(1.0, 2.0),
                time_constant: 0.25,
                profiled: [true, false],
            }),
        }
    }

    #[test]
    fn zone_weight_fades_in_and_out_along_profiled_axes_only() {
        let z = drive().zone.unwrap();
        assert_eq!(z.weight(&Vect::<2>::new(-0.1, 1.0)), 0.0);
        assert_eq!(z.weight(&Vect::<2>::new(0.5, 2.5)), 0.0);
        assert!(z.weight(&Vect::<2>::new(0.0, 1.0)).abs() < 1e-6);
        assert!((z.weight(&Vect::<2>::new(0.5, 0.1)) - 1.0).abs() < 1e-6);
        assert!((z.weight(&Vect::<2>::new(0.5, 1.9)) - 1.0).abs() < 1e-6);
        assert!((z.weight(&Vect::<2>::new(0.25, 1.0)) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn gives_back_the_solids_force_corrects_the_mean_and_damps_the_zone_towards_it() {
        let d = drive();
        // Mean velocity (0.5, 0.1): 0.5 short of U along x.
        let x = vec![Vect::<2>::new(0.5, 1.0), Vect::<2>::new(3.0, 1.0)];
        let v = vec![Vect::<2>::new(0.2, 0.4), Vect::<2>::new(0.8, -0.2)];
        let mut a = vec![Vect::<2>::zeros(); 2];
        let solid = Vect::<2>::new(4.0, 0.0);
        let f = d.apply(&x, &v, 2.0, &solid, &mut a);
        // Zone (particle 0 at its centre): (ū − u)/τ_z = (1.2, −1.2), force m·that = (2.4, −2.4).
        // Uniform: (F_solid − F_zone)/M + (U − ū)/τ = ((4 − 2.4)/4 + 1, (2.4/4) − 0.2).
        let uniform = Vect::<2>::new(0.4 + 1.0, 0.6 - 0.2);
        assert!((a[1] - uniform).norm() < 1e-5, "{:?}", a[1]);
        assert!((a[0] - uniform - Vect::<2>::new(1.2, -1.2)).norm() < 1e-5);
        // The total force: M·uniform + F_zone = F_solid + M(U − ū)/τ.
        assert!((f[0] - (4.0 + 4.0 * 1.0)).abs() < 1e-4 && (f[1] - 4.0 * -0.2).abs() < 1e-4);
    }
}
