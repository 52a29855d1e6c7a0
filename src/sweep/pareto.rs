//! The Pareto front of (cost, error) points: those no other point beats on both.

/// Indices of the non-dominated points, both coordinates to be minimised. A point is dominated
/// when another is no worse in both and better in one; exact ties all stay on the front.
/// Non-finite points are never on it.
pub fn front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    (0..points.len())
        .filter(|&i| {
            let p = points[i];
            ok(&p)
                && !points
                    .iter()
                    .any(|q| ok(q) && q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_keeps_the_undominated() {
        let p = [
            (1.0, 5.0),
            (2.0, 3.0),
            (3.0, 4.0),
            (4.0, 1.0),
            (2.0, 3.0),
            (f64::NAN, 0.0),
        ];
        assert_eq!(front(&p), vec![0, 1, 3, 4]);
        assert!(front(&[]).is_empty());
    }
}
