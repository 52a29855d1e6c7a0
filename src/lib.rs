//! fluid-node: a particle fluid (PCISPH, Solenthaler & Pajarola 2009) for robots to interact with,
//! after Shao, Zhou, Zhang & Wu, "Synthesizing Solid-induced Turbulence for Particle-based Fluids".
//!
//! - [`sim`]: the physics, a library with no ROS and no I/O.
//! - [`scene`]: scene files → typed, validated configuration → a `World`.
//! - [`analysis`]: measurements against references (dam break, hydrostatics), shared by the tests
//!   and `fluid_bench`.
//! - [`bag`]: rosbag2 bags in MCAP: recording, reading, recovery of killed recordings, info.
//! - [`render`]: PNG frames, contact sheets and side-by-side sheets of recorded bags.
//! - [`sweep`]: `fluid_bench sweep`, grids of case runs into a CSV and charts (a tool layer: files).

// Index loops over the const dimension D (`for k in 0..D`) read as the maths does.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod bag;
pub mod cases;
pub mod render;
pub mod robot;
pub mod ros;
pub mod scene;
pub mod sim;
pub mod sweep;
