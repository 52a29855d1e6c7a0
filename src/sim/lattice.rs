//! The points of a D-dimensional integer box, visited in one fixed order: axis 0 fastest, then
//! axis 1, and so on (an odometer). Lattice sums, sampled blocks and grid cell neighbourhoods all
//! walk their boxes in this order, so their sums and particle orders are reproducible.

/// Every index `i` with `lo[k] <= i[k] < end[k]` on each axis, axis 0 fastest. Empty when any
/// axis is.
pub fn indices<const D: usize>(lo: [isize; D], end: [isize; D]) -> Indices<D> {
    let empty = (0..D).any(|k| lo[k] >= end[k]);
    Indices {
        lo,
        end,
        next: (!empty).then_some(lo),
    }
}

/// The iterator of [`indices`].
#[derive(Clone, Debug)]
pub struct Indices<const D: usize> {
    lo: [isize; D],
    end: [isize; D],
    next: Option<[isize; D]>,
}

impl<const D: usize> Iterator for Indices<D> {
    type Item = [isize; D];

    #[inline]
    fn next(&mut self) -> Option<[isize; D]> {
        let current = self.next?;
        let mut n = current;
        self.next = None;
        for k in 0..D {
            n[k] += 1;
            if n[k] < self.end[k] {
                self.next = Some(n);
                break;
            }
            n[k] = self.lo[k];
        }
        Some(current)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_0_runs_fastest() {
        let v: Vec<[isize; 2]> = indices([0, -1], [2, 1]).collect();
        assert_eq!(v, vec![[0, -1], [1, -1], [0, 0], [1, 0]]);
    }

    #[test]
    fn an_empty_axis_gives_nothing() {
        assert_eq!(indices([0, 0, 0], [2, 0, 2]).count(), 0);
        assert_eq!(indices([0, 0, 0], [2, 3, 4]).count(), 24);
    }
}
