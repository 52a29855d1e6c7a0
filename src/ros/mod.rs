//! The ROS side of the node, pure Rust: the command line (`--ros-args`), params YAML files, and the
//! one parameter table that drives validation, `--help` and the ROS parameter services.
//!
//! Flow: [`args::parse_command_line`] (raw argv → [`args::Command`]) → [`NodeConfig::from_ros_args`]
//! (params files and `-p` resolved for this node's name and namespace, typed and validated against
//! [`param_table::PARAMS`]) → the node.

pub mod args;
pub mod param_table;
pub mod params;

pub use args::{parse_command_line, ArgsError, Command, LogLevel, Remap, RosArgs};
pub use param_table::{
    from_command_line, help_text, ConfigError, Invocation, NodeConfig, ParamEntry, ParamSpec,
    ParamType, Reliability,
};
pub use params::{ParamValue, ParamsError, ParamsFile, Source};
