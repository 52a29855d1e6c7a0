//! URDF robots: links with their geometry ([`Part`]s in the link frame) and inertia, joints, and
//! forward kinematics. The physics sees only the geometry; this module does the file work.
//!
//! - [`urdf`](self::urdf): URDF → [`Robot`] (tree, joints, geometry validation);
//! - [`mesh`]: STL / OBJ / COLLADA files → [`Shape::Mesh`](crate::sim::geometry::Shape::Mesh);
//! - [`resolve`]: mesh URIs (`package://`, `file://`, paths) → files;
//! - [`kinematics`]: link poses from joint positions;
//! - [`names`]: ROS name tokens for links.
//!
//! Every error names the URDF file, and the link or joint where there is one ([`RobotError`]).

pub mod error;
pub mod kinematics;
pub mod mesh;
pub mod names;
pub mod resolve;
pub mod urdf;
mod xml;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::sim::geometry::Part;

pub use error::RobotError;
pub use names::ros_name;
pub use resolve::SearchEnv;

/// A robot as its URDF describes it: a tree of links joined by joints.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The `<robot name>`.
    pub name: String,
    /// The URDF file it came from (as given; used in messages and for relative mesh paths).
    pub file: PathBuf,
    /// In URDF order.
    pub links: Vec<Link>,
    /// In URDF order; `parent` and `child` index `links`.
    pub joints: Vec<Joint>,
    /// Index of the root link (the one that is no joint's child); poses are relative to it.
    pub root: usize,
}

/// One rigid link.
#[derive(Clone, Debug)]
pub struct Link {
    /// The URDF link name (see [`ros_name`] for the ROS token).
    pub name: String,
    /// The collision geometry, or the visual geometry when the link has no `<collision>`; every
    /// element kept, each placed by its `<origin>` in the link frame. Empty for a link with
    /// neither.
    pub parts: Vec<Part>,
    /// `None` when the URDF gives no `<inertial>` (or a zero mass with zero inertia, which urdf-rs
    /// cannot tell apart from a missing one).
    pub inertial: Option<Inertial>,
}

/// A link's `<inertial>`, as in the URDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// kg.
    pub mass: f64,
    /// The centre of mass frame in the link frame.
    pub origin: Isometry3<f64>,
    /// kg·m², about `origin`, in `origin`'s axes (symmetric).
    pub inertia: Matrix3<f64>,
}

/// The joint types the loader supports (URDF `floating` and `planar` are rejected).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    Fixed,
    /// Rotation about `axis`, limited to `[lower, upper]` rad.
    Revolute {
        lower: f64,
        upper: f64,
    },
    /// Rotation about `axis`, unlimited.
    Continuous,
    /// Translation along `axis`, limited to `[lower, upper]` m.
    Prismatic {
        lower: f64,
        upper: f64,
    },
}

/// A joint: the child link's frame is `origin · motion(q)` in the parent link's frame.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index into `Robot::links`.
    pub parent: usize,
    /// Index into `Robot::links`.
    pub child: usize,
    /// The joint frame in the parent link frame (the child frame at `q = 0`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame (URDF default x when not given).
    pub axis: Unit<Vector3<f64>>,
}

/// How mesh URIs are resolved.
#[derive(Default, Clone, Debug)]
pub struct LoadOptions {
    /// `package://pkg/...` → this directory, searched before `AMENT_PREFIX_PATH` and
    /// `ROS_PACKAGE_PATH`.
    pub package_map: BTreeMap<String, PathBuf>,
    /// The ROS search path for `package://`; `None` (the default) reads `AMENT_PREFIX_PATH` and
    /// `ROS_PACKAGE_PATH` from the process environment when loading. Tests set it so they need
    /// not change the environment.
    pub search_env: Option<SearchEnv>,
}

impl LoadOptions {
    /// `search_env`, or the process environment's search path.
    fn env(&self) -> SearchEnv {
        self.search_env
            .clone()
            .unwrap_or_else(SearchEnv::from_process)
    }
}

impl Robot {
    /// Loads a URDF file; `package://` URIs also search `opts.search_env` (by default this
    /// process's `AMENT_PREFIX_PATH` and `ROS_PACKAGE_PATH`).
    pub fn load(path: &Path, opts: &LoadOptions) -> Result<Robot, RobotError> {
        Robot::load_with_env(path, opts, &opts.env())
    }

    /// [`Robot::load`] with the ROS search path given (`opts.search_env` is not used).
    pub fn load_with_env(
        path: &Path,
        opts: &LoadOptions,
        env: &SearchEnv,
    ) -> Result<Robot, RobotError> {
        let xml = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
            file: path.to_owned(),
            source,
        })?;
        Robot::from_xml_with_env(&xml, path, opts, env)
    }

    /// Parses URDF text; `path` names it in messages and is the base of relative mesh paths
    /// (its directory). Searches the ROS paths like [`Robot::load`].
    pub fn from_xml(xml: &str, path: &Path, opts: &LoadOptions) -> Result<Robot, RobotError> {
        Robot::from_xml_with_env(xml, path, opts, &opts.env())
    }

    /// [`Robot::from_xml`] with the ROS search path given (`opts.search_env` is not used).
    pub fn from_xml_with_env(
        xml: &str,
        path: &Path,
        opts: &LoadOptions,
        env: &SearchEnv,
    ) -> Result<Robot, RobotError> {
        urdf::build(xml, path, opts, env)
    }

    /// Index of the link with this URDF name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The joints that move (all but fixed), in URDF order.
    pub fn movable_joints(&self) -> Vec<&Joint> {
        self.joints
            .iter()
            .filter(|j| j.kind != JointKind::Fixed)
            .collect()
    }
}
