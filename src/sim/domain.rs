//! The simulated region and its periodic axes: minimum-image differences, wrapping, and the
//! tank's closed faces, which no fluid particle crosses.

use super::{Real, Vect};

#[derive(Clone, Debug)]
pub struct Domain<const D: usize> {
    /// Inner (fluid-side) bounds of the tank, m.
    pub lo: Vect<D>,
    pub hi: Vect<D>,
    pub periodic: [bool; D],
    any_periodic: bool,
}

impl<const D: usize> Domain<D> {
    pub fn new(lo: Vect<D>, hi: Vect<D>, periodic: [bool; D]) -> Self {
        Self {
            lo,
            hi,
            periodic,
            any_periodic: periodic.iter().any(|&p| p),
        }
    }

    pub fn any_periodic(&self) -> bool {
        self.any_periodic
    }

    pub fn length(&self, axis: usize) -> Real {
        self.hi[axis] - self.lo[axis]
    }

    /// a − b, taking the nearest periodic image along periodic axes.
    #[inline(always)]
    pub fn delta(&self, a: &Vect<D>, b: &Vect<D>) -> Vect<D> {
        let mut d = a - b;
        if self.any_periodic {
            for k in 0..D {
                if self.periodic[k] {
                    let l = self.hi[k] - self.lo[k];
                    if d[k] > 0.5 * l {
                        d[k] -= l;
                    } else if d[k] < -0.5 * l {
                        d[k] += l;
                    }
                }
            }
        }
        d
    }

    /// Wraps a position into [lo, hi) along periodic axes; returns whether it crossed a seam.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vect<D>) -> bool {
        let mut crossed = false;
        if self.any_periodic {
            for k in 0..D {
                if self.periodic[k] {
                    let l = self.hi[k] - self.lo[k];
                    if x[k] < self.lo[k] || x[k] >= self.hi[k] {
                        x[k] = self.lo[k] + (x[k] - self.lo[k]).rem_euclid(l);
                        // rem_euclid can round up to l itself in f32.
                        if x[k] >= self.hi[k] {
                            x[k] = self.lo[k];
                        }
                        crossed = true;
                    }
                }
            }
        }
        crossed
    }

    /// Puts a position that has crossed a closed (non-periodic) face back onto that face, and
    /// takes off the velocity that carries it out; returns whether it did. The tank's walls
    /// hold the fluid by pressure alone, which a particle can beat where two solids squeeze it
    /// (a box landing on the floor drove three particles through it, one of which then fell
    /// freely and set the CFL step).
    #[inline(always)]
    pub fn confine(&self, x: &mut Vect<D>, v: &mut Vect<D>) -> bool {
        let mut moved = false;
        for k in 0..D {
            if self.periodic[k] {
                continue;
            }
            if x[k] < self.lo[k] {
                x[k] = self.lo[k];
                v[k] = v[k].max(0.0);
                moved = true;
            } else if x[k] > self.hi[k] {
                x[k] = self.hi[k];
                v[k] = v[k].min(0.0);
                moved = true;
            }
        }
        moved
    }
}
