//! ROS name tokens for URDF links.

/// A link's ROS name token: the URDF link name sanitised to a valid ROS name token,
/// `[A-Za-z_][A-Za-z0-9_]*`.
///
/// - every character outside `[A-Za-z0-9_]` (including non-ASCII ones, one per character)
///   becomes `'_'`;
/// - a name that starts with a digit gets a `'_'` prefix (`"2nd"` → `"_2nd"`);
/// - the empty name becomes `"_"`.
///
/// The mapping is not injective (`"a-b"` and `"a.b"` both give `"a_b"`); callers that need unique
/// names must check for collisions.
pub fn ros_name(link_name: &str) -> String {
    let mut out = String::with_capacity(link_name.len() + 1);
    if link_name.chars().next().is_none_or(|c| c.is_ascii_digit()) {
        out.push('_');
    }
    out.extend(link_name.chars().map(|c| {
        if c.is_ascii_alphanumeric() || c == '_' {
            c
        } else {
            '_'
        }
    }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_token(s: &str) -> bool {
        let mut chars = s.chars();
        chars
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    }

    #[test]
    fn results_are_tokens() {
        for name in ["", "0", "base_link", "a-b.c", "ü", "9lives", "/x/y", " "] {
            assert!(
                is_token(&ros_name(name)),
                "{name:?} -> {:?}",
                ros_name(name)
            );
        }
    }
}
