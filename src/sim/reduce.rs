//! Deterministic reductions. Each fixed-size chunk is summed sequentially, then the chunk sums are
//! combined in index order, so a result is bit-identical for any thread count and any schedule
//! (rayon's own float `sum` combines in whatever order work was split, which is not).

use rayon::prelude::*;

/// Elements per chunk. Fixed: results depend on it, never on the thread count.
pub const CHUNK: usize = 2048;

/// Σ f(i, item) in f64.
pub fn sum<T: Sync>(items: &[T], f: impl Fn(usize, &T) -> f64 + Sync) -> f64 {
    let parts: Vec<f64> = items
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let base = c * CHUNK;
            let mut s = 0.0f64;
            for (k, it) in chunk.iter().enumerate() {
                s += f(base + k, it);
            }
            s
        })
        .collect();
    parts.iter().sum()
}

/// max f(i, item) (order-independent, so any schedule gives the same value).
pub fn max<T: Sync>(items: &[T], f: impl Fn(usize, &T) -> f64 + Sync) -> f64 {
    items
        .par_iter()
        .enumerate()
        .map(|(i, it)| f(i, it))
        .reduce(|| f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_are_identical_across_pools() {
        let v: Vec<f32> = (0..100_003)
            .map(|i| ((i as f32) * 0.37).sin() * 1e3)
            .collect();
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| sum(&v, |_, x| *x as f64).to_bits())
        };
        assert_eq!(run(1), run(2));
        assert_eq!(run(1), run(3));
    }
}
