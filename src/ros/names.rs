//! Topic and service names: `~/x`, relative and absolute names resolved against the node's name
//! and namespace, then remapped as rcl does (ros2-client does neither; ../shared/ROS.md B1).

pub use super::args::Remap;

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
}
