//! Wrench noise: how much of a body's force is step-to-step noise rather than flow. The force
//! component along the body's motion (drag) minus its centred running mean over `NOISE_WINDOW`
//! steps, as an RMS over the mean of that component.

/// Steps of the centred running mean that separates the flow's force from the noise.
pub const NOISE_WINDOW: usize = 20;

/// RMS of `c` minus its centred `NOISE_WINDOW`-step running mean (at the steps where the whole
/// window fits), over |mean of c|. NaN with fewer samples than a window.
pub fn noise(c: &[f64]) -> f64 {
    let n = NOISE_WINDOW;
    if c.len() < n {
        return f64::NAN;
    }
    let mean = c.iter().sum::<f64>() / c.len() as f64;
    let half = n / 2;
    let mut sum_sq = 0.0;
    let mut count = 0usize;
    let mut window: f64 = c[..n].iter().sum();
    for k in half..=c.len() - (n - half) {
        if k > half {
            window += c[k + n - half - 1] - c[k - half - 1];
        }
        let d = c[k] - window / n as f64;
        sum_sq += d * d;
        count += 1;
    }
    (sum_sq / count as f64).sqrt() / mean.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_force_has_no_noise_and_alternation_is_all_noise() {
        assert!(noise(&[21.0; 100]) < 1e-12);
        // A slow ramp passes the running mean but for the half step an even window is off
        // centre: 0.005 N on 21 N.
        let ramp: Vec<f64> = (0..200).map(|k| 20.0 + 0.01 * k as f64).collect();
        assert!(
            (noise(&ramp) - 0.005 / 21.0).abs() < 1e-5,
            "{}",
            noise(&ramp)
        );
        // ±2 N every other step on a mean of 20 N: RMS 2 N, noise 0.1.
        let alt: Vec<f64> = (0..200)
            .map(|k| if k % 2 == 0 { 22.0 } else { 18.0 })
            .collect();
        assert!((noise(&alt) - 0.1).abs() < 1e-9, "{}", noise(&alt));
        assert!(noise(&[1.0; 5]).is_nan());
    }
}
