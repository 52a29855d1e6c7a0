//! Power-law fit for the scaling chart: ms per step ≈ c·N^k, k by least squares on logs.

/// (k, c) of y = c·x^k fitted to the positive points; None with fewer than two distinct x.
pub fn power_law(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if logs.len() < 2 || sxx <= 1e-12 {
        return None;
    }
    let k = sxy / sxx;
    Some((k, (my - k * mx).exp()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_power_law() {
        let p: Vec<(f64, f64)> = [1e4f64, 3e4, 1e5]
            .iter()
            .map(|&x| (x, 2.0 * x.powf(1.2)))
            .collect();
        let (k, c) = power_law(&p).unwrap();
        assert!((k - 1.2).abs() < 1e-9 && (c - 2.0).abs() < 1e-6);
        assert!(power_law(&[(1.0, 1.0)]).is_none());
    }
}
