//! A hash grid that keeps a point only when no kept point is too close.

use nalgebra::Point3;

/// A hash grid that keeps a point only when no kept point is closer than `min_dist`.
pub(super) struct DedupGrid {
    cell: f64,
    min_dist: f64,
    cells: std::collections::HashMap<[i64; 3], Vec<Point3<f64>>>,
}

impl DedupGrid {
    pub(super) fn new(min_dist: f64) -> Self {
        Self {
            cell: min_dist,
            min_dist,
            cells: Default::default(),
        }
    }

    fn key(&self, p: &Point3<f64>) -> [i64; 3] {
        [0, 1, 2].map(|k| (p[k] / self.cell).floor() as i64)
    }

    pub(super) fn near(&self, p: &Point3<f64>, dist: f64) -> bool {
        let k = self.key(p);
        let reach = (dist / self.cell).ceil() as i64;
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                for dz in -reach..=reach {
                    if let Some(v) = self.cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if v.iter().any(|q| (q - p).norm_squared() < dist * dist) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    pub(super) fn insert(&mut self, p: &Point3<f64>) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push(*p);
    }

    pub(super) fn insert_if_far(&mut self, p: &Point3<f64>) -> bool {
        if self.near(p, self.min_dist) {
            return false;
        }
        self.insert(p);
        true
    }
}
