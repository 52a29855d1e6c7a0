//! Uniform-grid neighbour search: a counting sort of particles into cells of edge ≥ h, rebuilt
//! every step, so that a particle's neighbours lie in its own and the 3^D − 1 adjacent cells.
//! Periodic axes wrap. Particles outside the grid are clamped into its edge cells, which keeps
//! "within h ⇒ adjacent cells" true (clamping never increases a distance in cells).

use super::domain::Domain;
use super::{Real, Vect};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Grid<const D: usize> {
    map: CellMap<D>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

/// Position → cell mapping; small and `Copy` so parallel loops can hold it by value.
#[derive(Clone, Copy, Debug)]
struct CellMap<const D: usize> {
    origin: [Real; D],
    inv_cell: [Real; D],
    dims: [usize; D],
    strides: [usize; D],
    periodic: [bool; D],
}

impl<const D: usize> CellMap<D> {
    #[inline(always)]
    fn coords(&self, x: &Vect<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for k in 0..D {
            let f = ((x[k] - self.origin[k]) * self.inv_cell[k]).floor();
            let n = self.dims[k] as i64;
            let i = if f.is_finite() { f as i64 } else { 0 };
            c[k] = if self.periodic[k] {
                i.rem_euclid(n) as usize
            } else {
                i.clamp(0, n - 1) as usize
            };
        }
        c
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut l = 0;
        for k in 0..D {
            l += c[k] * self.strides[k];
        }
        l
    }

}

/// Why a grid cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    #[error("periodic axis {axis} is {length} m long, shorter than 3 support radii ({min} m)")]
    PeriodTooShort {
        axis: usize,
        length: Real,
        min: Real,
    },
    #[error("the grid would have {0} cells; the tank is too large for its support radius")]
    TooManyCells(usize),
}

impl<const D: usize> Grid<D> {
    /// A grid covering the domain plus `margin` beyond each non-periodic face.
    pub fn new(domain: &Domain<D>, h: Real, margin: Real) -> Result<Self, GridError> {
        let mut origin = [0.0; D];
        let mut inv_cell = [0.0; D];
        let mut dims = [1usize; D];
        for k in 0..D {
            if domain.periodic[k] {
                let l = domain.length(k);
                let n = (l / h).floor() as usize;
                if n < 3 {
                    return Err(GridError::PeriodTooShort {
                        axis: k,
                        length: l,
                        min: 3.0 * h,
                    });
                }
                origin[k] = domain.lo[k];
                inv_cell[k] = n as Real / l;
                dims[k] = n;
            } else {
                let lo = domain.lo[k] - margin;
                let l = domain.hi[k] + margin - lo;
                dims[k] = ((l / h).ceil() as usize).max(1);
                origin[k] = lo;
                inv_cell[k] = 1.0 / h;
            }
        }
        let total: usize = dims.iter().product();
        if total > 1 << 28 {
            return Err(GridError::TooManyCells(total));
        }
        let mut strides = [1usize; D];
        for k in 1..D {
            strides[k] = strides[k - 1] * dims[k - 1];
        }
        Ok(Self {
            map: CellMap {
                origin,
                inv_cell,
                dims,
                strides,
                periodic: domain.periodic,
            },
            cell_start: vec![0; total + 1],
            sorted: Vec::new(),
            cell_of: Vec::new(),
            fill: vec![0; total],
        })
    }

    /// Sorts the particles at `x` into cells (stable: equal cells keep index order, so the
    /// neighbour order, and every sum over it, is the same for any thread count).
    pub fn rebuild(&mut self, x: &[Vect<D>]) {
        let n = x.len();
        self.cell_of.resize(n, 0);
        let map = self.map;
        self.cell_of
            .par_iter_mut()
            .zip(x.par_iter())
            .with_min_len(4096)
            .for_each(|(c, p)| *c = map.linear(&map.coords(p)) as u32);
        self.fill.iter_mut().for_each(|c| *c = 0);
        for &c in &self.cell_of {
            self.fill[c as usize] += 1;
        }
        let mut acc = 0u32;
        for (s, f) in self.cell_start.iter_mut().zip(self.fill.iter_mut()) {
            *s = acc;
            acc += *f;
            *f = *s;
        }
        *self.cell_start.last_mut().unwrap() = acc;
        self.sorted.resize(n, 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Calls `f` with the particle indices of each cell adjacent to (or equal to) x's cell.
    #[inline(always)]
    pub fn for_each_adjacent_cell(&self, x: &Vect<D>, mut f: impl FnMut(&[u32])) {
        let m = &self.map;
        let c = m.coords(x);
        let mut off = [0usize; D]; // each 0..3, meaning −1..+1
        'outer: loop {
            let mut lin = 0usize;
            let mut ok = true;
            for k in 0..D {
                let n = m.dims[k] as isize;
                let mut ck = c[k] as isize + off[k] as isize - 1;
                if ck < 0 || ck >= n {
                    if m.periodic[k] {
                        ck = ck.rem_euclid(n);
                    } else {
                        ok = false;
                        break;
                    }
                }
                lin += ck as usize * m.strides[k];
            }
            if ok {
                let s = self.cell_start[lin] as usize;
                let e = self.cell_start[lin + 1] as usize;
                if e > s {
                    f(&self.sorted[s..e]);
                }
            }
            for k in 0..D {
                off[k] += 1;
                if off[k] < 3 {
                    continue 'outer;
                }
                off[k] = 0;
            }
            break;
        }
    }

    /// A permutation that orders particles along a Morton (Z-order) curve of their cells, so that
    /// neighbours sit close in memory. `perm[new] = old`.
    pub fn morton_permutation(&self, x: &[Vect<D>]) -> Vec<u32> {
        let mut keys: Vec<(u64, u32)> = x
            .par_iter()
            .enumerate()
            .map(|(i, p)| (morton(&self.map.coords(p)), i as u32))
            .collect();
        keys.par_sort_unstable();
        keys.into_iter().map(|(_, i)| i).collect()
    }
}

/// Interleaves the bits of cell coordinates (21 bits per axis).
fn morton<const D: usize>(c: &[usize; D]) -> u64 {
    let mut key = 0u64;
    for bit in 0..21 {
        for (k, &ck) in c.iter().enumerate() {
            key |= (((ck >> bit) & 1) as u64) << (bit * D + k);
        }
    }
    key
}
