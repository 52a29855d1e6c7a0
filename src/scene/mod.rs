//! Scenes: YAML files parsed into typed, validated configuration, then built into a `World`.
//! Raw values (scene file, later command-line overrides) never reach the solver.

pub mod bodies;
pub mod build;
pub mod config;
pub mod embedded;
pub mod placement;

pub use bodies::planar;
pub use build::{build, build_dim, build_dim as build_dim_pub, AnyWorld};
pub use config::{Scene, SceneError};
