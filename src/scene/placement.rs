//! Where each fluid block's particles start, and the check that the start is safe.
//!
//! A block's lattice holds round((max − min)/r0) particles per axis at min + (i + ½)·r0. Where a
//! spacing does not divide the block, that lattice can reach past the block, and a particle that
//! starts closer than r0/2 to a wall is over-dense: the first pressure solve throws it. So along
//! an axis where the lattice would put a particle closer than r0/2 to a tank face, it holds
//! instead the most particles that fit in the block clipped to the tank, centred there. Lattices
//! that keep r0/2 stay exactly as they were.
//!
//! After bodies have cleared the fluid they overlap, [`check_start`] rejects a start that is still
//! unsafe (overlapping blocks, a block longer than a periodic tank), naming the block, the spacing
//! and what to change, before the first step.

use super::config::{Scene, SceneError};
use crate::sim::axes::{space_axes, to_sim};
use crate::sim::bodies::Bodies;
use crate::sim::domain::Domain;
use crate::sim::lattice;
use crate::sim::{Real, Vect};
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// "Closer than r0/2" allows this much, in r0, so that a spacing dividing a block exactly (up to
/// rounding of the decimal inputs) keeps its lattice.
const TOL: f64 = 1e-6;

/// Most particles one block may hold.
const MAX_PER_BLOCK: usize = 50_000_000;

/// One block's lattice: particle `i` sits at `origin + (i + ½)·r0` on each axis.
pub struct BlockLattice<const D: usize> {
    pub origin: Vect<D>,
    pub counts: [usize; D],
}

impl<const D: usize> BlockLattice<D> {
    /// The particles, axis 0 fastest.
    pub fn positions(&self, r0: Real) -> Vec<Vect<D>> {
        lattice::indices([0; D], self.counts.map(|c| c as isize))
            .map(|idx| Vect::<D>::from_fn(|k, _| self.origin[k] + (idx[k] as Real + 0.5) * r0))
            .collect()
    }
}

fn axis_name<const D: usize>(k: usize) -> char {
    ['x', 'y', 'z'][space_axes::<D>()[k]]
}

fn describe(scene: &Scene, i: usize) -> String {
    let b = &scene.fluid_blocks[i];
    let v = |v: &[f64]| {
        let c: Vec<String> = v.iter().map(|c| format!("{c}")).collect();
        format!("[{}]", c.join(", "))
    };
    format!("fluid_blocks[{i}] ({}–{})", v(&b.min), v(&b.max))
}

/// Whether `n` particles at `lo + (i + ½)·r0` all keep r0/2 (less [`TOL`]) from the face at `f`.
fn keeps_clear(lo: f64, n: f64, r0: f64, f: f64) -> bool {
    if n < 1.0 {
        return true;
    }
    // |x_i − f| is smallest at the lattice point nearest the face.
    let i = ((f - lo) / r0 - 0.5).round().clamp(0.0, n - 1.0);
    (lo + (i + 0.5) * r0 - f).abs() >= 0.5 * r0 * (1.0 - TOL)
}

/// The lattice of every fluid block, in order.
pub fn block_lattices<const D: usize>(
    scene: &Scene,
    file: &str,
    domain: &Domain<D>,
) -> Result<Vec<BlockLattice<D>>, SceneError> {
    let r0 = scene.fluid.spacing;
    let tank_lo = scene.vector(&scene.tank.min).expect("validated vector");
    let tank_hi = scene.vector(&scene.tank.max).expect("validated vector");
    let mut out = Vec::with_capacity(scene.fluid_blocks.len());
    for (i, b) in scene.fluid_blocks.iter().enumerate() {
        let err = |message: String| SceneError {
            file: file.to_string(),
            field: format!("fluid_blocks[{i}]"),
            message,
        };
        let bl = scene.vector(&b.min).expect("validated vector");
        let bh = scene.vector(&b.max).expect("validated vector");
        let mut origin = Vect::<D>::from_fn(|k, _| bl[k] as Real);
        let mut counts = [0usize; D];
        for k in 0..D {
            let n = ((bh[k] - bl[k]) / r0).round();
            let (lo, hi) = (tank_lo[k], tank_hi[k]);
            let clear = domain.periodic[k]
                || (keeps_clear(bl[k], n, r0, lo) && keeps_clear(bl[k], n, r0, hi));
            let n = if clear {
                n
            } else {
                let (a, z) = (bl[k].max(lo), bh[k].min(hi));
                let n = ((z - a) / r0 + TOL).floor().max(0.0);
                origin[k] = (a + 0.5 * (z - a - n * r0)) as Real;
                n
            };
            if n < 1.0 {
                let inside = bh[k].min(hi) - bl[k].max(lo);
                let why = if inside <= 0.0 {
                    "lies outside the tank".to_string()
                } else {
                    format!(
                        "is {} m thick inside the tank",
                        (inside * 1e9).round() / 1e9
                    )
                };
                return Err(err(format!(
                    "{} holds no particle at fluid.spacing {r0} m: along {} it {why}, and one \
                     particle needs a spacing (r0/2 from each face); make the block at least one \
                     spacing thick inside the tank, lower fluid.spacing, or remove the block",
                    describe(scene, i),
                    axis_name::<D>(k),
                )));
            }
            counts[k] = n as usize;
        }
        let total = counts
            .iter()
            .try_fold(1usize, |t, &c| t.checked_mul(c))
            .unwrap_or(usize::MAX);
        if total > MAX_PER_BLOCK {
            return Err(err(format!(
                "{total} particles: too many for fluid.spacing {r0}"
            )));
        }
        out.push(BlockLattice { origin, counts });
    }
    Ok(out)
}

/// Why a start is unsafe: the fluid particle `i` and what it is too close to.
enum Fault {
    Face { i: usize, axis: usize, face: f64 },
    Pair { i: usize, j: usize, distance: f64 },
}

/// Multiplicative hash of a packed cell key (the keys are already well spread integers).
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0 ^ x)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29);
    }
}

/// Rejects a start where a fluid particle (one the world keeps: inside the tank's faces) lies
/// closer than r0/2 to a non-periodic tank face, to another fluid particle or to a body particle.
/// `lattices` are the blocks as placed and `block_ends[b]` the end of block `b`'s particles in
/// `fluid` after clearing. Particles of one lattice are a spacing apart except across a periodic
/// seam (checked from the lattice); the other pairs go through a cell hash of every particle but
/// those of the largest block, which only the particles near that hash look into: one pass.
pub fn check_start<const D: usize>(
    scene: &Scene,
    file: &str,
    domain: &Domain<D>,
    lattices: &[BlockLattice<D>],
    fluid: &[Vect<D>],
    block_ends: &[usize],
    bodies: &Bodies,
) -> Result<(), SceneError> {
    // The spacing as the world holds it, in single precision; as the scene gives it in messages.
    let r0 = scene.fluid.spacing as Real as f64;
    let spacing = scene.fluid.spacing;
    let lo: [f64; D] = std::array::from_fn(|k| domain.lo[k] as f64);
    let hi: [f64; D] = std::array::from_fn(|k| domain.hi[k] as f64);
    let len: [f64; D] = std::array::from_fn(|k| hi[k] - lo[k]);
    // Single-precision positions: allow their rounding at the tank's coordinates.
    let reach = (0..D)
        .map(|k| lo[k].abs().max(hi[k].abs()))
        .fold(0.0, f64::max);
    let limit = 0.5 * r0 - (TOL * r0 + 8.0 * f32::EPSILON as f64 * reach);
    let err = |b: usize, message: String| SceneError {
        file: file.to_string(),
        field: format!("fluid_blocks[{b}]"),
        message,
    };

    // A lattice longer than a periodic tank puts particles m spacings apart on top of each
    // other across the seam, where m·r0 is within r0/2 of a multiple of the period.
    for (b, l) in lattices.iter().enumerate() {
        for k in (0..D).filter(|&k| domain.periodic[k]) {
            let n = l.counts[k] as f64;
            let mut q = 1.0;
            while q * len[k] < n * r0 {
                let m = (q * len[k] / r0).round();
                if (1.0..n).contains(&m) && (m * r0 - q * len[k]).abs() < limit {
                    return Err(err(
                        b,
                        format!(
                            "{} overlaps itself across the periodic tank: along {} its {} \
                             particles at fluid.spacing {spacing} m span {} m and the tank is {} \
                             m long; make the block no longer than the tank along its periodic \
                             axes",
                            describe(scene, b),
                            axis_name::<D>(k),
                            l.counts[k],
                            (n * r0 * 1e9).round() / 1e9,
                            (len[k] * 1e9).round() / 1e9,
                        ),
                    ));
                }
                q += 1.0;
            }
        }
    }

    let kept = |p: &Vect<D>| {
        (0..D).all(|k| domain.periodic[k] || (p[k] > domain.lo[k] && p[k] < domain.hi[k]))
    };
    let wrap = |p: &Vect<D>| -> [f64; D] {
        std::array::from_fn(|k| {
            let x = p[k] as f64;
            if domain.periodic[k] {
                lo[k] + (x - lo[k]).rem_euclid(len[k])
            } else {
                x
            }
        })
    };
    // Points: the fluid, then the bodies' particles; each tagged by its block or body.
    let n_fluid = fluid.len();
    let n_blocks = block_ends.len();
    let mut x: Vec<[f64; D]> = fluid.par_iter().map(wrap).collect();
    let mut tag: Vec<u32> = Vec::with_capacity(n_fluid);
    for (b, &end) in block_ends.iter().enumerate() {
        tag.resize(end, b as u32);
    }
    for (b, body) in bodies.list.iter().enumerate() {
        x.extend(
            body.particle_positions()
                .iter()
                .map(|p| wrap(&to_sim::<D>(p))),
        );
        tag.resize(x.len(), (n_blocks + b) as u32);
    }
    let mut keep: Vec<bool> = fluid.par_iter().map(kept).collect();
    keep.resize(x.len(), true);
    let largest = (0..n_blocks)
        .max_by_key(|&b| block_ends[b] - if b == 0 { 0 } else { block_ends[b - 1] })
        .unwrap_or(0) as u32;
    let hashed: Vec<u32> = (0..x.len() as u32)
        .filter(|&j| tag[j as usize] != largest && keep[j as usize])
        .collect();

    // Cells at least r0 wide (a whole number of them across a periodic axis), so a pair closer
    // than r0/2 lies in neighbouring cells.
    let cells: [i64; D] = std::array::from_fn(|k| {
        if domain.periodic[k] {
            ((len[k] / r0).floor() as i64).max(1)
        } else {
            0
        }
    });
    let width: [f64; D] = std::array::from_fn(|k| {
        if domain.periodic[k] {
            len[k] / cells[k] as f64
        } else {
            r0
        }
    });
    let cell_of = |p: &[f64; D]| -> [i64; D] {
        std::array::from_fn(|k| {
            let c = ((p[k] - lo[k]) / width[k]).floor() as i64;
            if domain.periodic[k] {
                c.clamp(0, cells[k] - 1)
            } else {
                c
            }
        })
    };
    // Cells pack into one key, 64/D bits per axis; keys that alias only cost extra comparisons.
    let bits = 64 / D as u32;
    let mask = (1u64 << bits) - 1;
    let key = |c: [i64; D]| -> u64 {
        (0..D).fold(0u64, |acc, k| {
            let c = if domain.periodic[k] {
                c[k].rem_euclid(cells[k])
            } else {
                c[k]
            };
            acc | ((c as u64 & mask) << (bits * k as u32))
        })
    };
    let mut order: Vec<(u64, u32)> = hashed
        .par_iter()
        .map(|&j| (key(cell_of(&x[j as usize])), j))
        .collect();
    order.par_sort_unstable();
    let mut ranges: HashMap<u64, (u32, u32), BuildHasherDefault<CellHasher>> =
        HashMap::with_capacity_and_hasher(order.len(), Default::default());
    let mut start = 0;
    for run in order.chunk_by(|a, b| a.0 == b.0) {
        ranges.insert(run[0].0, (start as u32, (start + run.len()) as u32));
        start += run.len();
    }
    // The hashed points' box, on the axes with walls: particles outside it have no partner.
    let mut bbox = [(f64::INFINITY, f64::NEG_INFINITY); D];
    for &j in &hashed {
        for (k, b) in bbox.iter_mut().enumerate() {
            *b = (b.0.min(x[j as usize][k]), b.1.max(x[j as usize][k]));
        }
    }
    let near_hashed = |p: &[f64; D]| {
        !hashed.is_empty()
            && (0..D)
                .all(|k| domain.periodic[k] || (p[k] > bbox[k].0 - r0 && p[k] < bbox[k].1 + r0))
    };

    let delta = |a: &[f64; D], b: &[f64; D]| -> f64 {
        (0..D)
            .map(|k| {
                let mut d = a[k] - b[k];
                if domain.periodic[k] {
                    if d > 0.5 * len[k] {
                        d -= len[k];
                    } else if d < -0.5 * len[k] {
                        d += len[k];
                    }
                }
                d * d
            })
            .sum::<f64>()
            .sqrt()
    };
    let fault = (0..n_fluid).into_par_iter().find_map_first(|i| {
        if !keep[i] {
            return None;
        }
        let p = &x[i];
        for k in (0..D).filter(|&k| !domain.periodic[k]) {
            for face in [lo[k], hi[k]] {
                if (p[k] - face).abs() < limit {
                    return Some(Fault::Face { i, axis: k, face });
                }
            }
        }
        if !near_hashed(p) {
            return None;
        }
        let c = cell_of(p);
        for off in lattice::indices([-1; D], [2; D]) {
            let nc: [i64; D] = std::array::from_fn(|k| c[k] + off[k] as i64);
            let Some(&(s, e)) = ranges.get(&key(nc)) else {
                continue;
            };
            for &(_, j) in &order[s as usize..e as usize] {
                let j = j as usize;
                if tag[j] == tag[i] {
                    continue;
                }
                let distance = delta(p, &x[j]);
                if distance < limit {
                    return Some(Fault::Pair { i, j, distance });
                }
            }
        }
        None
    });
    let Some(fault) = fault else {
        return Ok(());
    };

    let at = |i: usize| {
        let c: Vec<String> = fluid[i].iter().map(|c| format!("{c:.5}")).collect();
        format!("({})", c.join(", "))
    };
    let (b, message) = match fault {
        Fault::Face { i, axis, face } => {
            let b = tag[i] as usize;
            let message = format!(
                "{}: a particle at {} starts {:.3e} m from the tank face {} = {face}, less than \
                 half of fluid.spacing {spacing} m; keep the block's particles r0/2 from the \
                 tank's faces or change fluid.spacing",
                describe(scene, b),
                at(i),
                (x[i][axis] - face).abs(),
                axis_name::<D>(axis),
            );
            (b, message)
        }
        Fault::Pair { i, j, distance } if j < n_fluid => {
            // Name the later block, as overlapping the earlier one.
            let (first, second) = if i < j { (i, j) } else { (j, i) };
            let (a, b) = (tag[first] as usize, tag[second] as usize);
            let message = format!(
                "{} overlaps {}: a particle at {} starts {distance:.3e} m from one of \
                 fluid_blocks[{a}] at {}, less than half of fluid.spacing {spacing} m; make the \
                 blocks disjoint (each holds particles up to r0/2 inside its faces) or change \
                 fluid.spacing",
                describe(scene, b),
                describe(scene, a),
                at(second),
                at(first),
            );
            (b, message)
        }
        Fault::Pair { i, j, distance } => {
            let b = tag[i] as usize;
            let body = &bodies.list[tag[j] as usize - n_blocks];
            let message = format!(
                "{}: a particle at {} starts {distance:.3e} m from a particle of body '{}', less \
                 than half of fluid.spacing {spacing} m, after the fluid inside bodies was \
                 removed; move the body or the block, or change fluid.spacing",
                describe(scene, b),
                at(i),
                body.name,
            );
            (b, message)
        }
    };
    Err(err(b, message))
}
