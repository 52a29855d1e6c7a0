//! The ROS 2 layer: a thin translation between the world and the DDS graph, pure Rust. Nothing
//! here reaches into solver internals; the physics never sees a message.
//!
//! Flow: [`args::parse_command_line`] (raw argv → [`args::Command`]) → [`NodeConfig::from_ros_args`]
//! (params files and `-p` resolved for this node's name and namespace, typed and validated against
//! [`param_table::PARAMS`], each row a [`param_spec::ParamSpec`]) → [`node::run`]: [`bridge`] (DDS entities), [`inputs`] (command rules),
//! [`cloud`] and [`msgs`] (what goes on the wire), [`names`] (`~/x`, remaps).

pub mod args;
pub mod bridge;
pub mod cloud;
pub mod foxglove;
pub mod inputs;
pub mod lowpass;
pub mod msgs;
pub mod names;
pub mod node;
pub mod param_spec;
pub mod param_table;
pub mod params;
pub mod record;
pub mod replay;

pub use args::{parse_command_line, ArgsError, Command, LogLevel, Remap, RosArgs};
pub use param_table::{
    from_command_line, help_text, ConfigError, Invocation, NodeConfig, ParamEntry, ParamSpec,
    ParamType, Reliability,
};
pub use params::{ParamValue, ParamsError, ParamsFile, Source};
