//! Topic and service names: `~/x`, relative and absolute names resolved against the node's name
//! and namespace, then remapped as rcl does (ros2-client does neither); and the ROS name rules
//! that the command line and params files check names against.

/// A remap rule `from:=to`, optionally scoped to one node (`node:from:=to`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Remap {
    /// The node the rule applies to; `None` = every node.
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// The node's identity on the graph.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NodeIdentity {
    pub name: String,
    /// Starts with `/`; `/` is the root namespace.
    pub namespace: String,
}

impl NodeIdentity {
    /// Fully qualified name: `/ns/name`.
    pub fn fqn(&self) -> String {
        join(&self.namespace, &self.name)
    }

    /// Resolves `name` (`~/x`, `x` or `/x`) to an absolute name, without remapping.
    pub fn expand(&self, name: &str) -> String {
        if let Some(rest) = name.strip_prefix("~/") {
            join(&self.fqn(), rest)
        } else if name == "~" {
            self.fqn()
        } else if name.starts_with('/') {
            name.to_string()
        } else {
            join(&self.namespace, name)
        }
    }

    /// Resolves and remaps `name`: the first rule whose `from` resolves to the same name wins
    /// (rcl's order: rules as given on the command line).
    pub fn resolve(&self, name: &str, remaps: &[Remap]) -> String {
        let full = self.expand(name);
        for r in remaps {
            if r.from.starts_with("__") {
                continue;
            }
            if r.node.as_deref().is_some_and(|n| n != self.name) {
                continue;
            }
            if self.expand(&r.from) == full {
                return self.expand(&r.to);
            }
        }
        full
    }
}

fn join(ns: &str, rest: &str) -> String {
    if ns.ends_with('/') {
        format!("{ns}{rest}")
    } else {
        format!("{ns}/{rest}")
    }
}

/// Splits an absolute name into (namespace, base name) as ros2-client's `Name::new` wants.
pub fn split(full: &str) -> (String, String) {
    match full.rfind('/') {
        Some(0) => ("/".to_string(), full[1..].to_string()),
        Some(i) => (full[..i].to_string(), full[i + 1..].to_string()),
        None => ("/".to_string(), full.to_string()),
    }
}

/// A node or topic token: `[A-Za-z_][A-Za-z0-9_]*` without `__` (ROS name rules).
pub fn is_valid_token(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.contains("__")
}

/// A node name: one valid token.
pub fn is_valid_node_name(s: &str) -> bool {
    is_valid_token(s)
}

/// A namespace: `/`, or `/` followed by valid tokens separated by `/` (no trailing `/`).
pub fn is_valid_namespace(s: &str) -> bool {
    s == "/" || (s.starts_with('/') && !s.ends_with('/') && s[1..].split('/').all(is_valid_token))
}

/// A parameter name: non-empty, no whitespace, no `:=`, dotted components non-empty. `/` is allowed
/// inside a component (`qos_overrides./fluid_node/points.publisher.depth`).
pub fn is_valid_param_name(s: &str) -> bool {
    !s.is_empty()
        && !s.contains(":=")
        && !s.chars().any(|c| c.is_whitespace() || c.is_control())
        && s.split('.').all(|p| !p.is_empty())
}

/// A fully qualified node name: `/ns/node` or `/node`.
pub fn is_valid_fqn(s: &str) -> bool {
    match s.rsplit_once('/') {
        Some((ns, n)) => is_valid_node_name(n) && (ns.is_empty() || is_valid_namespace(ns)),
        None => false,
    }
}

/// A topic name as a remap may name it: absolute (`/a/b`), relative (`a/b`) or private (`~/a`),
/// tokens valid; `~` alone is the node's private namespace.
pub fn is_valid_topic(s: &str) -> bool {
    let rest = if let Some(r) = s.strip_prefix("~/") {
        r
    } else if s == "~" {
        return true;
    } else if let Some(r) = s.strip_prefix('/') {
        r
    } else {
        s
    };
    !rest.is_empty() && rest.split('/').all(is_valid_token)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(ns: &str) -> NodeIdentity {
        NodeIdentity {
            name: "fluid_node".into(),
            namespace: ns.into(),
        }
    }

    #[test]
    fn private_relative_and_absolute_names() {
        let n = node("/");
        assert_eq!(n.expand("~/points"), "/fluid_node/points");
        assert_eq!(n.expand("joint_states"), "/joint_states");
        assert_eq!(n.expand("/tf"), "/tf");
        let n = node("/sim");
        assert_eq!(n.expand("~/base/pose"), "/sim/fluid_node/base/pose");
        assert_eq!(n.expand("joint_states"), "/sim/joint_states");
        assert_eq!(n.expand("/clock"), "/clock");
    }

    #[test]
    fn remaps_match_resolved_names() {
        let n = node("/");
        let r = |node: Option<&str>, from: &str, to: &str| Remap {
            node: node.map(str::to_string),
            from: from.into(),
            to: to.into(),
        };
        let rules = vec![
            r(None, "~/points", "/fluid/points"),
            r(Some("other"), "/tf", "/nope"),
            r(Some("fluid_node"), "joint_states", "/arm/joint_states"),
        ];
        assert_eq!(n.resolve("~/points", &rules), "/fluid/points");
        assert_eq!(n.resolve("/fluid_node/points", &rules), "/fluid/points");
        assert_eq!(n.resolve("/tf", &rules), "/tf");
        assert_eq!(n.resolve("/joint_states", &rules), "/arm/joint_states");
        assert_eq!(
            split("/fluid_node/base/pose"),
            ("/fluid_node/base".into(), "pose".into())
        );
        assert_eq!(split("/tf"), ("/".into(), "tf".into()));
    }

    #[test]
    fn tokens_follow_ros_rules() {
        assert!(is_valid_token("fluid_node"));
        assert!(is_valid_token("_x1"));
        assert!(!is_valid_token("1x"));
        assert!(!is_valid_token("a__b"));
        assert!(!is_valid_token(""));
        assert!(is_valid_namespace("/"));
        assert!(is_valid_namespace("/a/b_2"));
        assert!(!is_valid_namespace("a"));
        assert!(!is_valid_namespace("/a/"));
        assert!(!is_valid_namespace("//a"));
        assert!(is_valid_topic("~/points"));
        assert!(is_valid_topic("/fluid/points"));
        assert!(!is_valid_topic("/fluid//points"));
    }
}
