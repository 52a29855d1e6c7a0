//! The solids as the pressure solve sees them: where every boundary particle ends the step, and
//! which of them the pressure moves within it (shape-matched particles, released rigid bodies).
//! Empty while no body moves: the solve then predicts the fluid against the walls where they are.

use super::super::bodies::Bodies;
use super::super::body::BodyKind;
use super::super::boundary::Boundary;
use super::super::{Real, Vect};
use super::deformable_coupling::Movable;
use super::rigid_coupling::RigidMover;
use rayon::prelude::*;

#[derive(Debug, Default)]
pub struct CoupledSolids<const D: usize> {
    /// Boundary positions at the end of the step, `x_b + v_b Δt`, where PCISPH's predicted
    /// fluid positions meet the walls (the movers' particles: where the pressure moves them);
    /// empty while no body moves.
    pub x_pred: Vec<Vect<D>>,
    /// Shape-matched particles, which PCISPH moves with its pressure (see
    /// `Bodies::deformable_predictions`).
    pub movable: Vec<Movable<D>>,
    /// Released dynamic rigid bodies, which PCISPH moves with its pressure (see
    /// `rigid_coupling`).
    pub rigid: Vec<RigidMover<D>>,
    /// The scene has a dynamic or shape-matched body (held or released): solids that answer
    /// the pressure within the solve.
    pub responsive: bool,
}

impl<const D: usize> CoupledSolids<D> {
    /// The bodies' motion over the step from t to t + dt, from the particles they placed in
    /// `walls`: the predicted positions and the movers. `depth`: depth_2d in 2D, else 1.
    pub fn predict(
        &mut self,
        bodies: &Bodies,
        walls: &Boundary<D>,
        gravity: &Vect<D>,
        (t, dt): (f64, Real),
        depth: f64,
    ) {
        let (x, v) = (&walls.x, &walls.v);
        self.x_pred.resize(x.len(), Vect::zeros());
        self.x_pred
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, y)| *y = x[b] + v[b] * dt);
        bodies.deformable_predictions(walls, gravity, dt as f64, depth, &mut self.movable);
        bodies.rigid_predictions(gravity, t, dt as f64, depth, &mut self.rigid);
        self.responsive = bodies.list.iter().any(|b| b.kind != BodyKind::Kinematic);
    }

    /// No body moves this step (every body is kinematic and still).
    pub fn clear(&mut self) {
        self.x_pred.clear();
        self.movable.clear();
        self.rigid.clear();
        self.responsive = false;
    }
}
