//! Meshless shape matching (MSM) of deformable solids: the paper's Section III-C, eq. 8-9,
//! after Müller, Heidelberger, Teschner & Gross, "Meshless Deformations Based on Shape
//! Matching", SIGGRAPH 2005 (rotational fit, linear modes, overlapping clusters).
//!
//! Each cluster fits a rotation to its particles (eq. 8, polar decomposition of
//! `A_pq = Σ m p qᵀ`); a particle's goal is the average of its clusters' goals
//! `g = R (x⁰ − x⁰_cm) + x_cm`, and one step pulls the particles towards their goals (eq. 9).
//!
//! State is f64 throughout. In 2D the simulated plane is x–z: every y component is 0, rotations
//! are about y only and y stays exactly 0.
//!
//! Determinism: work is split over clusters (fits) and over particles (goal gathers, updates);
//! every float sum runs sequentially in a fixed order, so results are bit-identical whatever the
//! number of rayon threads.

use std::collections::{BTreeMap, HashMap};

use nalgebra::{
    Isometry3, Matrix2, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use rayon::prelude::*;

/// Eigenvalues of `A_qq` below this fraction of the largest one count as zero: the cluster is
/// flat (or thin) in that direction. 1e-8 on a second moment is an extent ratio of 1e-4.
const RANK_TOL: f64 = 1e-8;

/// Parameters of shape matching. `cluster_radius` is used by [`ShapeMatching::new`] only; the
/// others are read at every step.
#[derive(Clone, Debug)]
pub struct MsmParams {
    /// Stiffness α in (0, 1] (eq. 9), dimensionless: the fraction of the way to the goal
    /// positions a particle is pulled per step. 1 = rigid-like, small = soft.
    pub alpha: f64,
    /// Cluster radius (m) at rest. `None` = one cluster of all particles (the paper's eq. 8-9).
    pub cluster_radius: Option<f64>,
    /// Linear modes β in [0, 1]: `R ← β A + (1 − β) R` with `A = A_pq A_qq⁻¹` normalised to
    /// `det A = 1` (volume preserving). 0 = off (pure rotation).
    pub linear_beta: f64,
    /// Damping rate (1/s) ≥ 0 of velocities relative to the best-fit rigid motion of the whole
    /// body; the rigid motion (translation and rotation) itself is not damped. Per step the
    /// relative velocity is scaled by `exp(−damping Δt)`. For a body with pinned particles the
    /// rigid motion is the frame's (fitted to the pinned particles): sway about the hub is
    /// deformation and is damped. 0 = off (no pass over the particles).
    pub damping: f64,
}

impl Default for MsmParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            cluster_radius: None,
            linear_beta: 0.0,
            damping: 0.0,
        }
    }
}

/// Invalid input to shape matching, naming the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MsmError {
    #[error("shape matching: dim must be 2 or 3, got {0}")]
    Dim(usize),
    #[error("shape matching: body has no particles")]
    Empty,
    #[error("shape matching: {what} has {got} entries, expected {expected} (one per particle)")]
    Length {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("shape matching: mass of particle {index} is {value}, must be finite and > 0")]
    Mass { index: usize, value: f64 },
    #[error("shape matching: rest position of particle {index} is not finite")]
    NonFinite { index: usize },
    #[error("shape matching: 2D rest position of particle {index} has y = {y}, must be 0 (2D is the x-z plane)")]
    NotPlanar { index: usize, y: f64 },
    #[error("shape matching: {field} = {value} out of range, expected {range}")]
    Param {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
}

impl MsmParams {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), MsmError> {
        let bad = |field, value, range| {
            Err(MsmError::Param {
                field,
                value,
                range,
            })
        };
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha", self.alpha, "(0, 1]");
        }
        if let Some(r) = self.cluster_radius {
            if !(r > 0.0 && r.is_finite()) {
                return bad("cluster_radius", r, "> 0 m");
            }
        }
        if !(0.0..=1.0).contains(&self.linear_beta) {
            return bad("linear_beta", self.linear_beta, "[0, 1]");
        }
        if !(self.damping >= 0.0 && self.damping.is_finite()) {
            return bad("damping", self.damping, ">= 0 1/s");
        }
        Ok(())
    }
}

/// Rest data of one cluster (or of the whole body).
#[derive(Clone, Debug)]
struct ClusterRest {
    /// Particle the cluster is centred on.
    centre: u32,
    /// Membership radius at rest (m): `cluster_radius`, or larger where the cluster was grown.
    radius: f64,
    /// Rest centre of mass x⁰_cm (m).
    rest_cm: Vector3<f64>,
    /// Total mass (kg).
    mass: f64,
    /// Pseudo-inverse of `A_qq = Σ m q qᵀ` (1/(kg m²)).
    aqq_inv: Matrix3<f64>,
    /// Projector onto the null space of `A_qq` (directions the cluster is flat in).
    aqq_null: Matrix3<f64>,
}

/// One cluster's fit to the current positions: goal `g_i = matrix q_i + centre`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterFit {
    /// The rotation R of eq. 8 (reflection-free), or `β A + (1 − β) R` with linear modes on.
    pub matrix: Matrix3<f64>,
    /// Current centre of mass x_cm of the cluster (m).
    pub centre: Vector3<f64>,
}

impl Default for ClusterFit {
    fn default() -> Self {
        Self {
            matrix: Matrix3::identity(),
            centre: Vector3::zeros(),
        }
    }
}

/// Meshless shape matching of one deformable body with (optionally overlapping) clusters.
#[derive(Clone, Debug)]
pub struct ShapeMatching {
    dim: usize,
    /// Rest positions in the body frame (m).
    rest: Vec<Vector3<f64>>,
    /// Particle masses (kg).
    mass: Vec<f64>,
    /// Held by the body frame.
    pinned: Vec<bool>,
    /// The whole body as one cluster (best fit, damping).
    body: ClusterRest,
    /// Clusters in CSR form: members of cluster c are `members[start[c]..start[c + 1]]`, sorted.
    cluster_start: Vec<usize>,
    members: Vec<u32>,
    /// Rest offsets q = x⁰ − x⁰_cm,c, one per member slot.
    q: Vec<Vector3<f64>>,
    clusters: Vec<ClusterRest>,
    /// Transpose: the (cluster, slot) pairs of particle i are
    /// `particle_slots[particle_start[i]..particle_start[i + 1]]`, in ascending cluster order.
    particle_start: Vec<usize>,
    particle_slots: Vec<(u32, u32)>,
    /// Scratch reused by `step` (no allocation once warmed up).
    fits: Vec<ClusterFit>,
    goal_buf: Vec<Vector3<f64>>,
}

impl ShapeMatching {
    /// Builds the body. `rest`: particle positions in the body frame at rest (m); `mass` per
    /// particle (kg); `pinned[i]` = held by the body frame (e.g. a propeller hub). `dim` 2 or 3
    /// (2D: x–z plane, all y = 0).
    ///
    /// Clusters (when `params.cluster_radius = Some(r)`): centres on a grid of cell size r (per
    /// occupied cell, the particle nearest the cell centre, ties to the lower index); any
    /// particle then not within r of a centre becomes a centre itself (in index order). Members
    /// of the cluster centred on c are exactly the particles with `|x⁰_i − x⁰_c| ≤ r_c`, where
    /// `r_c = r`, or for a cluster too small or degenerate (fewer than 3 (2D) / 4 (3D) members
    /// spanning the plane / space, as far as the body itself does) the smallest radius that
    /// makes it valid. So membership stays symmetric (by distance), every particle is in at
    /// least one cluster, and a particle in several clusters gets the average of their goals.
    ///
    /// Panics on invalid input; [`ShapeMatching::try_new`] returns the error instead.
    pub fn new(
        rest: Vec<Vector3<f64>>,
        mass: Vec<f64>,
        pinned: Vec<bool>,
        params: &MsmParams,
        dim: usize,
    ) -> Self {
        match Self::try_new(rest, mass, pinned, params, dim) {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        }
    }

    /// [`ShapeMatching::new`] returning a typed error for invalid input.
    pub fn try_new(
        rest: Vec<Vector3<f64>>,
        mass: Vec<f64>,
        pinned: Vec<bool>,
        params: &MsmParams,
        dim: usize,
    ) -> Result<Self, MsmError> {
        params.validate()?;
        if dim != 2 && dim != 3 {
            return Err(MsmError::Dim(dim));
        }
        let n = rest.len();
        if n == 0 {
            return Err(MsmError::Empty);
        }
        for (what, got) in [("mass", mass.len()), ("pinned", pinned.len())] {
            if got != n {
                return Err(MsmError::Length {
                    what,
                    got,
                    expected: n,
                });
            }
        }
        for (index, (p, &m)) in rest.iter().zip(&mass).enumerate() {
            if !(m > 0.0 && m.is_finite()) {
                return Err(MsmError::Mass { index, value: m });
            }
            if !p.iter().all(|c| c.is_finite()) {
                return Err(MsmError::NonFinite { index });
            }
            if dim == 2 && p.y != 0.0 {
                return Err(MsmError::NotPlanar { index, y: p.y });
            }
        }
        if n > u32::MAX as usize {
            return Err(MsmError::Length {
                what: "rest",
                got: n,
                expected: u32::MAX as usize,
            });
        }

        let all: Vec<u32> = (0..n as u32).collect();
        let body = cluster_rest(&rest, &mass, &all, 0, f64::INFINITY);
        let body_rank = rank_of(&moment(&rest, &mass, &all, &body.rest_cm));

        let member_lists: Vec<(u32, f64, Vec<u32>)> = match params.cluster_radius {
            None => vec![(0, f64::INFINITY, all)],
            Some(r) => build_clusters(&rest, &mass, r, body_rank.min(dim)),
        };

        let mut cluster_start = Vec::with_capacity(member_lists.len() + 1);
        let mut members = Vec::new();
        let mut q = Vec::new();
        let mut clusters = Vec::with_capacity(member_lists.len());
        cluster_start.push(0);
        for (centre, radius, list) in &member_lists {
            let c = cluster_rest(&rest, &mass, list, *centre, *radius);
            for &i in list {
                q.push(rest[i as usize] - c.rest_cm);
            }
            members.extend_from_slice(list);
            cluster_start.push(members.len());
            clusters.push(c);
        }

        // Transpose for per-particle gathers in a fixed (ascending cluster) order.
        let mut count = vec![0usize; n];
        for &i in &members {
            count[i as usize] += 1;
        }
        let mut particle_start = Vec::with_capacity(n + 1);
        particle_start.push(0);
        for &k in &count {
            particle_start.push(particle_start.last().unwrap() + k);
        }
        let mut fill = particle_start[..n].to_vec();
        let mut particle_slots = vec![(0u32, 0u32); members.len()];
        for c in 0..clusters.len() {
            for s in cluster_start[c]..cluster_start[c + 1] {
                let i = members[s] as usize;
                particle_slots[fill[i]] = (c as u32, s as u32);
                fill[i] += 1;
            }
        }
        debug_assert!(count.iter().all(|&k| k > 0), "every particle in a cluster");

        let fits = vec![ClusterFit::default(); clusters.len()];
        Ok(Self {
            dim,
            rest,
            mass,
            pinned,
            body,
            cluster_start,
            members,
            q,
            clusters,
            particle_start,
            particle_slots,
            fits,
            goal_buf: vec![Vector3::zeros(); n],
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.rest.len()
    }

    /// Never true: a body has at least one particle.
    pub fn is_empty(&self) -> bool {
        self.rest.is_empty()
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Rest positions in the body frame (m).
    pub fn rest(&self) -> &[Vector3<f64>] {
        &self.rest
    }

    /// Particle masses (kg).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Pinned flags.
    pub fn pinned(&self) -> &[bool] {
        &self.pinned
    }

    /// Number of clusters.
    pub fn cluster_count(&self) -> usize {
        self.clusters.len()
    }

    /// Particle indices of cluster `c`, ascending.
    pub fn cluster_members(&self, c: usize) -> &[u32] {
        &self.members[self.cluster_start[c]..self.cluster_start[c + 1]]
    }

    /// The particle cluster `c` is centred on (0 for the single all-particle cluster).
    pub fn cluster_centre(&self, c: usize) -> u32 {
        self.clusters[c].centre
    }

    /// Membership radius of cluster `c` at rest (m): `i ∈ C(c) ⇔ |x⁰_i − x⁰_centre| ≤ radius`.
    /// Infinite for the single all-particle cluster.
    pub fn cluster_radius(&self, c: usize) -> f64 {
        self.clusters[c].radius
    }

    /// Fit of cluster `c` to positions `x`: its goals are `fit.matrix (x⁰_i − x⁰_cm,c) + fit.centre`.
    pub fn cluster_fit(&self, x: &[Vector3<f64>], params: &MsmParams, c: usize) -> ClusterFit {
        assert_eq!(x.len(), self.len(), "positions: one per particle");
        self.fit_cluster(x, params.linear_beta, c)
    }

    /// Goal positions g_i (m): per cluster c, `g = R_c (x⁰_i − x⁰_cm,c) + x_cm,c` (eq. 8, R from
    /// the reflection-free polar decomposition of `A_pq`, blended with linear modes when
    /// `linear_beta > 0`), averaged over the clusters containing i.
    pub fn goals(&self, x: &[Vector3<f64>], params: &MsmParams, out: &mut [Vector3<f64>]) {
        let mut fits = vec![ClusterFit::default(); self.clusters.len()];
        self.goals_with(x, params.linear_beta, &mut fits, out);
    }

    /// One step of eq. 9: `x_new = x + u Δt + α (g − x) + Δt² f / m` with g from the positions
    /// at the start of the step; `u_new = (x_new − x) / Δt`, then damping relative to the
    /// best-fit rigid motion. Pinned particles are set to `frame * rest_i` with velocity
    /// `(new − old) / Δt`. `force`: external force per particle (N). `dt` in s.
    /// In 2D, y components of forces and of the frame's motion are dropped.
    pub fn step(
        &mut self,
        x: &mut [Vector3<f64>],
        u: &mut [Vector3<f64>],
        force: &[Vector3<f64>],
        frame: &Isometry3<f64>,
        dt: f64,
        params: &MsmParams,
    ) {
        let n = self.len();
        assert_eq!(x.len(), n, "positions: one per particle");
        assert_eq!(u.len(), n, "velocities: one per particle");
        assert_eq!(force.len(), n, "forces: one per particle");
        assert!(dt > 0.0, "dt must be > 0, got {dt}");

        let mut fits = std::mem::take(&mut self.fits);
        let mut goal = std::mem::take(&mut self.goal_buf);
        self.goals_with(x, params.linear_beta, &mut fits, &mut goal);

        let alpha = params.alpha;
        let planar = self.dim == 2;
        let (rest, mass, pinned) = (&self.rest, &self.mass, &self.pinned);
        x.par_iter_mut()
            .zip(u.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (xi, ui))| {
                let old = *xi;
                let mut new = if pinned[i] {
                    frame.transform_point(&Point3::from(rest[i])).coords
                } else {
                    // eq. 9
                    old + *ui * dt + (goal[i] - old) * alpha + force[i] * (dt * dt / mass[i])
                };
                if planar {
                    new.y = 0.0;
                }
                *ui = (new - old) / dt;
                *xi = new;
            });

        if params.damping > 0.0 {
            self.damp(x, u, 1.0 - (-params.damping * dt).exp());
        }

        self.fits = fits;
        self.goal_buf = goal;
    }

    /// The best-fit rigid transform mapping the rest shape onto `x` (one cluster over all
    /// particles, mass weighted, eq. 8): the deformable body's frame. In 2D a rotation about y.
    pub fn best_fit(&self, x: &[Vector3<f64>]) -> Isometry3<f64> {
        assert_eq!(x.len(), self.len(), "positions: one per particle");
        let b = &self.body;
        let mut cm = Vector3::zeros();
        for (xi, m) in x.iter().zip(&self.mass) {
            cm += xi * *m;
        }
        cm /= b.mass;
        let mut apq = Matrix3::zeros();
        for ((xi, x0), m) in x.iter().zip(&self.rest).zip(&self.mass) {
            apq += (xi - cm) * ((x0 - b.rest_cm) * *m).transpose();
        }
        let r = rotation(&apq, self.dim);
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        Isometry3::from_parts(Translation3::from(cm - r * b.rest_cm), rot)
    }

    /// Per-cluster fits into `fits`, then per-particle averaged goals into `out`.
    fn goals_with(
        &self,
        x: &[Vector3<f64>],
        beta: f64,
        fits: &mut [ClusterFit],
        out: &mut [Vector3<f64>],
    ) {
        assert_eq!(x.len(), self.len(), "positions: one per particle");
        assert_eq!(out.len(), self.len(), "goals: one per particle");
        fits.par_iter_mut()
            .enumerate()
            .with_min_len(16)
            .for_each(|(c, f)| *f = self.fit_cluster(x, beta, c));
        let fits = &*fits;
        out.par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, g)| {
                let slots =
                    &self.particle_slots[self.particle_start[i]..self.particle_start[i + 1]];
                let mut sum = Vector3::zeros();
                for &(c, s) in slots {
                    let f = &fits[c as usize];
                    sum += f.matrix * self.q[s as usize] + f.centre;
                }
                *g = if slots.len() == 1 {
                    sum
                } else {
                    sum / slots.len() as f64
                };
            });
    }

    /// eq. 8 for cluster c (sequential sums in member order).
    fn fit_cluster(&self, x: &[Vector3<f64>], beta: f64, c: usize) -> ClusterFit {
        let cl = &self.clusters[c];
        let range = self.cluster_start[c]..self.cluster_start[c + 1];
        let members = &self.members[range.clone()];
        let q = &self.q[range];
        let mut cm = Vector3::zeros();
        for &i in members {
            cm += x[i as usize] * self.mass[i as usize];
        }
        cm /= cl.mass;
        let mut apq = Matrix3::zeros();
        for (&i, qi) in members.iter().zip(q) {
            apq += (x[i as usize] - cm) * (qi * self.mass[i as usize]).transpose();
        }
        let r = rotation(&apq, self.dim);
        let matrix = if beta > 0.0 {
            let a = linear_part(&apq, cl, &r, self.dim);
            a * beta + r * (1.0 - beta)
        } else {
            r
        };
        ClusterFit { matrix, centre: cm }
    }

    /// Scales each non-pinned particle's velocity relative to a rigid velocity field
    /// `v_cm + ω × (x − x_cm)` by `1 − k` (sequential sums in index order: deterministic).
    ///
    /// The field is the mass-weighted best fit to the velocities of the whole body, or, when the
    /// body has pinned particles, of the pinned particles only: a pinned body's rigid motion is
    /// the frame's, and its sway about the hub is deformation relative to the frame (fitting the
    /// whole body there would leave a cantilever's swing about its pin all but undamped).
    fn damp(&self, x: &[Vector3<f64>], u: &mut [Vector3<f64>], k: f64) {
        let any_pinned = self.pinned.iter().any(|&p| p);
        let used = |i: usize| !any_pinned || self.pinned[i];
        let mut m_total = 0.0;
        let mut cm = Vector3::zeros();
        let mut vcm = Vector3::zeros();
        for i in (0..x.len()).filter(|&i| used(i)) {
            let m = self.mass[i];
            m_total += m;
            cm += x[i] * m;
            vcm += u[i] * m;
        }
        cm /= m_total;
        vcm /= m_total;
        let mut l = Vector3::zeros();
        let mut inertia = Matrix3::zeros();
        for i in (0..x.len()).filter(|&i| used(i)) {
            let (r, m) = (x[i] - cm, self.mass[i]);
            l += r.cross(&(u[i] - vcm)) * m;
            inertia += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
        }
        let omega = if self.dim == 2 {
            // Rotation about y only; I_yy = Σ m (x² + z²).
            let iyy = inertia[(1, 1)];
            Vector3::new(0.0, if iyy > 0.0 { l.y / iyy } else { 0.0 }, 0.0)
        } else {
            sym_pinv(&inertia).0 * l
        };
        let pinned = &self.pinned;
        u.par_iter_mut()
            .zip(x.par_iter())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (ui, xi))| {
                if !pinned[i] {
                    let rigid = vcm + omega.cross(&(xi - cm));
                    *ui += (rigid - *ui) * k;
                }
            });
    }
}

/// Rest data of a cluster with the given members.
fn cluster_rest(
    rest: &[Vector3<f64>],
    mass: &[f64],
    members: &[u32],
    centre: u32,
    radius: f64,
) -> ClusterRest {
    let mut m_total = 0.0;
    let mut cm = Vector3::zeros();
    for &i in members {
        m_total += mass[i as usize];
        cm += rest[i as usize] * mass[i as usize];
    }
    cm /= m_total;
    let (aqq_inv, aqq_null) = sym_pinv(&moment(rest, mass, members, &cm));
    ClusterRest {
        centre,
        radius,
        rest_cm: cm,
        mass: m_total,
        aqq_inv,
        aqq_null,
    }
}

/// `A_qq = Σ m (x⁰ − cm)(x⁰ − cm)ᵀ` over `members`.
fn moment(rest: &[Vector3<f64>], mass: &[f64], members: &[u32], cm: &Vector3<f64>) -> Matrix3<f64> {
    let mut a = Matrix3::zeros();
    for &i in members {
        let q = rest[i as usize] - cm;
        a += q * (q * mass[i as usize]).transpose();
    }
    a
}

/// Number of directions a symmetric positive semi-definite moment matrix spans.
fn rank_of(a: &Matrix3<f64>) -> usize {
    let ev = a.symmetric_eigenvalues();
    let max = ev.iter().fold(0.0f64, |m, &v| m.max(v));
    if max <= 0.0 {
        return 0;
    }
    ev.iter().filter(|&&v| v > RANK_TOL * max).count()
}

/// Pseudo-inverse of a symmetric PSD matrix and the projector onto its (numerical) null space.
fn sym_pinv(a: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let e = a.symmetric_eigen();
    let max = e.eigenvalues.iter().fold(0.0f64, |m, &v| m.max(v));
    if max > 0.0 && e.eigenvalues.iter().all(|&l| l > RANK_TOL * max) {
        // Full rank: Cholesky is more accurate than the eigenvector sum.
        if let Some(c) = a.cholesky() {
            return (c.inverse(), Matrix3::zeros());
        }
    }
    let mut inv = Matrix3::zeros();
    let mut null = Matrix3::zeros();
    for k in 0..3 {
        let v = e.eigenvectors.column(k);
        let vvt = v * v.transpose();
        let l = e.eigenvalues[k];
        if max > 0.0 && l > RANK_TOL * max {
            inv += vvt / l;
        } else {
            null += vvt;
        }
    }
    (inv, null)
}

/// Reflection-free rotational part of `A_pq` (eq. 8): the rotation R maximising `tr(Rᵀ A)`.
/// 2D: from the x–z block, a rotation about y. 3D: by SVD, `R = U diag(1, 1, ±1) Vᵀ`.
/// Degenerate input (zero, non-finite) gives the identity; rank-deficient input a valid rotation.
fn rotation(a: &Matrix3<f64>, dim: usize) -> Matrix3<f64> {
    if dim == 2 {
        // Maximise c (a_xx + a_zz) + s (a_zx − a_xz) over R = [[c, −s], [s, c]] in (x, z).
        let (sn, cs) = (a[(2, 0)] - a[(0, 2)], a[(0, 0)] + a[(2, 2)]);
        let h = sn.hypot(cs);
        if !(h > 0.0 && h.is_finite()) {
            return Matrix3::identity();
        }
        let (s, c) = (sn / h, cs / h);
        return Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c);
    }
    if !a.iter().all(|v| v.is_finite()) || a.iter().all(|&v| v == 0.0) {
        return Matrix3::identity();
    }
    let svd = a.svd(true, true);
    let (mut u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut r = u * v_t;
    if r.determinant() < 0.0 {
        // Flip the axis of the smallest singular value: the nearest rotation.
        let k = svd.singular_values.imin();
        u.column_mut(k).neg_mut();
        r = u * v_t;
    }
    r
}

/// Linear modes: `A = A_pq A_qq⁻¹` (flat directions of the cluster mapped by R), normalised to
/// `det A = 1`; R itself where A is inverted or singular.
fn linear_part(apq: &Matrix3<f64>, cl: &ClusterRest, r: &Matrix3<f64>, dim: usize) -> Matrix3<f64> {
    if dim == 2 {
        let a3 = apq * cl.aqq_inv;
        let a2 = Matrix2::new(a3[(0, 0)], a3[(0, 2)], a3[(2, 0)], a3[(2, 2)]);
        let det = a2.determinant();
        if !(det > 0.0 && det.is_finite()) {
            return *r;
        }
        let a2 = a2 / det.sqrt();
        return Matrix3::new(
            a2[(0, 0)],
            0.0,
            a2[(0, 1)],
            0.0,
            1.0,
            0.0,
            a2[(1, 0)],
            0.0,
            a2[(1, 1)],
        );
    }
    let a = apq * cl.aqq_inv + r * cl.aqq_null;
    let det = a.determinant();
    if !(det > 0.0 && det.is_finite()) {
        return *r;
    }
    a / det.cbrt()
}

/// Clusters as (centre, radius, sorted members): grid centres, coverage, growth to `need` rank.
fn build_clusters(
    rest: &[Vector3<f64>],
    mass: &[f64],
    radius: f64,
    need: usize,
) -> Vec<(u32, f64, Vec<u32>)> {
    let n = rest.len();
    let min = rest
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |m, p| m.inf(p));
    let cell_of = |p: &Vector3<f64>, size: f64| -> [i64; 3] {
        let c = (p - min) / size;
        [c.x.floor() as i64, c.y.floor() as i64, c.z.floor() as i64]
    };

    // Centres: per occupied cell of size `radius`, the particle nearest the cell centre.
    let mut best: BTreeMap<[i64; 3], (f64, u32)> = BTreeMap::new();
    for (i, p) in rest.iter().enumerate() {
        let k = cell_of(p, radius);
        let centre =
            min + Vector3::new(k[0] as f64 + 0.5, k[1] as f64 + 0.5, k[2] as f64 + 0.5) * radius;
        let d = (p - centre).norm_squared();
        let e = best.entry(k).or_insert((d, i as u32));
        if d < e.0 {
            *e = (d, i as u32);
        }
    }
    let mut centres: Vec<u32> = best.values().map(|&(_, i)| i).collect();

    // Neighbour grid, cells a hair larger than the radius so that 27 cells surely hold every
    // particle within `radius` despite rounding.
    let size = radius * (1.0 + 1e-9);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, p) in rest.iter().enumerate() {
        grid.entry(cell_of(p, size)).or_default().push(i as u32);
    }
    let within = |c: u32| -> Vec<u32> {
        let pc = rest[c as usize];
        let k = cell_of(&pc, size);
        let mut out = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        out.extend(
                            list.iter()
                                .copied()
                                .filter(|&j| (rest[j as usize] - pc).norm() <= radius),
                        );
                    }
                }
            }
        }
        out.sort_unstable();
        out
    };

    let mut lists: Vec<Vec<u32>> = centres.iter().map(|&c| within(c)).collect();
    // Coverage: a particle not within `radius` of any centre becomes a centre.
    let mut covered = vec![false; n];
    for l in &lists {
        for &j in l {
            covered[j as usize] = true;
        }
    }
    for i in 0..n {
        if !covered[i] {
            let l = within(i as u32);
            for &j in &l {
                covered[j as usize] = true;
            }
            centres.push(i as u32);
            lists.push(l);
        }
    }

    // Growth: a cluster spanning fewer directions than the body (and `need`) takes the nearest
    // particles, all ties included, up to the first radius where it does.
    centres
        .into_iter()
        .zip(lists)
        .map(|(c, list)| {
            let cm = cluster_rest(rest, mass, &list, c, radius).rest_cm;
            if list.len() > need && rank_of(&moment(rest, mass, &list, &cm)) >= need {
                return (c, radius, list);
            }
            let pc = rest[c as usize];
            let mut order: Vec<(f64, u32)> = (0..n as u32)
                .map(|j| ((rest[j as usize] - pc).norm(), j))
                .collect();
            order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut r_c = order[n - 1].0;
            for k in (need + 1).max(list.len())..=n {
                let trial: Vec<u32> = order[..k].iter().map(|&(_, j)| j).collect();
                let cm = cluster_rest(rest, mass, &trial, c, radius).rest_cm;
                if rank_of(&moment(rest, mass, &trial, &cm)) >= need {
                    r_c = order[k - 1].0;
                    break;
                }
            }
            let mut grown: Vec<u32> = order
                .iter()
                .take_while(|&&(d, _)| d <= r_c)
                .map(|&(_, j)| j)
                .collect();
            grown.sort_unstable();
            (c, r_c.max(radius), grown)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: f64 = 0.01;

    /// A bar of nx × ny × nz particles, spacing H; in 2D (`dim = 2`) nx × nz in the x–z plane.
    fn bar(nx: usize, ny: usize, nz: usize, dim: usize) -> Vec<Vector3<f64>> {
        let ny = if dim == 2 { 1 } else { ny };
        let mut p = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    p.push(Vector3::new(i as f64 * H, j as f64 * H, k as f64 * H));
                }
            }
        }
        p
    }

    /// Slightly uneven masses, so mass weighting matters.
    fn masses(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 1e-3 * (1.0 + 0.1 * (i % 3) as f64))
            .collect()
    }

    fn params(radius: Option<f64>) -> MsmParams {
        MsmParams {
            alpha: 0.5,
            cluster_radius: radius,
            linear_beta: 0.0,
            damping: 0.0,
        }
    }

    fn body(rest: &[Vector3<f64>], p: &MsmParams, dim: usize) -> ShapeMatching {
        let n = rest.len();
        ShapeMatching::new(rest.to_vec(), masses(n), vec![false; n], p, dim)
    }

    fn apply(iso: &Isometry3<f64>, p: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        p.iter().map(|q| (iso * Point3::from(*q)).coords).collect()
    }

    fn length(rest: &[Vector3<f64>]) -> f64 {
        let (lo, hi) = rest.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        (hi - lo).norm()
    }

    /// RMS distance between x and the best-fit rigid image of the rest shape.
    fn rms_from_rigid(sm: &ShapeMatching, x: &[Vector3<f64>]) -> f64 {
        let fit = apply(&sm.best_fit(x), sm.rest());
        let s: f64 = x
            .iter()
            .zip(&fit)
            .map(|(a, b)| (a - b).norm_squared())
            .sum();
        (s / x.len() as f64).sqrt()
    }

    /// A strong nonlinear deformation: twist about x, bend, shear and jitter.
    fn deform(rest: &[Vector3<f64>], dim: usize) -> Vec<Vector3<f64>> {
        rest.iter()
            .enumerate()
            .map(|(i, p)| {
                let t = 8.0 * p.x; // up to ~1.5 rad along the bar
                let jitter = 0.3 * H * ((i as f64 * 1.7).sin());
                if dim == 2 {
                    Vector3::new(
                        p.x + 0.5 * p.z + jitter,
                        0.0,
                        p.z + 3.0 * p.x * p.x - jitter,
                    )
                } else {
                    let (s, c) = t.sin_cos();
                    Vector3::new(
                        p.x + 0.5 * p.z + jitter,
                        c * p.y - s * p.z,
                        s * p.y + c * p.z + 3.0 * p.x * p.x - jitter,
                    )
                }
            })
            .collect()
    }

    fn rigid_iso(dim: usize) -> Isometry3<f64> {
        let axis = if dim == 2 {
            Vector3::y()
        } else {
            Vector3::new(0.3, -0.5, 0.8)
        };
        let t = Vector3::new(0.7, if dim == 2 { 0.0 } else { -0.2 }, 1.1);
        Isometry3::new(t, axis.normalize() * 2.4)
    }

    #[test]
    fn rigid_motion_is_a_fixed_point() {
        for dim in [2, 3] {
            let rest = bar(20, 4, 2, dim);
            let l = length(&rest);
            for radius in [None, Some(3.0 * H)] {
                for beta in [0.0, 0.6] {
                    let p = MsmParams {
                        linear_beta: beta,
                        ..params(radius)
                    };
                    let sm = body(&rest, &p, dim);
                    let iso = rigid_iso(dim);
                    let x = apply(&iso, &rest);
                    let mut g = vec![Vector3::zeros(); x.len()];
                    sm.goals(&x, &p, &mut g);
                    for (gi, xi) in g.iter().zip(&x) {
                        assert!(
                            (gi - xi).norm() < 1e-13 * l,
                            "dim {dim} {radius:?} β {beta}"
                        );
                    }
                    // The frame is recovered.
                    let fit = sm.best_fit(&x);
                    assert!((fit.translation.vector - iso.translation.vector).norm() < 1e-13);
                    assert!(fit.rotation.angle_to(&iso.rotation) < 1e-13);
                    // One step from rest with zero velocity stays put.
                    let mut sm = sm;
                    let (mut xs, mut u) = (x.clone(), vec![Vector3::zeros(); x.len()]);
                    let f = vec![Vector3::zeros(); x.len()];
                    sm.step(&mut xs, &mut u, &f, &iso, 1e-3, &p);
                    for (a, b) in xs.iter().zip(&x) {
                        assert!((a - b).norm() < 1e-13 * l);
                    }
                }
            }
        }
    }

    /// Kick one end, bend the bar, release: it returns to a rigid image of its rest shape.
    fn returns_to_rest(radius: Option<f64>, dim: usize) {
        let rest = bar(20, 4, 2, dim);
        let l = length(&rest);
        let p = MsmParams {
            alpha: 0.3,
            damping: 40.0,
            ..params(radius)
        };
        let mut sm = body(&rest, &p, dim);
        let n = rest.len();
        let mut x: Vec<Vector3<f64>> = rest
            .iter()
            .map(|q| q + Vector3::new(0.0, 0.0, 0.5 * (q.x / l).powi(2) * l * 0.3))
            .collect();
        let mut u = vec![Vector3::zeros(); n];
        for (ui, q) in u.iter_mut().zip(&rest) {
            if q.x > 15.0 * H {
                *ui = Vector3::new(0.0, 0.0, 0.02);
            }
        }
        let start = rms_from_rigid(&sm, &x);
        assert!(start > 1e-3 * l, "the push deforms the bar: {start}");
        let f = vec![Vector3::zeros(); n];
        let frame = Isometry3::identity();
        for _ in 0..4000 {
            sm.step(&mut x, &mut u, &f, &frame, 1e-3, &p);
        }
        let end = rms_from_rigid(&sm, &x);
        assert!(
            end < 1e-6 * l,
            "{radius:?} dim {dim}: rms {end:e} vs length {l}"
        );
    }

    #[test]
    fn pushed_bar_returns_to_rest_shape_one_cluster() {
        returns_to_rest(None, 3);
        returns_to_rest(None, 2);
    }

    #[test]
    fn pushed_bar_returns_to_rest_shape_overlapping_clusters() {
        returns_to_rest(Some(3.0 * H), 3);
        returns_to_rest(Some(3.0 * H), 2);
    }

    #[test]
    fn goals_preserve_rest_distances_within_each_cluster() {
        for dim in [2, 3] {
            let rest = bar(20, 4, 2, dim);
            let x = deform(&rest, dim);
            for radius in [None, Some(3.0 * H)] {
                let p = params(radius);
                let sm = body(&rest, &p, dim);
                assert!(
                    rms_from_rigid(&sm, &x) > 0.05 * length(&rest),
                    "strongly deformed"
                );
                for c in 0..sm.cluster_count() {
                    let fit = sm.cluster_fit(&x, &p, c);
                    let m = sm.cluster_members(c);
                    let rest_cm = sm.clusters[c].rest_cm;
                    let g: Vec<Vector3<f64>> = m
                        .iter()
                        .map(|&i| fit.matrix * (rest[i as usize] - rest_cm) + fit.centre)
                        .collect();
                    for a in 0..m.len() {
                        for b in a + 1..m.len() {
                            let d0 = (rest[m[a] as usize] - rest[m[b] as usize]).norm();
                            let d = (g[a] - g[b]).norm();
                            assert!(
                                (d - d0).abs() <= 1e-12 * d0,
                                "dim {dim} cluster {c}: {d} vs {d0}"
                            );
                        }
                    }
                }
                if radius.is_none() {
                    // The public goals of the single cluster are those same rigid goals.
                    let mut g = vec![Vector3::zeros(); x.len()];
                    sm.goals(&x, &p, &mut g);
                    for i in 0..x.len() {
                        for j in i + 1..x.len() {
                            let d0 = (rest[i] - rest[j]).norm();
                            assert!(((g[i] - g[j]).norm() - d0).abs() <= 1e-12 * d0);
                        }
                    }
                }
            }
        }
    }

    fn check_membership(sm: &ShapeMatching, rest: &[Vector3<f64>], dim: usize, radius: f64) {
        let n = rest.len();
        let mut seen = vec![0usize; n];
        for c in 0..sm.cluster_count() {
            let centre = rest[sm.cluster_centre(c) as usize];
            let r_c = sm.cluster_radius(c);
            assert!(r_c >= radius);
            let m = sm.cluster_members(c);
            assert!(m.windows(2).all(|w| w[0] < w[1]), "sorted, no duplicates");
            assert!(m.contains(&sm.cluster_centre(c)));
            for i in 0..n {
                let inside = (rest[i] - centre).norm() <= r_c;
                assert_eq!(
                    m.binary_search(&(i as u32)).is_ok(),
                    inside,
                    "cluster {c} particle {i}"
                );
            }
            for &i in m {
                seen[i as usize] += 1;
            }
            // Valid: enough members spanning the plane / space.
            assert!(m.len() > dim);
            let cm = sm.clusters[c].rest_cm;
            assert_eq!(rank_of(&moment(rest, sm.mass(), m, &cm)), dim);
        }
        assert!(seen.iter().all(|&k| k >= 1), "every particle in a cluster");
    }

    #[test]
    fn membership_is_symmetric_and_covers_every_particle() {
        for dim in [2, 3] {
            let rest = bar(20, 4, 2, dim);
            for r in [3.0 * H, 1.5 * H, 1.01 * H, 0.5 * H] {
                let sm = body(&rest, &params(Some(r)), dim);
                assert!(sm.cluster_count() > 1);
                check_membership(&sm, &rest, dim, r);
            }
            // A radius below the spacing leaves singletons: they are grown.
            let sm = body(&rest, &params(Some(0.5 * H)), dim);
            assert!((0..sm.cluster_count()).all(|c| sm.cluster_radius(c) > 0.5 * H));
            // Irregular cloud.
            let cloud: Vec<Vector3<f64>> = (0..300)
                .map(|i| {
                    let f = i as f64;
                    let y = if dim == 2 {
                        0.0
                    } else {
                        (f * 0.618).fract() * 0.05
                    };
                    Vector3::new((f * 0.754).fract() * 0.1, y, (f * 0.569).fract() * 0.07)
                })
                .collect();
            let r = 0.012;
            let sm = body(&cloud, &params(Some(r)), dim);
            check_membership(&sm, &cloud, dim, r);
        }
    }

    #[test]
    fn planar_body_rotates_about_y_only_and_y_stays_zero() {
        let rest = bar(20, 1, 4, 2);
        let n = rest.len();
        for radius in [None, Some(3.0 * H)] {
            for beta in [0.0, 0.5] {
                let p = MsmParams {
                    linear_beta: beta,
                    damping: 5.0,
                    ..params(radius)
                };
                let mut sm = body(&rest, &p, 2);
                let x = apply(&rigid_iso(2), &deform(&rest, 2));
                for c in 0..sm.cluster_count() {
                    let m = sm.cluster_fit(&x, &p, c).matrix;
                    for (a, b) in [(0, 1), (1, 0), (1, 2), (2, 1)] {
                        assert_eq!(m[(a, b)], 0.0);
                    }
                    assert_eq!(m[(1, 1)], 1.0);
                    if beta == 0.0 {
                        assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14);
                        assert!((m.determinant() - 1.0).abs() < 1e-14);
                    }
                }
                let fit = sm.best_fit(&x);
                let axis = fit.rotation.axis().unwrap();
                assert!(axis.x == 0.0 && axis.z == 0.0, "rotation about y: {axis:?}");
                // Many steps under in-plane forces (and a y force, which 2D drops).
                let (mut xs, mut u) = (x.clone(), vec![Vector3::zeros(); n]);
                let f: Vec<Vector3<f64>> = (0..n)
                    .map(|i| Vector3::new(1e-3 * (i as f64).sin(), 0.0, -9.81e-3))
                    .collect();
                let frame = rigid_iso(2);
                for step in 0..300 {
                    let mut fy = f.clone();
                    if step % 2 == 0 {
                        fy.iter_mut().for_each(|v| v.y = 1.0);
                    }
                    sm.step(&mut xs, &mut u, &fy, &frame, 1e-3, &p);
                    assert!(xs.iter().chain(&u).all(|v| v.y == 0.0));
                    let mut g = vec![Vector3::zeros(); n];
                    sm.goals(&xs, &p, &mut g);
                    assert!(g.iter().all(|v| v.y == 0.0));
                }
            }
        }
    }

    #[test]
    fn pinned_particles_follow_the_frame_exactly() {
        let rest = bar(20, 4, 2, 3);
        let n = rest.len();
        let pinned: Vec<bool> = rest.iter().map(|q| q.x < 1.5 * H).collect();
        let p = MsmParams {
            damping: 10.0,
            ..params(Some(3.0 * H))
        };
        let mut sm = ShapeMatching::new(rest.clone(), masses(n), pinned.clone(), &p, 3);
        let (mut x, mut u) = (rest.clone(), vec![Vector3::zeros(); n]);
        let f = vec![Vector3::new(0.0, 0.0, -1e-2); n];
        let dt = 1e-3;
        let mut prev = Isometry3::identity();
        for k in 1..=500 {
            let t = k as f64 * dt;
            let frame = Isometry3::new(
                Vector3::new(0.1 * t, 0.05 * (3.0 * t).sin(), 0.0),
                Vector3::new(0.0, 2.0 * t, 0.5 * t),
            );
            sm.step(&mut x, &mut u, &f, &frame, dt, &p);
            for i in (0..n).filter(|&i| pinned[i]) {
                let want = (frame * Point3::from(rest[i])).coords;
                let was = (prev * Point3::from(rest[i])).coords;
                assert_eq!(x[i], want, "pinned particle {i} at step {k}");
                assert_eq!(u[i], (want - was) / dt);
            }
            prev = frame;
        }
    }

    #[test]
    fn cantilever_bends_under_load_and_settles() {
        let rest = bar(20, 4, 2, 3);
        let n = rest.len();
        let pinned: Vec<bool> = rest.iter().map(|q| q.x < 1.5 * H).collect();
        let tip: Vec<usize> = (0..n).filter(|&i| rest[i].x > 18.5 * H).collect();
        let tip_z = |x: &[Vector3<f64>]| {
            tip.iter().map(|&i| x[i].z - rest[i].z).sum::<f64>() / tip.len() as f64
        };
        for radius in [None, Some(3.0 * H)] {
            let p = MsmParams {
                alpha: 0.2,
                damping: 20.0,
                ..params(radius)
            };
            let mass = masses(n);
            let mut sm = ShapeMatching::new(rest.clone(), mass.clone(), pinned.clone(), &p, 3);
            let (mut x, mut u) = (rest.clone(), vec![Vector3::zeros(); n]);
            let f: Vec<Vector3<f64>> = mass
                .iter()
                .map(|m| Vector3::new(0.0, 0.0, -9.81 * m))
                .collect();
            let frame = Isometry3::identity();
            let dt = 1e-3;
            let mut history = Vec::new();
            for _ in 0..6000 {
                sm.step(&mut x, &mut u, &f, &frame, dt, &p);
                history.push(tip_z(&x));
                assert!(x.iter().all(|v| v.iter().all(|c| c.is_finite())));
            }
            let end = *history.last().unwrap();
            assert!(end < -1e-4, "{radius:?}: tip moves down, {end}");
            assert!(end > -length(&rest), "{radius:?}: bounded, {end}");
            let late = &history[history.len() - 500..];
            let (lo, hi) = late
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            assert!(
                hi - lo < 1e-3 * end.abs(),
                "{radius:?}: settled, range {} of {end}",
                hi - lo
            );
            let vmax = u.iter().map(|v| v.norm()).fold(0.0, f64::max);
            assert!(vmax < 1e-4, "{radius:?}: at rest, |u| {vmax}");
        }
    }

    #[test]
    fn linear_modes_follow_a_stretch_preserving_volume() {
        let s: f64 = 1.3;
        for dim in [2, 3] {
            let rest = bar(20, 4, 2, dim);
            for radius in [None, Some(3.0 * H)] {
                for beta in [0.0, 0.5, 1.0] {
                    let p = MsmParams {
                        linear_beta: beta,
                        ..params(radius)
                    };
                    // Uniform masses: the box is symmetric, so R = I for a stretch along x.
                    let n = rest.len();
                    let sm =
                        ShapeMatching::new(rest.clone(), vec![1e-3; n], vec![false; n], &p, dim);
                    let x: Vec<Vector3<f64>> = rest
                        .iter()
                        .map(|q| Vector3::new(q.x * s, q.y, q.z))
                        .collect();
                    // det-normalised stretch: diag(s, 1, 1) / s^(1/d), blended with R = I.
                    let d = dim as f64;
                    let along = beta * s.powf(1.0 - 1.0 / d) + 1.0 - beta;
                    let across = beta * s.powf(-1.0 / d) + 1.0 - beta;
                    let want = Matrix3::from_diagonal(&Vector3::new(
                        along,
                        if dim == 2 { 1.0 } else { across },
                        across,
                    ));
                    // A clipped cluster (at an end or edge) is not symmetric, so its R is not I;
                    // with β = 1 its matrix is the normalised stretch all the same.
                    for c in (0..sm.cluster_count()).filter(|_| radius.is_none() || beta == 1.0) {
                        let m = sm.cluster_fit(&x, &p, c).matrix;
                        assert!(
                            (m - want).norm() < 1e-12,
                            "dim {dim} β {beta} cluster {c}: {m}"
                        );
                    }
                    if beta == 1.0 {
                        assert!((want.determinant() - 1.0).abs() < 1e-12);
                    }
                    if radius.is_none() {
                        let mut g = vec![Vector3::zeros(); x.len()];
                        sm.goals(&x, &p, &mut g);
                        let ext = |v: &[Vector3<f64>]| {
                            v.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max)
                                - v.iter().map(|q| q.x).fold(f64::INFINITY, f64::min)
                        };
                        let ratio = ext(&g) / ext(&rest);
                        assert!((ratio - along).abs() < 1e-12);
                        if beta > 0.0 {
                            assert!(
                                ratio > 1.0 && ratio < s,
                                "follows the stretch partly: {ratio}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn damping_removes_only_non_rigid_velocity() {
        for dim in [2, 3] {
            let rest = bar(20, 4, 2, dim);
            let n = rest.len();
            let sm = body(&rest, &params(Some(3.0 * H)), dim);
            let x = deform(&rest, dim);
            let omega = if dim == 2 {
                Vector3::new(0.0, 1.5, 0.0)
            } else {
                Vector3::new(0.4, 1.5, -0.7)
            };
            let v0 = Vector3::new(0.3, if dim == 2 { 0.0 } else { -0.1 }, 0.2);
            let cm = x
                .iter()
                .zip(sm.mass())
                .map(|(p, m)| p * *m)
                .sum::<Vector3<f64>>()
                / sm.body.mass;
            let rigid: Vec<Vector3<f64>> = x.iter().map(|p| v0 + omega.cross(&(p - cm))).collect();
            // Rigid velocities are untouched, even by full damping.
            let mut u = rigid.clone();
            sm.damp(&x, &mut u, 1.0);
            for (a, b) in u.iter().zip(&rigid) {
                assert!((a - b).norm() < 1e-12, "dim {dim}: {}", (a - b).norm());
            }
            // Added wiggles are removed by full damping and halved by k = 0.5.
            let wiggle: Vec<Vector3<f64>> = (0..n)
                .map(|i| {
                    let w = 0.05 * (i as f64 * 0.9).sin();
                    Vector3::new(w, if dim == 2 { 0.0 } else { -w }, 2.0 * w)
                })
                .collect();
            let mut u: Vec<Vector3<f64>> = rigid.iter().zip(&wiggle).map(|(a, b)| a + b).collect();
            let mut u_half = u.clone();
            sm.damp(&x, &mut u, 1.0);
            sm.damp(&x, &mut u_half, 0.5);
            let fitted = u.clone();
            for i in 0..n {
                let rel_full = wiggle[i] + rigid[i] - fitted[i];
                assert!((u_half[i] - (fitted[i] + rel_full * 0.5)).norm() < 1e-12);
            }
            // The fitted field is rigid: applying it again changes nothing.
            let mut again = fitted.clone();
            sm.damp(&x, &mut again, 1.0);
            for (a, b) in again.iter().zip(&fitted) {
                assert!((a - b).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn damping_of_a_pinned_body_is_relative_to_the_frame() {
        let rest = bar(20, 4, 2, 3);
        let n = rest.len();
        let pinned: Vec<bool> = rest.iter().map(|q| q.x < 1.5 * H).collect();
        let sm = ShapeMatching::new(rest.clone(), masses(n), pinned.clone(), &params(None), 3);
        let x = deform(&rest, 3);
        let (v0, omega, o) = (
            Vector3::new(0.1, 0.2, -0.3),
            Vector3::new(0.0, 3.0, 1.0),
            Vector3::new(0.0, 0.015, 0.005),
        );
        let frame: Vec<Vector3<f64>> = x.iter().map(|p| v0 + omega.cross(&(p - o))).collect();
        // The free part sways about the hub: relative to the frame that is all deformation.
        let mut u: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                frame[i]
                    + if pinned[i] {
                        Vector3::zeros()
                    } else {
                        Vector3::new(0.0, 0.0, -2.0 * x[i].x)
                    }
            })
            .collect();
        sm.damp(&x, &mut u, 1.0);
        for i in 0..n {
            assert!((u[i] - frame[i]).norm() < 1e-12, "particle {i}");
        }
    }

    #[test]
    fn results_are_bit_identical_across_thread_counts() {
        let rest = bar(30, 6, 4, 3);
        let n = rest.len();
        let p = MsmParams {
            linear_beta: 0.3,
            damping: 5.0,
            ..params(Some(2.5 * H))
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut sm = body(&rest, &p, 3);
                let mut x = deform(&rest, 3);
                let mut u = vec![Vector3::new(0.0, 0.0, 0.1); n];
                let f = vec![Vector3::new(0.0, 0.0, -1e-2); n];
                for _ in 0..50 {
                    sm.step(&mut x, &mut u, &f, &Isometry3::identity(), 1e-3, &p);
                }
                (x, u)
            })
        };
        let one = run(1);
        for t in [2, 4, 7] {
            assert!(one == run(t), "{t} threads");
        }
    }

    #[test]
    fn degenerate_shapes_give_finite_results() {
        let p = MsmParams {
            linear_beta: 0.5,
            ..params(None)
        };
        // A single-layer sheet and a line in 3D, a line in 2D.
        let sheet = bar(10, 5, 1, 3);
        let line3: Vec<Vector3<f64>> = (0..10)
            .map(|i| Vector3::new(i as f64 * H, 0.0, 0.0))
            .collect();
        let line2 = line3.clone();
        for (rest, dim) in [(&sheet, 3), (&line3, 3), (&line2, 2)] {
            for radius in [None, Some(2.0 * H)] {
                let p = MsmParams {
                    cluster_radius: radius,
                    ..p.clone()
                };
                let sm = body(rest, &p, dim);
                let n = rest.len();
                // Zero deformation: goals are the rest positions.
                let mut g = vec![Vector3::zeros(); n];
                sm.goals(rest, &p, &mut g);
                for (a, b) in g.iter().zip(rest.iter()) {
                    assert!((a - b).norm() < 1e-13, "{dim}D {radius:?}");
                }
                // Everything collapsed onto one point, and a deformed state.
                for x in [vec![Vector3::new(1.0, 0.0, 2.0); n], deform(rest, dim)] {
                    sm.goals(&x, &p, &mut g);
                    assert!(g.iter().all(|v| v.iter().all(|c| c.is_finite())));
                    let fit = sm.best_fit(&x);
                    assert!(fit.translation.vector.iter().all(|c| c.is_finite()));
                    assert!(fit.rotation.coords.iter().all(|c| c.is_finite()));
                }
            }
        }
        // The sheet's rigid motion is still a fixed point.
        let sm = body(&sheet, &p, 3);
        let x = apply(&rigid_iso(3), &sheet);
        let mut g = vec![Vector3::zeros(); x.len()];
        sm.goals(&x, &p, &mut g);
        assert!(g.iter().zip(&x).all(|(a, b)| (a - b).norm() < 1e-13));
    }

    #[test]
    fn rotation_is_the_nearest_rotation() {
        // Reflection in A_pq: the result is still a proper rotation.
        let a = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, -0.5));
        let r = rotation(&a, 3);
        // Singular values (2, 1, 0.5) with U Vᵀ = diag(1, 1, −1): flipping the smallest gives I.
        assert!((r - Matrix3::identity()).norm() < 1e-14, "{r}");
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        // And it maximises tr(Rᵀ A) over rotations (a 3D rotated, skewed input too).
        let skew = Rotation3::from_euler_angles(0.4, -1.1, 2.0).matrix()
            * Matrix3::new(1.0, 0.3, 0.1, 0.2, 0.8, -0.4, 0.0, 0.1, -0.6);
        for a in [a, skew] {
            let r = rotation(&a, 3);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            let best = (r.transpose() * a).trace();
            for k in 0..400 {
                let axis = Vector3::new((k as f64 * 0.37).sin(), (k as f64 * 0.73).cos(), 0.5);
                let q = Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(axis),
                    k as f64 * 0.05,
                );
                // Small perturbations of R too: R is a local (and global) maximum.
                let near = r * Rotation3::from_scaled_axis(axis * 1e-3).matrix();
                assert!((q.matrix().transpose() * a).trace() <= best + 1e-12);
                assert!((near.transpose() * a).trace() <= best + 1e-12);
            }
        }
        // Zero and non-finite input: identity.
        assert_eq!(rotation(&Matrix3::zeros(), 3), Matrix3::identity());
        assert_eq!(rotation(&Matrix3::zeros(), 2), Matrix3::identity());
        assert_eq!(rotation(&Matrix3::repeat(f64::NAN), 3), Matrix3::identity());
    }

    #[test]
    fn invalid_input_is_rejected() {
        let rest = bar(4, 2, 2, 3);
        let n = rest.len();
        let ok = params(None);
        let try_new =
            |rest: Vec<Vector3<f64>>, mass: Vec<f64>, pinned: Vec<bool>, p: &MsmParams, dim| {
                ShapeMatching::try_new(rest, mass, pinned, p, dim).map(|_| ())
            };
        assert!(try_new(rest.clone(), masses(n), vec![false; n], &ok, 3).is_ok());
        assert_eq!(
            try_new(rest.clone(), masses(n), vec![false; n], &ok, 4),
            Err(MsmError::Dim(4))
        );
        assert_eq!(
            try_new(vec![], vec![], vec![], &ok, 3),
            Err(MsmError::Empty)
        );
        assert!(matches!(
            try_new(rest.clone(), masses(n - 1), vec![false; n], &ok, 3),
            Err(MsmError::Length { what: "mass", .. })
        ));
        let mut m = masses(n);
        m[2] = 0.0;
        assert!(matches!(
            try_new(rest.clone(), m, vec![false; n], &ok, 3),
            Err(MsmError::Mass { index: 2, .. })
        ));
        // 3D rest (y ≠ 0) given as 2D.
        assert!(matches!(
            try_new(rest.clone(), masses(n), vec![false; n], &ok, 2),
            Err(MsmError::NotPlanar { .. })
        ));
        for bad in [
            MsmParams {
                alpha: 0.0,
                ..ok.clone()
            },
            MsmParams {
                alpha: 1.5,
                ..ok.clone()
            },
            MsmParams {
                cluster_radius: Some(0.0),
                ..ok.clone()
            },
            MsmParams {
                linear_beta: -0.1,
                ..ok.clone()
            },
            MsmParams {
                damping: f64::NAN,
                ..ok.clone()
            },
        ] {
            assert!(matches!(
                try_new(rest.clone(), masses(n), vec![false; n], &bad, 3),
                Err(MsmError::Param { .. })
            ));
        }
    }
}
