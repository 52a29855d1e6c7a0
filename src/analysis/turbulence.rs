//! Measurements on the turbulence: where the vorticity is (the wake fraction), how much there is
//! (Σ V|ω|), and the kinetic energy of U and of u^v.

use crate::sim::{reduce, Vect, World};

/// Σ V|ω| over the fluid particles, V = m/ρ (m²·(1/s) per unit depth in 2D, m³/s in 3D).
/// Zero without turbulence.
pub fn total_vorticity<const D: usize>(w: &World<D>) -> f64 {
    let Some(t) = w.turbulence() else {
        return 0.0;
    };
    let m = w.fluid.mass as f64;
    reduce::sum(&w.fluid.density, |i, &rho| {
        m / rho as f64 * t.vorticity_magnitude(i) as f64
    })
}

/// The share of Σ V|ω| carried by vortex and boundary-layer particles behind the body:
/// Σ V|ω| over VPs and BLFPs with (x − c)·ê > 0, divided by Σ V|ω| over all fluid particles.
/// `centre` c is the body's centre, `e` ê the flow direction relative to the body. The
/// difference x − c is taken in the domain's coordinates, not as a nearest periodic image: in a
/// periodic stream a particle crossing the seam loses its vorticity, so everything with ω past
/// the body and before the seam is wake. None when there is no vorticity.
pub fn wake_fraction<const D: usize>(w: &World<D>, centre: &Vect<D>, e: &Vect<D>) -> Option<f64> {
    let t = w.turbulence()?;
    let m = w.fluid.mass as f64;
    let total = total_vorticity(w);
    if total <= 0.0 {
        return None;
    }
    let behind = reduce::sum(&w.fluid.x, |i, x| {
        let k = t.kind(i);
        if (k == 1 || k == 2) && (x - centre).dot(e) > 0.0 {
            m / w.fluid.density[i] as f64 * t.vorticity_magnitude(i) as f64
        } else {
            0.0
        }
    });
    Some(behind / total)
}

/// Kinetic energies ½ Σ m|U|² and ½ Σ m|u^v|², J (2D: J per m of depth).
pub fn kinetic_energies<const D: usize>(w: &World<D>) -> (f64, f64) {
    let m = w.fluid.mass as f64;
    let ku = 0.5 * m * reduce::sum(&w.fluid.v, |_, v| v.norm_squared() as f64);
    let kv = match w.turbulence() {
        Some(t) => {
            0.5 * m
                * reduce::sum(&w.fluid.v, |i, _| {
                    t.fluctuating_velocity(i).norm_squared() as f64
                })
        }
        None => 0.0,
    };
    (ku, kv)
}
