//! What a parameter declaration says and how a value is checked against it: the parameter's ROS
//! type, the values it accepts, and one row holding name, type, default, unit, range,
//! description, runtime flag, getter and setter. The rows themselves, for the node's
//! configuration, are in [`crate::ros::param_table`]; the checks and the descriptions here are
//! generic over the configuration they read and write.

use crate::ros::params::ParamValue;
use std::fmt;

/// A parameter's ROS type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    Bool,
    Integer,
    Double,
    String,
    StringArray,
}

impl fmt::Display for ParamType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ParamType::Bool => "bool",
            ParamType::Integer => "int",
            ParamType::Double => "double",
            ParamType::String => "string",
            ParamType::StringArray => "string[]",
        })
    }
}

/// The values a parameter accepts beyond its type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    Any,
    /// ≥ the bound (and finite).
    AtLeast(f64),
    /// > the bound (and finite).
    Above(f64),
    /// From the first bound to the second, both included.
    Between(f64, f64),
    /// Finite.
    Finite,
    /// One of these strings.
    OneOf(&'static [&'static str]),
    /// A tf frame id: non-empty, no leading `/`, no whitespace.
    FrameId,
    /// Only `false` (`use_sim_time`: the node owns `/clock`).
    FalseOnly,
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Range::Any => Ok(()),
            Range::AtLeast(x) => write!(f, "≥ {x}"),
            Range::Above(x) => write!(f, "> {x}"),
            Range::Between(lo, hi) => write!(f, "{lo} to {hi}"),
            Range::Finite => f.write_str("finite"),
            Range::OneOf(v) => f.write_str(&v.join(" | ")),
            Range::FrameId => f.write_str("frame id, no leading '/'"),
            Range::FalseOnly => f.write_str("false only"),
        }
    }
}

/// One parameter of a configuration `C`, declared once: everything `--help`, the ROS parameter
/// services and validation need, and how to read and write its field.
pub struct ParamSpec<C> {
    pub name: &'static str,
    pub ty: ParamType,
    /// The default as YAML text, typed like a `-p` value; `None` where the default is derived at
    /// start ([`ParamSpec::default_note`] says how).
    pub default: Option<&'static str>,
    /// What the default means, or how a derived default is found.
    pub default_note: &'static str,
    /// SI unit ("" for none).
    pub unit: &'static str,
    pub range: Range,
    pub description: &'static str,
    /// Settable while the node runs (`ros2 param set`); the others are read-only after start.
    pub runtime: bool,
    /// The current value (`NotSet` for a derived default not yet known).
    pub get: fn(&C) -> ParamValue,
    /// Stores a value already of type [`ParamSpec::ty`] and inside [`ParamSpec::range`]
    /// ([`ParamSpec::check`]).
    pub set: fn(&mut C, ParamValue),
}

impl<C> Clone for ParamSpec<C> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<C> Copy for ParamSpec<C> {}

impl<C> fmt::Debug for ParamSpec<C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamSpec")
            .field("name", &self.name)
            .field("ty", &self.ty)
            .field("default", &self.default)
            .field("default_note", &self.default_note)
            .field("unit", &self.unit)
            .field("range", &self.range)
            .field("description", &self.description)
            .field("runtime", &self.runtime)
            .finish_non_exhaustive()
    }
}

impl<C> ParamSpec<C> {
    /// `value` in the parameter's type and inside its range, or why not.
    pub fn check(&self, value: ParamValue) -> Result<ParamValue, String> {
        let v = coerce(self.ty, value)?;
        self.check_range(&v)?;
        Ok(v)
    }

    fn check_range(&self, v: &ParamValue) -> Result<(), String> {
        let num = match v {
            ParamValue::Integer(i) => Some(*i as f64),
            ParamValue::Double(d) => Some(*d),
            _ => None,
        };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        match self.range {
            Range::Any => Ok(()),
            Range::AtLeast(lo) => match num {
                Some(x) if x.is_finite() && x >= lo => Ok(()),
                _ => Err(format!("must be ≥ {lo}{unit}, got {v}")),
            },
            Range::Above(lo) => match num {
                Some(x) if x.is_finite() && x > lo => Ok(()),
                _ => Err(format!("must be > {lo}{unit}, got {v}")),
            },
            Range::Between(lo, hi) => match num {
                Some(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(()),
                _ => Err(format!("must be from {lo} to {hi}{unit}, got {v}")),
            },
            Range::Finite => match num {
                Some(x) if x.is_finite() => Ok(()),
                _ => Err(format!("must be finite, got {v}")),
            },
            Range::OneOf(allowed) => match v {
                ParamValue::String(s) if allowed.contains(&s.as_str()) => Ok(()),
                _ => Err(format!("must be one of {}, got {v}", allowed.join(", "))),
            },
            Range::FrameId => match v {
                ParamValue::String(s)
                    if !s.is_empty() && !s.starts_with('/') && !s.contains(char::is_whitespace) =>
                {
                    Ok(())
                }
                _ => Err(format!(
                    "must be a frame id (non-empty, no leading '/', no spaces), got {v}"
                )),
            },
            Range::FalseOnly => match v {
                ParamValue::Bool(false) => Ok(()),
                _ => Err(
                    "refused: fluid_node owns /clock (it publishes the simulated time there), \
                      so it cannot follow another clock; leave use_sim_time false and set it \
                      true on the nodes that consume /clock"
                        .into(),
                ),
            },
        }
    }

    /// The description with type, default, unit, range and the runtime flag, for ROS descriptors.
    pub fn describe(&self) -> String {
        let mut s = self.description.to_string();
        if !self.unit.is_empty() {
            s.push_str(&format!(" [{}]", self.unit));
        }
        s.push_str(&format!("; default: {}", self.default_words()));
        let r = self.range.to_string();
        if !r.is_empty() {
            s.push_str(&format!("; range: {r}"));
        }
        s.push_str(if self.runtime {
            "; settable at runtime"
        } else {
            "; read-only after start"
        });
        s
    }

    /// The default with its note, as `--help` and the descriptors print it.
    pub fn default_words(&self) -> String {
        match (self.default, self.default_note) {
            (Some(d), "") => d.to_string(),
            (Some(d), note) => format!("{d} ({note})"),
            (None, note) => note.to_string(),
        }
    }

    /// The parameter's `--help` entry: name and facts, the description wrapped, the default.
    pub fn help_entry(&self) -> String {
        let mut facts = vec![self.ty.to_string()];
        if !self.unit.is_empty() {
            facts.push(self.unit.to_string());
        }
        let range = self.range.to_string();
        if !range.is_empty() {
            facts.push(range);
        }
        facts.push(if self.runtime { "runtime" } else { "read-only" }.to_string());
        let mut s = format!("  {:<28} {}\n", self.name, facts.join(", "));
        for line in wrap(self.description, 88) {
            s.push_str(&format!("      {line}\n"));
        }
        s.push_str(&format!("      default: {}\n", self.default_words()));
        s
    }
}

/// The value in the parameter's type: an integer is accepted for a double, an empty list for any
/// array; nothing else converts (a string "3" is not an integer, 3 is not a bool).
fn coerce(ty: ParamType, v: ParamValue) -> Result<ParamValue, String> {
    use ParamValue as V;
    let ok = match (ty, &v) {
        (ParamType::Bool, V::Bool(_))
        | (ParamType::Integer, V::Integer(_))
        | (ParamType::Double, V::Double(_))
        | (ParamType::String, V::String(_))
        | (ParamType::StringArray, V::StringArray(_)) => true,
        (ParamType::Double, V::Integer(i)) => return Ok(V::Double(*i as f64)),
        _ => false,
    };
    if ok {
        return Ok(v);
    }
    let hint = match (ty, &v) {
        (ParamType::String, _) => " (quote it to make it a string: 'value')",
        (ParamType::StringArray, _) => " (e.g. ['/tf', '/clock'])",
        (ParamType::Bool, _) => " (true or false)",
        _ => "",
    };
    Err(format!(
        "expected {}, got {} {v}{hint}",
        type_words(ty),
        v.type_name()
    ))
}

fn type_words(ty: ParamType) -> &'static str {
    match ty {
        ParamType::Bool => "a bool",
        ParamType::Integer => "an integer",
        ParamType::Double => "a double",
        ParamType::String => "a string",
        ParamType::StringArray => "a string array",
    }
}

/// Greedy word wrap at `width` columns.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}
