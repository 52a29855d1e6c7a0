//! Uniform-grid neighbour search: a counting sort of particles into cells, rebuilt every step.
//! Cells are h/3 long along x and h along the other axes, so a particle's neighbours lie within
//! three cells of its own along x and one along the others. Cells along x are contiguous in the
//! sorted order, so a cell's neighbourhood is 3^(D−1) rows, each one slice of 2⅓ h: fewer
//! candidates than cubic cells of edge h (3h rows) for the same number of slices (measured: cubes
//! of h/2, with five times the slices, were slower). The rows are gathered once per cell into
//! contiguous arrays that every query in the cell scans (`gather_neighbourhood`). Periodic axes
//! wrap. Particles outside the grid are clamped into its edge cells, which keeps "within h ⇒
//! adjacent cells" true (clamping never increases a distance in cells).

use super::domain::Domain;
use super::lattice;
use super::{Real, Vect};
use rayon::prelude::*;

/// Cells per support radius along x, and along the other axes.
const REACH_X: usize = 3;
const REACH: usize = 1;

#[derive(Clone, Debug)]
pub struct Grid<const D: usize> {
    map: CellMap<D>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    /// Positions in sorted order, so a cell's candidates stream from one contiguous slice; also
    /// one array per axis, for distance checks the compiler can vectorise.
    sorted_x: Vec<Vect<D>>,
    sorted_axis: [Vec<Real>; D],
    cell_of: Vec<u32>,
    fill: Vec<u32>,
    /// Per cell: whether any particle lies within reach of it (see `mark_reach`); empty when not
    /// marked, and then every cell may have neighbours.
    reach: Vec<bool>,
}

/// The candidates of one cell's neighbourhood, gathered into contiguous arrays (see
/// `Grid::gather_neighbourhood`).
#[derive(Clone, Debug)]
pub struct CandidateBuffer<const D: usize> {
    pub idx: Vec<u32>,
    pub axis: [Vec<Real>; D],
}

impl<const D: usize> Default for CandidateBuffer<D> {
    fn default() -> Self {
        Self {
            idx: Vec::new(),
            axis: std::array::from_fn(|_| Vec::new()),
        }
    }
}

impl<const D: usize> CandidateBuffer<D> {
    fn clear(&mut self) {
        self.idx.clear();
        self.axis.iter_mut().for_each(Vec::clear);
    }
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
            let reach = if k == 0 { REACH_X } else { REACH };
            // 0.1% longer than h/reach: positions are binned in f32, and a pair at r = h − ulp
            // must not land reach + 1 cells apart (measured: at h/3, exact cells split a lattice
            // pair at r = 0.1 − 4e-8 across four cells).
            let cell = 1.001 * h / reach as Real;
            if domain.periodic[k] {
                let l = domain.length(k);
                // Fewer than 2·reach + 1 cells would visit one twice, so a period of at least
                // 3h (with f32 slack) gets at least that many; with exactly that many a query
                // visits the whole period, so their being shorter than `cell` loses nothing.
                if l < 3.0 * h * (1.0 - 1e-5) {
                    return Err(GridError::PeriodTooShort {
                        axis: k,
                        length: l,
                        min: 3.0 * h,
                    });
                }
                let n = ((l / cell).floor() as usize).max(2 * reach + 1);
                origin[k] = domain.lo[k];
                inv_cell[k] = n as Real / l;
                dims[k] = n;
            } else {
                let lo = domain.lo[k] - margin;
                let l = domain.hi[k] + margin - lo;
                dims[k] = ((l / cell).ceil() as usize).max(1);
                origin[k] = lo;
                inv_cell[k] = 1.0 / cell;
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
            sorted_x: Vec::new(),
            sorted_axis: std::array::from_fn(|_| Vec::new()),
            cell_of: Vec::new(),
            fill: vec![0; total],
            reach: Vec::new(),
        })
    }

    /// Sorts the particles at `x` into cells (stable: equal cells keep index order, so the
    /// neighbour order, and every sum over it, is the same for any thread count).
    pub fn rebuild(&mut self, x: &[Vect<D>]) {
        self.reach.clear();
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
        self.sorted_x.resize(n, Vect::zeros());
        let sorted = &self.sorted;
        self.sorted_x
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, p)| *p = x[sorted[k] as usize]);
        for (k, axis) in self.sorted_axis.iter_mut().enumerate() {
            axis.resize(n, 0.0);
            let sx = &self.sorted_x;
            axis.par_iter_mut()
                .enumerate()
                .with_min_len(4096)
                .for_each(|(m, c)| *c = sx[m][k]);
        }
    }

    /// Marks the cells whose neighbourhood holds particles, so that queries elsewhere return at
    /// once: the tank's walls reach a thin shell of the fluid, and most fluid particles have no
    /// wall neighbour (measured on the 24k dam break: 1.5 ms per step for the fluid–wall lists,
    /// nearly all of it spent scanning empty rows). Costs a pass over every occupied cell's
    /// neighbourhood, so it pays for a grid built once (fixed walls), not for one rebuilt each step;
    /// `rebuild` clears it.
    pub fn mark_reach(&mut self) {
        let m = self.map;
        let total = self.fill.len();
        let mut reach = vec![false; total];
        let mut c = [0usize; D];
        for cell in 0..total {
            if self.cell_start[cell + 1] == self.cell_start[cell] {
                continue;
            }
            let mut rem = cell;
            for k in (0..D).rev() {
                c[k] = rem / m.strides[k];
                rem %= m.strides[k];
            }
            // Every cell within REACH_X along x and REACH along the others, wrapped or clipped.
            let r: [isize; D] =
                std::array::from_fn(|k| if k == 0 { REACH_X } else { REACH } as isize);
            for off in lattice::indices(r.map(|r| -r), r.map(|r| r + 1)) {
                let mut l = 0usize;
                let mut inside = true;
                for k in 0..D {
                    let n = m.dims[k] as isize;
                    let mut ck = c[k] as isize + off[k];
                    if m.periodic[k] {
                        ck = ck.rem_euclid(n);
                    } else if ck < 0 || ck >= n {
                        inside = false;
                    }
                    l += ck.max(0) as usize * m.strides[k];
                }
                if inside {
                    reach[l] = true;
                }
            }
        }
        self.reach = reach;
    }

    /// False when no particle of this grid can lie within h of x (only known after
    /// `mark_reach`).
    #[inline(always)]
    pub fn may_have_neighbours(&self, x: &Vect<D>) -> bool {
        self.reach.is_empty() || self.reach[self.map.linear(&self.map.coords(x))]
    }

    /// The cell of x (its linear index), as `gather_neighbourhood` keys it.
    #[inline(always)]
    pub fn cell_index(&self, x: &Vect<D>) -> usize {
        self.map.linear(&self.map.coords(x))
    }

    /// Appends to `out` every particle of the rows of cells that can hold a neighbour of any
    /// point in the cell of x: the 3^(D−1) rows, each the 2·REACH_X + 1 cells round it along x
    /// (wrapped on periodic axes, clipped at the others).
    pub fn gather_neighbourhood(&self, x: &Vect<D>, out: &mut CandidateBuffer<D>) {
        out.clear();
        let m = &self.map;
        let c = m.coords(x);
        let nx = m.dims[0];
        let r = REACH as isize;
        let span = (2 * REACH + 1) as isize;
        let mut push = |s: usize, e: usize| {
            out.idx.extend_from_slice(&self.sorted[s..e]);
            for k in 0..D {
                out.axis[k].extend_from_slice(&self.sorted_axis[k][s..e]);
            }
        };
        // The rows: offsets 0..span on axes 1..D, axis 0 held at one value.
        let end: [isize; D] = std::array::from_fn(|k| if k == 0 { 1 } else { span });
        for off in lattice::indices([0; D], end) {
            let mut base = 0usize;
            let mut ok = true;
            for k in 1..D {
                let n = m.dims[k] as isize;
                let mut ck = c[k] as isize + off[k] - r;
                if ck < 0 || ck >= n {
                    if m.periodic[k] {
                        ck = ck.rem_euclid(n);
                    } else {
                        ok = false;
                        break;
                    }
                }
                base += ck as usize * m.strides[k];
            }
            if ok {
                let start = |a: usize| self.cell_start[base + a] as usize;
                if !m.periodic[0] {
                    let lo = c[0].saturating_sub(REACH_X);
                    let hi = (c[0] + REACH_X).min(nx - 1);
                    push(start(lo), start(hi + 1));
                } else {
                    let lo = (c[0] + nx - REACH_X) % nx;
                    let hi = lo + 2 * REACH_X;
                    if hi < nx {
                        push(start(lo), start(hi + 1));
                    } else {
                        push(start(lo), start(nx));
                        push(start(0), start(hi - nx + 1));
                    }
                }
            }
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
