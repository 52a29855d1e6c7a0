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

/// The K sums Σ f(i, item)[k] in f64, in one pass, with `sum`'s fixed chunks and order.
pub fn sums<T: Sync, const K: usize>(
    items: &[T],
    f: impl Fn(usize, &T) -> [f64; K] + Sync,
) -> [f64; K] {
    let parts: Vec<[f64; K]> = items
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let base = c * CHUNK;
            let mut s = [0.0f64; K];
            for (k, it) in chunk.iter().enumerate() {
                for (a, b) in s.iter_mut().zip(f(base + k, it)) {
                    *a += b;
                }
            }
            s
        })
        .collect();
    let mut total = [0.0f64; K];
    for p in &parts {
        for (a, b) in total.iter_mut().zip(p) {
            *a += b;
        }
    }
    total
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
        let pair = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| sums(&v, |_, x| [*x as f64, 1.0]).map(f64::to_bits))
        };
        assert_eq!(pair(1), pair(2));
        assert_eq!(f64::from_bits(pair(2)[0]).to_bits(), run(1));
        assert_eq!(f64::from_bits(pair(3)[1]), v.len() as f64);
    }
}
