//! Parameter values typed as YAML, and the ROS 2 params-file format:
//!
//! ```yaml
//! fluid_node:                 # or /fluid_node, /ns/fluid_node, /**, /**/fluid_node, /*
//!   ros__parameters:
//!     cloud_rate: 10.0
//!     fluid: {viscosity: 0.3} # nested maps are dotted names: fluid.viscosity
//! /ns:                        # nested namespace form: /ns/fluid_node
//!   fluid_node:
//!     ros__parameters: {...}
//! ```
//!
//! Node keys are matched against the node's fully qualified name after `-r __node:=` and
//! `-r __ns:=` (a key without a leading `/` gets one, as rcl does; `*` is one name token, `**` any
//! number, so `/**` matches a node in any namespace: the rcl#954 bug class is tested).

use std::fmt;
use std::path::{Path, PathBuf};

/// A ROS parameter value (rcl_interfaces/ParameterValue types).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// No value (a parameter whose default is derived and not yet known).
    NotSet,
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    BoolArray(Vec<bool>),
    IntegerArray(Vec<i64>),
    DoubleArray(Vec<f64>),
    StringArray(Vec<String>),
}

impl ParamValue {
    /// The type's name as `ros2 param` prints it.
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::NotSet => "not set",
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::BoolArray(_) => "bool array",
            ParamValue::IntegerArray(_) => "integer array",
            ParamValue::DoubleArray(_) => "double array",
            ParamValue::StringArray(_) => "string array",
        }
    }

    /// Types a `-p` value as YAML: `1` integer, `1.0` double, `true` bool, `[1, 2]` integer
    /// array, `'x'` or bare text a string; the empty text is the empty string.
    pub fn from_yaml_text(text: &str) -> Result<ParamValue, String> {
        if text.trim().is_empty() {
            return Ok(ParamValue::String(text.to_string()));
        }
        let v: serde_yaml::Value =
            serde_yaml::from_str(text).map_err(|e| format!("bad YAML value: {e}"))?;
        ParamValue::from_yaml(&v)
    }

    /// A YAML scalar or homogeneous sequence as a parameter value. Integers mixed with doubles in
    /// a sequence make a double array (an integer is accepted for a double); any other mix, a
    /// nested sequence, a map or a null is an error.
    pub fn from_yaml(v: &serde_yaml::Value) -> Result<ParamValue, String> {
        use serde_yaml::Value as Y;
        Ok(match v {
            Y::Null => return Err("no value (null)".into()),
            Y::Bool(b) => ParamValue::Bool(*b),
            Y::Number(n) => match n.as_i64() {
                Some(i) => ParamValue::Integer(i),
                None => ParamValue::Double(
                    n.as_f64()
                        .ok_or_else(|| format!("number {n} out of range"))?,
                ),
            },
            Y::String(s) => ParamValue::String(s.clone()),
            Y::Sequence(items) => {
                let vals = items
                    .iter()
                    .map(|x| match x {
                        Y::Sequence(_) | Y::Mapping(_) => {
                            Err("a list may hold only scalars (no nested lists or maps)"
                                .to_string())
                        }
                        _ => ParamValue::from_yaml(x),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                homogeneous(vals)?
            }
            Y::Mapping(_) => return Err("a map is not a parameter value (use dotted names)".into()),
            Y::Tagged(t) => ParamValue::from_yaml(&t.value)?,
        })
    }

    /// The value as YAML text, for the scene loader's `(dotted key, YAML text)` overrides.
    pub fn to_yaml_text(&self) -> String {
        let v = self.to_yaml();
        let s = serde_yaml::to_string(&v).unwrap_or_default();
        let s = s.trim_end();
        s.to_string()
    }

    /// The value as a YAML value (`NotSet` is null).
    pub fn to_yaml(&self) -> serde_yaml::Value {
        use serde_yaml::Value as Y;
        let seq = |it: Vec<Y>| Y::Sequence(it);
        match self {
            ParamValue::NotSet => Y::Null,
            ParamValue::Bool(b) => Y::Bool(*b),
            ParamValue::Integer(i) => Y::Number((*i).into()),
            ParamValue::Double(d) => Y::Number((*d).into()),
            ParamValue::String(s) => Y::String(s.clone()),
            ParamValue::BoolArray(a) => seq(a.iter().map(|b| Y::Bool(*b)).collect()),
            ParamValue::IntegerArray(a) => seq(a.iter().map(|i| Y::Number((*i).into())).collect()),
            ParamValue::DoubleArray(a) => seq(a.iter().map(|d| Y::Number((*d).into())).collect()),
            ParamValue::StringArray(a) => seq(a.iter().map(|s| Y::String(s.clone())).collect()),
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::NotSet => f.write_str("(not set)"),
            ParamValue::String(s) => write!(f, "'{s}'"),
            _ => {
                let t = self.to_yaml_text();
                // serde_yaml writes sequences in block style; show them in flow style.
                match self {
                    ParamValue::BoolArray(_)
                    | ParamValue::IntegerArray(_)
                    | ParamValue::DoubleArray(_)
                    | ParamValue::StringArray(_) => {
                        let items: Vec<String> = match self.to_yaml() {
                            serde_yaml::Value::Sequence(s) => s
                                .iter()
                                .map(|x| serde_yaml::to_string(x).unwrap_or_default())
                                .map(|x| x.trim_end().to_string())
                                .collect(),
                            _ => Vec::new(),
                        };
                        write!(f, "[{}]", items.join(", "))
                    }
                    _ => f.write_str(&t),
                }
            }
        }
    }
}

fn homogeneous(vals: Vec<ParamValue>) -> Result<ParamValue, String> {
    let Some(first) = vals.first() else {
        // An empty list has no element type: a string array (the common case, `record.topics`);
        // typed parameters accept an empty list of any type.
        return Ok(ParamValue::StringArray(Vec::new()));
    };
    let all = |f: fn(&ParamValue) -> bool| vals.iter().all(f);
    if all(|v| matches!(v, ParamValue::Bool(_))) {
        return Ok(ParamValue::BoolArray(
            vals.iter()
                .map(|v| matches!(v, ParamValue::Bool(true)))
                .collect(),
        ));
    }
    if all(|v| matches!(v, ParamValue::Integer(_))) {
        return Ok(ParamValue::IntegerArray(
            vals.iter()
                .map(|v| match v {
                    ParamValue::Integer(i) => *i,
                    _ => 0,
                })
                .collect(),
        ));
    }
    if all(|v| matches!(v, ParamValue::Integer(_) | ParamValue::Double(_))) {
        return Ok(ParamValue::DoubleArray(
            vals.iter()
                .map(|v| match v {
                    ParamValue::Integer(i) => *i as f64,
                    ParamValue::Double(d) => *d,
                    _ => 0.0,
                })
                .collect(),
        ));
    }
    if all(|v| matches!(v, ParamValue::String(_))) {
        return Ok(ParamValue::StringArray(
            vals.into_iter()
                .map(|v| match v {
                    ParamValue::String(s) => s,
                    _ => String::new(),
                })
                .collect(),
        ));
    }
    let other = vals
        .iter()
        .find(|v| std::mem::discriminant(*v) != std::mem::discriminant(first))
        .unwrap_or(first);
    Err(format!(
        "a list must hold one type: {} mixed with {} ({other})",
        first.type_name(),
        other.type_name()
    ))
}

/// Where a parameter value came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The parameter table's default.
    Default,
    /// A params file given with `--params-file`.
    File(PathBuf),
    /// `-p` / `--param` on the command line.
    CommandLine,
    /// Set at runtime (a parameter service).
    Runtime,
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Default => f.write_str("default"),
            Source::File(p) => write!(f, "params file {}", p.display()),
            Source::CommandLine => f.write_str("command line (-p)"),
            Source::Runtime => f.write_str("set at runtime"),
        }
    }
}

/// A params file that cannot be read; the message names the file and, where there is one, the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("params file {}: {key}: {message}", file.display())]
pub struct ParamsError {
    pub file: PathBuf,
    /// The node key or `node key → parameter` at fault; `(file)` or `(syntax)` when there is none.
    pub key: String,
    pub message: String,
}

/// One `<node key>: ros__parameters:` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// The node key, normalised to start with `/` (`/fluid_node`, `/ns/fluid_node`, `/**`).
    pub node: String,
    /// Flattened (dotted name, value) pairs in file order.
    pub params: Vec<(String, ParamValue)>,
}

/// A parsed params file.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamsFile {
    pub path: PathBuf,
    pub sections: Vec<Section>,
}

impl ParamsFile {
    /// Reads and parses a params file.
    pub fn load(path: &Path) -> Result<ParamsFile, ParamsError> {
        let text = std::fs::read_to_string(path).map_err(|e| ParamsError {
            file: path.to_path_buf(),
            key: "(file)".into(),
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// Parses params-file text (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<ParamsFile, ParamsError> {
        let err = |key: &str, message: String| ParamsError {
            file: path.to_path_buf(),
            key: key.to_string(),
            message,
        };
        let root: serde_yaml::Value =
            serde_yaml::from_str(text).map_err(|e| err("(syntax)", e.to_string()))?;
        let mut sections = Vec::new();
        match &root {
            serde_yaml::Value::Null => {}
            serde_yaml::Value::Mapping(m) => walk_nodes("", m, &mut sections, &err)?,
            _ => {
                return Err(err(
                    "(top level)",
                    "expected a map of node names (fluid_node: ros__parameters: ...)".into(),
                ))
            }
        }
        Ok(ParamsFile {
            path: path.to_path_buf(),
            sections,
        })
    }

    /// The (name, value) pairs that apply to the node `fqn` (`/ns/node`), in the order they apply:
    /// wildcard sections first, then sections naming the node exactly, each in file order, so that
    /// within one file the more specific section wins.
    pub fn params_for(&self, fqn: &str) -> Vec<(String, ParamValue)> {
        let mut out = Vec::new();
        for exact in [false, true] {
            for s in &self.sections {
                let is_exact = !s.node.contains('*');
                if is_exact == exact && node_matches(&s.node, fqn) {
                    out.extend(s.params.iter().cloned());
                }
            }
        }
        out
    }
}

type ErrFn<'a> = dyn Fn(&str, String) -> ParamsError + 'a;

fn key_str(k: &serde_yaml::Value) -> Option<String> {
    match k {
        serde_yaml::Value::String(s) => Some(s.clone()),
        serde_yaml::Value::Number(n) => Some(n.to_string()),
        serde_yaml::Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

/// Walks the node levels: `a: b: ros__parameters:` is the node `/a/b`.
fn walk_nodes(
    prefix: &str,
    m: &serde_yaml::Mapping,
    out: &mut Vec<Section>,
    err: &ErrFn<'_>,
) -> Result<(), ParamsError> {
    for (k, v) in m {
        let k = key_str(k).ok_or_else(|| err(prefix, "a node key must be a string".into()))?;
        if k == "ros__parameters" {
            if prefix.is_empty() {
                return Err(err(
                    "ros__parameters",
                    "ros__parameters must sit under a node name (e.g. fluid_node: or /**:)".into(),
                ));
            }
            let node = normalise_node_key(prefix);
            if !is_valid_node_key(&node) {
                return Err(err(
                    prefix,
                    "not a valid node name or pattern (tokens [A-Za-z_][A-Za-z0-9_]* \
                     without '__', '*' or '**', separated by '/')"
                        .into(),
                ));
            }
            let mut params = Vec::new();
            match v {
                serde_yaml::Value::Mapping(pm) => flatten("", pm, &mut params, &|name, msg| {
                    err(&format!("{node} → {name}"), msg)
                })?,
                serde_yaml::Value::Null => {}
                _ => {
                    return Err(err(
                        &format!("{prefix}.ros__parameters"),
                        "expected a map of parameters".into(),
                    ))
                }
            }
            out.push(Section { node, params });
            continue;
        }
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!(
                "{}/{}",
                prefix.trim_end_matches('/'),
                k.trim_start_matches('/')
            )
        };
        match v {
            serde_yaml::Value::Mapping(sub) => walk_nodes(&path, sub, out, err)?,
            _ => {
                return Err(err(
                    &path,
                    "expected a node name followed by ros__parameters: (a map)".into(),
                ))
            }
        }
    }
    Ok(())
}

/// Nested maps become dotted names.
fn flatten(
    prefix: &str,
    m: &serde_yaml::Mapping,
    out: &mut Vec<(String, ParamValue)>,
    err: &dyn Fn(&str, String) -> ParamsError,
) -> Result<(), ParamsError> {
    for (k, v) in m {
        let k =
            key_str(k).ok_or_else(|| err(prefix, "a parameter name must be a string".into()))?;
        let name = if prefix.is_empty() {
            k
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            serde_yaml::Value::Mapping(sub) => flatten(&name, sub, out, err)?,
            _ => {
                if !crate::ros::names::is_valid_param_name(&name) {
                    return Err(err(&name, "not a valid parameter name".into()));
                }
                let pv = ParamValue::from_yaml(v).map_err(|m| err(&name, m))?;
                out.push((name, pv));
            }
        }
    }
    Ok(())
}

fn normalise_node_key(k: &str) -> String {
    let k = k.trim_end_matches('/');
    if k.starts_with('/') {
        k.to_string()
    } else {
        format!("/{k}")
    }
}

fn is_valid_node_key(k: &str) -> bool {
    k.len() > 1
        && k[1..]
            .split('/')
            .all(|t| t == "*" || t == "**" || crate::ros::names::is_valid_token(t))
}

/// Whether a node key (`/a/*/b`, `/**`, `/**/fluid_node`) matches a fully qualified node name:
/// `*` is exactly one token, `**` zero or more (rclcpp turns them into `(/\w+)` and `(/\w+)*`).
pub fn node_matches(pattern: &str, fqn: &str) -> bool {
    let p: Vec<&str> = pattern.trim_start_matches('/').split('/').collect();
    let n: Vec<&str> = fqn
        .trim_start_matches('/')
        .split('/')
        .filter(|t| !t.is_empty())
        .collect();
    fn go(p: &[&str], n: &[&str]) -> bool {
        match p.first() {
            None => n.is_empty(),
            Some(&"**") => (0..=n.len()).any(|i| go(&p[1..], &n[i..])),
            Some(&"*") => !n.is_empty() && go(&p[1..], &n[1..]),
            Some(t) => n.first() == Some(t) && go(&p[1..], &n[1..]),
        }
    }
    go(&p, &n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_match_tokens() {
        assert!(node_matches("/**", "/fluid_node"));
        assert!(node_matches("/**", "/a/b/fluid_node"));
        assert!(node_matches("/*", "/fluid_node"));
        assert!(!node_matches("/*", "/a/fluid_node"));
        assert!(node_matches("/**/fluid_node", "/a/fluid_node"));
        assert!(node_matches("/**/fluid_node", "/fluid_node"));
        assert!(!node_matches("/fluid_node", "/a/fluid_node"));
        assert!(node_matches("/a/*", "/a/x"));
        assert!(!node_matches("/a/*", "/b/x"));
    }

    #[test]
    fn yaml_typing() {
        let t = |s: &str| ParamValue::from_yaml_text(s).unwrap();
        assert_eq!(t("1"), ParamValue::Integer(1));
        assert_eq!(t("1.0"), ParamValue::Double(1.0));
        assert_eq!(t("true"), ParamValue::Bool(true));
        assert_eq!(t("'1'"), ParamValue::String("1".into()));
        assert_eq!(t("[1, 2.5]"), ParamValue::DoubleArray(vec![1.0, 2.5]));
        assert!(ParamValue::from_yaml_text("[1, a]").is_err());
        assert_eq!(ParamValue::Double(1.0).to_yaml_text(), "1.0");
        assert_eq!(
            ParamValue::IntegerArray(vec![1, 2]).to_string(),
            "[1, 2]".to_string()
        );
    }
}
