//! Integration tests: one binary, a module per area. Physics tests compare against published or
//! analytic references (their copies in the repository); tolerances come from the references, not
//! from today's output. Run in release (`[profile.test] opt-level = 3`).

mod any_spacing;
mod bodies;
mod cylinder;
mod dfsph;
mod docs;
mod fluid_core;
mod imports;
mod netns;
mod node_args;
mod node_bag;
mod node_dds;
mod node_foxglove;
mod node_inputs;
mod node_services;
mod paper_scenes;
mod probes;
mod render;
mod robot;
mod robot_scenes;
mod ros_package;
mod shifting;
mod state_hashes;
mod sweep;
mod thin_bodies;
mod turbulence;
mod util;
