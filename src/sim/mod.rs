//! The physics: a library with no ROS, no files and no clocks in it. `World::step` reads as the
//! paper's pipeline (Shao et al., Fig. 2); each stage lives in a file named for it.

pub mod axes;
pub mod bodies;
pub mod body;
pub mod body_collision;
pub mod boundary;
pub mod density;
pub mod domain;
pub mod drive;
pub mod fluid;
pub mod geometry;
pub mod grid;
pub mod initial_pressure;
pub mod kernel;
pub mod lattice;
pub mod neighbourhood;
pub mod neighbours;
pub mod pairs;
pub mod params;
pub mod pressure;
pub mod probes;
pub mod reduce;
pub mod rig;
pub mod sampling;
pub mod shape_matching;
pub mod shifting;
pub mod stats;
pub mod timestep;
pub mod turbulence;
pub mod viscosity;
pub mod world;

/// Floating-point type of particle state. f32 halves memory traffic, which bounds SPH speed;
/// reductions (sums over particles) accumulate in f64.
pub type Real = f32;
/// A point or vector in the simulated space: (x, z) in 2D, (x, y, z) in 3D.
pub type Vect<const D: usize> = nalgebra::SVector<Real, D>;
/// A D×D matrix (the kernel gradient correction's B_i).
pub type Mat<const D: usize> = nalgebra::SMatrix<Real, D, D>;

pub use stats::StepStats;
pub use world::World;
