//! The command line as ROS users type it (docs.ros.org, "Passing ROS arguments to nodes via the
//! command-line"; rcl `arguments.c`):
//!
//! ```text
//! fluid_node [--ros-args (-p name:=value | --param name:=value | --params-file F
//!             | -r from:=to | --remap from:=to | -r node:from:=to | -r __node:=n | -r __ns:=/ns
//!             | --log-level L | --log-level name:=L)... [--]]...
//! fluid_node bag recover|info ...
//! fluid_node render ...
//! fluid_node -h | --help
//! ```
//!
//! This module only parses; params files are read and matched by [`crate::ros::params`], and the
//! values are typed and validated against the parameter table by [`crate::ros::NodeConfig`].

pub use crate::ros::names::Remap;
use crate::ros::names::{
    is_valid_fqn, is_valid_namespace, is_valid_node_name, is_valid_param_name, is_valid_topic,
};
use crate::ros::params::ParamValue;
use std::fmt;
use std::path::PathBuf;

/// The node's own name, a contract of its topics and parameters; `-r __node:=n` renames it.
pub const NODE_NAME: &str = "fluid_node";
/// The node's namespace unless `-r __ns:=/ns` is given.
pub const NAMESPACE: &str = "/";

/// What the command line asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Run the node with these ROS arguments.
    Run(RosArgs),
    /// `-h` / `--help`: print the help text and exit 0.
    Help,
    /// `fluid_node bag info|recover ...`: the words after `bag` (parsed by `main`, run by `bag`).
    Bag(Vec<String>),
    /// `fluid_node render ...`: the arguments after `render` (parsed by `main`, run by `render`).
    Render(Vec<String>),
}

/// A log severity as rcutils names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    Debug,
    Info,
    Warn,
    Error,
    Fatal,
}

impl LogLevel {
    /// Parses `debug|info|warn|error|fatal` (any case; `warning` too), as rcutils does.
    pub fn parse(s: &str) -> Option<LogLevel> {
        match s.to_ascii_lowercase().as_str() {
            "debug" => Some(LogLevel::Debug),
            "info" => Some(LogLevel::Info),
            "warn" | "warning" => Some(LogLevel::Warn),
            "error" => Some(LogLevel::Error),
            "fatal" => Some(LogLevel::Fatal),
            _ => None,
        }
    }
}

impl fmt::Display for LogLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LogLevel::Debug => "debug",
            LogLevel::Info => "info",
            LogLevel::Warn => "warn",
            LogLevel::Error => "error",
            LogLevel::Fatal => "fatal",
        })
    }
}

/// A `-p` rule: `name:=value` or node-scoped `node:name:=value`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamRule {
    /// The node the rule applies to; `None` = this node whatever its name.
    pub node: Option<String>,
    pub name: String,
    pub value: ParamValue,
}

/// Everything inside the `--ros-args` blocks, in command-line order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RosArgs {
    /// `-p` / `--param` rules in order (later ones win).
    pub params: Vec<ParamRule>,
    /// `--params-file` paths in order (later files win; `-p` wins over every file).
    pub params_files: Vec<PathBuf>,
    /// Topic and service remaps (`__node` / `__ns` are taken out into the fields below).
    pub remaps: Vec<Remap>,
    /// `-r __node:=n` (the last one wins).
    pub node_name: Option<String>,
    /// `-r __ns:=/ns` (the last one wins).
    pub namespace: Option<String>,
    /// `--log-level L`: the default logger level.
    pub log_level: Option<LogLevel>,
    /// `--log-level name:=L`: per-logger levels, in order.
    pub logger_levels: Vec<(String, LogLevel)>,
    /// Accepted rcl flags the node has no use for (`--enclave`, `--disable-rosout-logs`, ...),
    /// kept so that nothing is silently lost.
    pub ignored: Vec<String>,
}

impl RosArgs {
    /// The node name after `-r __node:=` ([`NODE_NAME`] by default).
    pub fn effective_node_name(&self) -> &str {
        self.node_name.as_deref().unwrap_or(NODE_NAME)
    }

    /// The namespace after `-r __ns:=` ([`NAMESPACE`] by default).
    pub fn effective_namespace(&self) -> &str {
        self.namespace.as_deref().unwrap_or(NAMESPACE)
    }

    /// The fully qualified node name, `/ns/node` (`/fluid_node` by default).
    pub fn fully_qualified_name(&self) -> String {
        let ns = self.effective_namespace().trim_end_matches('/');
        format!("{ns}/{}", self.effective_node_name())
    }

    /// Whether a node-scoped rule (`node:...`) applies to this node: the scope is compared with
    /// the node's original name ([`NODE_NAME`], as rcl does for remaps), its remapped name and its
    /// fully qualified name.
    pub fn scope_matches(&self, scope: &str) -> bool {
        scope == NODE_NAME
            || scope == self.effective_node_name()
            || scope == self.fully_qualified_name()
    }
}

/// A command line that cannot be parsed; every message names the offending argument.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArgsError {
    #[error("unknown argument '{0}' (ROS arguments go after --ros-args; see --help)")]
    Unknown(String),
    #[error("argument '{0}' outside --ros-args (write: fluid_node --ros-args -p {0})")]
    OutsideRosArgs(String),
    #[error("unknown ROS argument '{0}' after --ros-args (see --help)")]
    UnknownRos(String),
    #[error("'{flag}' needs a value ({expected})")]
    MissingValue {
        flag: String,
        expected: &'static str,
    },
    #[error("'{flag} {arg}': {message}")]
    Bad {
        flag: String,
        arg: String,
        message: String,
    },
}

fn bad(flag: &str, arg: &str, message: impl Into<String>) -> ArgsError {
    ArgsError::Bad {
        flag: flag.to_string(),
        arg: arg.to_string(),
        message: message.into(),
    }
}

/// Parses the arguments after the program name.
pub fn parse_command_line(argv: &[String]) -> Result<Command, ArgsError> {
    match argv.first().map(String::as_str) {
        Some("bag") => return Ok(Command::Bag(argv[1..].to_vec())),
        Some("render") => return Ok(Command::Render(argv[1..].to_vec())),
        _ => {}
    }
    let mut out = RosArgs::default();
    let mut in_ros = false;
    let mut i = 0;
    // The value after a flag, or an error naming the flag.
    let value_of = |i: usize, expected: &'static str| -> Result<&String, ArgsError> {
        argv.get(i + 1).ok_or_else(|| ArgsError::MissingValue {
            flag: argv[i].clone(),
            expected,
        })
    };
    while i < argv.len() {
        let a = argv[i].as_str();
        if !in_ros {
            match a {
                "--ros-args" => in_ros = true,
                "-h" | "--help" => return Ok(Command::Help),
                // rcl's deprecated bare `from:=to` remaps outside --ros-args are not accepted: say so.
                _ if a.contains(":=") => return Err(ArgsError::OutsideRosArgs(a.to_string())),
                _ => return Err(ArgsError::Unknown(a.to_string())),
            }
            i += 1;
            continue;
        }
        match a {
            "--ros-args" => {}
            "--" => in_ros = false,
            "-p" | "--param" => {
                let rule = value_of(i, "name:=value")?;
                out.params.push(parse_param_rule(a, rule)?);
                i += 1;
            }
            "--params-file" => {
                let f = value_of(i, "a params YAML file")?;
                if f.is_empty() {
                    return Err(bad(a, f, "empty file name"));
                }
                out.params_files.push(PathBuf::from(f));
                i += 1;
            }
            "-r" | "--remap" => {
                let rule = value_of(i, "from:=to")?;
                parse_remap_rule(a, rule, &mut out)?;
                i += 1;
            }
            "--log-level" => {
                let l = value_of(i, "a level: debug, info, warn, error or fatal")?;
                match l.split_once(":=") {
                    Some((name, level)) => {
                        let lv = LogLevel::parse(level).ok_or_else(|| {
                            bad(a, l, "level must be debug, info, warn, error or fatal")
                        })?;
                        if name.is_empty() {
                            return Err(bad(a, l, "empty logger name"));
                        }
                        out.logger_levels.push((name.to_string(), lv));
                    }
                    None => {
                        out.log_level = Some(LogLevel::parse(l).ok_or_else(|| {
                            bad(a, l, "level must be debug, info, warn, error or fatal")
                        })?);
                    }
                }
                i += 1;
            }
            "-e" | "--enclave" | "--log-config-file" | "--log-file-name" => {
                let v = value_of(i, "a value")?;
                out.ignored.push(format!("{a} {v}"));
                i += 1;
            }
            "--enable-rosout-logs"
            | "--disable-rosout-logs"
            | "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs" => out.ignored.push(a.to_string()),
            _ => return Err(ArgsError::UnknownRos(a.to_string())),
        }
        i += 1;
    }
    Ok(Command::Run(out))
}

/// `name:=value` or `node:name:=value`; the value is typed as YAML.
fn parse_param_rule(flag: &str, rule: &str) -> Result<ParamRule, ArgsError> {
    let (lhs, value) = rule
        .split_once(":=")
        .ok_or_else(|| bad(flag, rule, "expected name:=value"))?;
    // `node:name` (rcl's node-scoped parameter); a `:` cannot otherwise occur in a name.
    let (node, name) = match lhs.split_once(':') {
        Some((n, p)) => {
            if !is_valid_node_name(n) && !is_valid_fqn(n) {
                return Err(bad(flag, rule, format!("'{n}' is not a valid node name")));
            }
            (Some(n.to_string()), p)
        }
        None => (None, lhs),
    };
    if !is_valid_param_name(name) {
        return Err(bad(
            flag,
            rule,
            format!("'{name}' is not a valid parameter name"),
        ));
    }
    let value = ParamValue::from_yaml_text(value).map_err(|m| bad(flag, rule, m))?;
    Ok(ParamRule {
        node,
        name: name.to_string(),
        value,
    })
}

/// `from:=to`, `node:from:=to`, `__node:=n`, `__ns:=/ns` (also node-scoped).
fn parse_remap_rule(flag: &str, rule: &str, out: &mut RosArgs) -> Result<(), ArgsError> {
    let (lhs, to) = rule
        .split_once(":=")
        .ok_or_else(|| bad(flag, rule, "expected from:=to"))?;
    // A node scope is a `:` before the match part; topic names cannot contain `:`.
    let (node, from) = match lhs.split_once(':') {
        Some((n, f)) => {
            if !is_valid_node_name(n) {
                return Err(bad(flag, rule, format!("'{n}' is not a valid node name")));
            }
            (Some(n.to_string()), f)
        }
        None => (None, lhs),
    };
    let ours = node.as_deref().is_none_or(|n| n == NODE_NAME);
    match from {
        "__node" | "__name" => {
            if !is_valid_node_name(to) {
                return Err(bad(
                    flag,
                    rule,
                    format!("'{to}' is not a valid node name ([A-Za-z_][A-Za-z0-9_]*, no '__')"),
                ));
            }
            if ours {
                out.node_name = Some(to.to_string());
            }
        }
        "__ns" => {
            if !is_valid_namespace(to) {
                return Err(bad(
                    flag,
                    rule,
                    format!(
                        "'{to}' is not a valid namespace (starts with '/', tokens \
                         [A-Za-z_][A-Za-z0-9_]* without '__', no trailing '/')"
                    ),
                ));
            }
            if ours {
                out.namespace = Some(to.to_string());
            }
        }
        _ => {
            if from.is_empty() || to.is_empty() {
                return Err(bad(flag, rule, "empty name in remap"));
            }
            if !is_valid_topic(from) || !is_valid_topic(to) {
                return Err(bad(flag, rule, "not a valid topic or service name"));
            }
            out.remaps.push(Remap {
                node,
                from: from.to_string(),
                to: to.to_string(),
            });
        }
    }
    Ok(())
}
