//! Errors of the URDF loader. Each message starts with the URDF file, then the link or joint
//! where there is one: `urdf/arm.urdf: link 'upper': mesh 'package://x/m.stl' not found; ...`.

use std::fmt;
use std::path::PathBuf;

/// Paths joined for a message: `a, b, c` (or `(none)` when nothing was searched).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PathList(pub Vec<PathBuf>);

impl fmt::Display for PathList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f
                .write_str("(none: no package map entry, AMENT_PREFIX_PATH or ROS_PACKAGE_PATH)");
        }
        for (i, p) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", p.display())?;
        }
        Ok(())
    }
}

/// ` at line N` when the line is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AtLine(pub Option<usize>);

impl fmt::Display for AtLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(line) => write!(f, " at line {line}"),
            None => Ok(()),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("{}: cannot read URDF: {source}", file.display())]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    /// Not well-formed XML; `line` is 1-based.
    #[error("{}: malformed XML{line}: {message}", file.display())]
    Xml {
        file: PathBuf,
        line: AtLine,
        message: String,
    },
    /// Well-formed XML that is not a valid URDF (a missing attribute, a bad number, ...).
    #[error("{}: invalid URDF: {message}", file.display())]
    Urdf { file: PathBuf, message: String },
    /// Like `Urdf`, located: the `<link>` or `<joint>` (its start tag's line) that urdf-rs rejects,
    /// e.g. an unknown geometry element or a vector with two numbers.
    #[error("{}: {element} '{name}' (line {line}): invalid URDF: {message}", file.display())]
    InvalidElement {
        file: PathBuf,
        /// `link` or `joint`.
        element: String,
        name: String,
        line: usize,
        message: String,
    },
    #[error("{}: the URDF has no links", file.display())]
    NoLinks { file: PathBuf },
    #[error("{}: link '{link}' is defined twice", file.display())]
    DuplicateLink { file: PathBuf, link: String },
    #[error("{}: joint '{joint}' is defined twice", file.display())]
    DuplicateJoint { file: PathBuf, joint: String },
    #[error("{}: joint '{joint}': unsupported joint type '{kind}' (supported: fixed, revolute, continuous, prismatic)", file.display())]
    UnsupportedJoint {
        file: PathBuf,
        joint: String,
        kind: String,
    },
    #[error("{}: joint '{joint}': {role} link '{link}' is not defined", file.display())]
    UnknownLink {
        file: PathBuf,
        joint: String,
        role: &'static str,
        link: String,
    },
    /// A joint whose axis, limits or origin is unusable.
    #[error("{}: joint '{joint}': {message}", file.display())]
    InvalidJoint {
        file: PathBuf,
        joint: String,
        message: String,
    },
    #[error("{}: link '{link}' is the child of two joints, '{first}' and '{second}'", file.display())]
    TwoParents {
        file: PathBuf,
        link: String,
        first: String,
        second: String,
    },
    #[error("{}: more than one root link (a link that is no joint's child): {}", file.display(), roots.join(", "))]
    MultipleRoots { file: PathBuf, roots: Vec<String> },
    #[error("{}: no root link: the joints form a cycle", file.display())]
    NoRoot { file: PathBuf },
    #[error("{}: links not connected to root link '{root}' (the joints form a cycle): {}", file.display(), links.join(", "))]
    Disconnected {
        file: PathBuf,
        root: String,
        links: Vec<String>,
    },
    /// A size, radius, scale or mass that is zero, negative or not finite.
    #[error("{}: link '{link}': {field} must be {requirement}, got {value}", file.display())]
    InvalidValue {
        file: PathBuf,
        link: String,
        /// e.g. `collision 0: box size`
        field: String,
        requirement: &'static str,
        value: String,
    },
    #[error("{}: link '{link}': unsupported geometry: {message}", file.display())]
    UnsupportedGeometry {
        file: PathBuf,
        link: String,
        message: String,
    },
    #[error("{}: link '{link}': mesh '{uri}' cannot be resolved: {reason}", file.display())]
    BadUri {
        file: PathBuf,
        link: String,
        uri: String,
        reason: String,
    },
    #[error("{}: link '{link}': mesh '{uri}' not found; searched: {searched}", file.display())]
    MeshNotFound {
        file: PathBuf,
        link: String,
        uri: String,
        searched: PathList,
    },
    #[error("{}: link '{link}': mesh '{uri}' ({}): {message}", file.display(), mesh.display())]
    MeshLoad {
        file: PathBuf,
        link: String,
        uri: String,
        mesh: PathBuf,
        message: String,
    },
}
