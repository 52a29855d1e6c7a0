//! Flow past a circular cylinder: drag coefficient and Strouhal number from the body's force
//! history, against the 2D numerical literature (the in-repo copy
//! src/analysis/cylinder_circular_2d_numerical_literature.csv).
//!
//! Cd = 2F_x/(ρU²D·depth) averaged over the measuring window; St = f·D/U with f the peak of the
//! lift's spectrum (Hann window, zero-padded FFT, parabolic interpolation of the peak bin, so that
//! ten cycles resolve f to well under the 10% bin width).

use super::reference::CYLINDER_LITERATURE_CSV;
use rustfft::{num_complex::Complex, FftPlanner};

/// Force on the body at the end of each step, N (x along the stream, z across it).
#[derive(Clone, Debug, Default)]
pub struct ForceHistory {
    pub t: Vec<f64>,
    pub fx: Vec<f64>,
    pub fz: Vec<f64>,
}

/// The free stream and the body, SI.
#[derive(Clone, Copy, Debug)]
pub struct Flow {
    pub density: f64,
    pub velocity: f64,
    pub diameter: f64,
    /// Span the force is for, m (2D: `depth_2d`).
    pub depth: f64,
    /// Kinematic viscosity, m²/s.
    pub nu: f64,
}

impl Flow {
    pub fn reynolds(&self) -> f64 {
        self.velocity * self.diameter / self.nu
    }
    fn coefficient(&self, f: f64) -> f64 {
        2.0 * f / (self.density * self.velocity * self.velocity * self.diameter * self.depth)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CylinderReport {
    /// Mean drag coefficient over the window.
    pub cd: f64,
    /// Half the peak-to-peak of the drag coefficient's oscillation (5th to 95th percentile).
    pub cd_amplitude: f64,
    /// Lift coefficient amplitude, √2 × its RMS.
    pub cl_amplitude: f64,
    /// Strouhal number from the lift's spectrum; None when the window holds no clear peak.
    pub strouhal: Option<f64>,
    /// Shedding cycles in the window, f × its length.
    pub cycles: f64,
    /// The window, s.
    pub window: (f64, f64),
}

/// Cd, Cl and St over the part of `h` at or after `from` (s).
pub fn analyse(h: &ForceHistory, flow: &Flow, from: f64) -> Option<CylinderReport> {
    let k0 = h.t.iter().position(|&t| t >= from)?;
    let (t, fx, fz) = (&h.t[k0..], &h.fx[k0..], &h.fz[k0..]);
    if t.len() < 16 {
        return None;
    }
    let cd_t: Vec<f64> = fx.iter().map(|&f| flow.coefficient(f)).collect();
    let cl_t: Vec<f64> = fz.iter().map(|&f| flow.coefficient(f)).collect();
    let cd = time_mean(t, &cd_t);
    let cl_mean = time_mean(t, &cl_t);
    let cl_rms = {
        let dev: Vec<f64> = cl_t.iter().map(|c| (c - cl_mean).powi(2)).collect();
        time_mean(t, &dev).sqrt()
    };
    let mut sorted = cd_t.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let pct = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
    let span = t[t.len() - 1] - t[0];
    let f = dominant_frequency(t, &cl_t);
    Some(CylinderReport {
        cd,
        cd_amplitude: 0.5 * (pct(0.95) - pct(0.05)),
        cl_amplitude: std::f64::consts::SQRT_2 * cl_rms,
        strouhal: f.map(|f| f * flow.diameter / flow.velocity),
        cycles: f.map_or(0.0, |f| f * span),
        window: (t[0], t[t.len() - 1]),
    })
}

/// Trapezoidal time average (steps may differ in length under a CFL limit).
fn time_mean(t: &[f64], y: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 1..t.len() {
        s += 0.5 * (y[k] + y[k - 1]) * (t[k] - t[k - 1]);
    }
    s / (t[t.len() - 1] - t[0])
}

/// The frequency of the largest spectral peak of y(t), Hz, above the two lowest bins (drift);
/// None when the signal is flat. y is resampled onto a uniform grid (linear interpolation).
pub fn dominant_frequency(t: &[f64], y: &[f64]) -> Option<f64> {
    let n = t.len();
    let span = t[n - 1] - t[0];
    if n < 16 || span <= 0.0 {
        return None;
    }
    let dt = span / (n - 1) as f64;
    let mut uniform = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let tk = t[0] + k as f64 * dt;
        while j + 2 < n && t[j + 1] < tk {
            j += 1;
        }
        let a = ((tk - t[j]) / (t[j + 1] - t[j])).clamp(0.0, 1.0);
        uniform.push(y[j] + a * (y[j + 1] - y[j]));
    }
    let mean = uniform.iter().sum::<f64>() / n as f64;
    let pad = (8 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = uniform
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
            Complex::new((v - mean) * hann, 0.0)
        })
        .collect();
    buf.resize(pad, Complex::new(0.0, 0.0));
    FftPlanner::new().plan_fft_forward(pad).process(&mut buf);
    let mag: Vec<f64> = buf[..pad / 2].iter().map(|c| c.norm()).collect();
    // Skip what lies below two cycles in the window: the mean's leakage and slow drift.
    let lowest = ((2.0 * pad as f64 / n as f64).ceil() as usize).max(1);
    let (k, &peak) = mag
        .iter()
        .enumerate()
        .skip(lowest)
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if peak <= 0.0 || !peak.is_finite() || k + 1 >= mag.len() {
        return None;
    }
    let (a, b, c) = (mag[k - 1], peak, mag[k + 1]);
    let denom = a - 2.0 * b + c;
    let shift = if denom != 0.0 {
        (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some((k as f64 + shift) / (pad as f64 * dt))
}

/// Literature figures at one Reynolds number: the mean over the studies and their range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    pub re: f64,
    pub cd: f64,
    pub cd_range: (f64, f64),
    pub strouhal: f64,
    pub strouhal_range: (f64, f64),
}

/// The reference at the tabulated Reynolds number within 5% of `re` (100 or 200), if any.
pub fn reference(re: f64) -> Option<Reference> {
    let rows: Vec<(f64, f64, f64)> = CYLINDER_LITERATURE_CSV
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').map(str::trim).collect();
            Some((c[1].parse().ok()?, c[2].parse().ok()?, c[5].parse().ok()?))
        })
        .collect();
    let at = rows
        .iter()
        .map(|r| r.0)
        .find(|&r: &f64| (r - re).abs() <= 0.05 * r)?;
    let sel: Vec<_> = rows.iter().filter(|r| r.0 == at).collect();
    let stats = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let v: Vec<f64> = sel.iter().map(|r| f(r)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, (lo, hi))
    };
    let (cd, cd_range) = stats(&|r| r.1);
    let (strouhal, strouhal_range) = stats(&|r| r.2);
    Some(Reference {
        re: at,
        cd,
        cd_range,
        strouhal,
        strouhal_range,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_frequency_of_a_short_noisy_sine_on_uneven_steps() {
        // Ten cycles at 1.7 Hz, steps of 2-3 ms, noise of half the amplitude, a drift and an
        // offset: the peak must land well inside a bin (the bin is 10% wide here).
        let mut t = vec![0.0];
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        while *t.last().unwrap() < 10.0 / 1.7 {
            let dt = 0.002 + 0.001 * (rnd() + 0.5);
            t.push(t.last().unwrap() + dt);
        }
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 3.0 + 0.1 * t + (2.0 * std::f64::consts::PI * 1.7 * t).sin() + rnd())
            .collect();
        let f = dominant_frequency(&t, &y).unwrap();
        assert!((f - 1.7).abs() / 1.7 < 0.01, "f = {f}");
        assert_eq!(dominant_frequency(&t, &vec![2.0; t.len()]), None);
    }

    #[test]
    fn coefficients_and_strouhal_of_a_synthetic_force() {
        // ρ = 1000, U = 1, D = 0.1, depth 1: ½ρU²D = 50 N. Cd = 1.35 ± 0.01 at 2f, Cl = 0.3 at
        // f = 1.65 Hz → St = 0.165.
        let flow = Flow {
            density: 1000.0,
            velocity: 1.0,
            diameter: 0.1,
            depth: 1.0,
            nu: 1e-3,
        };
        assert!((flow.reynolds() - 100.0).abs() < 1e-9);
        let w = 2.0 * std::f64::consts::PI * 1.65;
        let mut h = ForceHistory::default();
        for k in 0..8000 {
            let t = k as f64 * 0.0025;
            h.t.push(t);
            h.fx.push(50.0 * (1.35 + 0.01 * (2.0 * w * t).sin()));
            h.fz.push(50.0 * 0.3 * (w * t).sin());
        }
        let r = analyse(&h, &flow, 5.0).unwrap();
        assert!((r.cd - 1.35).abs() < 1e-3, "{r:?}");
        assert!((r.cd_amplitude - 0.01).abs() < 1e-3, "{r:?}");
        assert!((r.cl_amplitude - 0.3).abs() < 3e-3, "{r:?}");
        assert!((r.strouhal.unwrap() - 0.165).abs() < 0.002, "{r:?}");
        assert!((r.cycles - 1.65 * 15.0).abs() < 0.3, "{r:?}");
        assert_eq!(r.window.0, 5.0);
    }

    #[test]
    fn reference_is_the_mean_of_the_studies() {
        let r = reference(100.0).unwrap();
        assert!((r.cd - 1.356).abs() < 1e-9 && r.cd_range == (1.33, 1.38));
        assert!((r.strouhal - 0.167).abs() < 1e-9);
        let r = reference(198.0).unwrap();
        assert_eq!(r.re, 200.0);
        assert!((r.cd - 1.293).abs() < 1e-9);
        assert!(reference(150.0).is_none());
    }
}
