//! URDF text → [`Robot`]: parsing (urdf-rs), the joint tree, and geometry checked and loaded.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::{AtLine, PathList};
use super::resolve::{self, ResolveError, SearchEnv};
use super::{mesh, xml, Inertial, Joint, JointKind, Link, LoadOptions, Robot, RobotError};
use crate::sim::geometry::{Part, Shape};

/// Builds a robot from URDF text (see [`Robot::from_xml_with_env`]).
pub(super) fn build(
    text: &str,
    file: &Path,
    opts: &LoadOptions,
    env: &SearchEnv,
) -> Result<Robot, RobotError> {
    let parsed = urdf_rs::read_from_string(text).map_err(|e| parse_error(text, file, &e))?;
    let ctx = Ctx {
        file,
        base_dir: file.parent().unwrap_or(Path::new("")),
        opts,
        env,
    };
    if parsed.links.is_empty() {
        return Err(RobotError::NoLinks { file: file.into() });
    }

    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut links = Vec::with_capacity(parsed.links.len());
    for (i, link) in parsed.links.iter().enumerate() {
        if index.insert(&link.name, i).is_some() {
            return Err(RobotError::DuplicateLink {
                file: file.into(),
                link: link.name.clone(),
            });
        }
        links.push(ctx.link(link)?);
    }

    let mut joints: Vec<Joint> = Vec::with_capacity(parsed.joints.len());
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()]; // child → joint
    for joint in &parsed.joints {
        if joints.iter().any(|j| j.name == joint.name) {
            return Err(RobotError::DuplicateJoint {
                file: file.into(),
                joint: joint.name.clone(),
            });
        }
        let find = |role: &'static str, name: &str| {
            index
                .get(name)
                .copied()
                .ok_or_else(|| RobotError::UnknownLink {
                    file: file.into(),
                    joint: joint.name.clone(),
                    role,
                    link: name.to_owned(),
                })
        };
        let parent = find("parent", &joint.parent.link)?;
        let child = find("child", &joint.child.link)?;
        if let Some(first) = parent_of[child] {
            return Err(RobotError::TwoParents {
                file: file.into(),
                link: links[child].name.clone(),
                first: joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_of[child] = Some(joints.len());
        joints.push(ctx.joint(joint, parent, child)?);
    }

    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    let root = match roots[..] {
        [root] => root,
        [] => return Err(RobotError::NoRoot { file: file.into() }),
        _ => {
            return Err(RobotError::MultipleRoots {
                file: file.into(),
                roots: roots.iter().map(|&i| links[i].name.clone()).collect(),
            })
        }
    };
    // With one root and one parent per link, a link not reached from the root is on a cycle.
    let mut reached = vec![false; links.len()];
    reached[root] = true;
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for j in joints.iter().filter(|j| j.parent == l) {
            if !reached[j.child] {
                reached[j.child] = true;
                stack.push(j.child);
            }
        }
    }
    let stray: Vec<String> = (0..links.len())
        .filter(|&i| !reached[i])
        .map(|i| links[i].name.clone())
        .collect();
    if !stray.is_empty() {
        return Err(RobotError::Disconnected {
            file: file.into(),
            root: links[root].name.clone(),
            links: stray,
        });
    }

    Ok(Robot {
        name: parsed.name,
        file: file.to_owned(),
        links,
        joints,
        root,
    })
}

/// Malformed XML gets the line: from urdf-rs's message where it has one ("Line: N"), else from
/// our own scan; anything else is an invalid URDF.
fn parse_error(text: &str, file: &Path, err: &urdf_rs::UrdfError) -> RobotError {
    let message = err.to_string();
    if let Some(line) = reported_line(&message) {
        return RobotError::Xml {
            file: file.into(),
            line: AtLine(Some(line)),
            message,
        };
    }
    if let Some((line, what)) = xml::first_error(text) {
        return RobotError::Xml {
            file: file.into(),
            line: AtLine(Some(line)),
            message: format!("{what} ({message})"),
        };
    }
    // urdf-rs names no element; find the first link or joint it rejects on its own.
    for e in xml::top_elements(text) {
        if e.tag != "link" && e.tag != "joint" {
            continue;
        }
        let alone = format!("<robot name=\"r\">{}</robot>", e.text);
        if let Err(err) = urdf_rs::read_from_string(&alone) {
            return RobotError::InvalidElement {
                file: file.into(),
                element: e.tag.into(),
                name: e.name.unwrap_or("(no name)").into(),
                line: e.line,
                message: err.to_string(),
            };
        }
    }
    RobotError::Urdf {
        file: file.into(),
        message,
    }
}

/// The line in RustyXML's "Parse error; Line: 3, Column: 7, Reason: ...".
fn reported_line(message: &str) -> Option<usize> {
    let rest = &message[message.find("Line: ")? + 6..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// A URDF `<origin>` as an isometry: `xyz`, then `rpy` as fixed-axis roll, pitch, yaw
/// (R = Rz(yaw) · Ry(pitch) · Rx(roll)).
pub fn pose_to_isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

struct Ctx<'a> {
    file: &'a Path,
    base_dir: &'a Path,
    opts: &'a LoadOptions,
    env: &'a SearchEnv,
}

impl Ctx<'_> {
    fn invalid(
        &self,
        link: &str,
        field: String,
        requirement: &'static str,
        value: String,
    ) -> RobotError {
        RobotError::InvalidValue {
            file: self.file.into(),
            link: link.into(),
            field,
            requirement,
            value,
        }
    }

    fn link(&self, link: &urdf_rs::Link) -> Result<Link, RobotError> {
        let elements: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)> = if link.collision.is_empty() {
            link.visual
                .iter()
                .map(|v| (&v.origin, &v.geometry))
                .collect()
        } else {
            link.collision
                .iter()
                .map(|c| (&c.origin, &c.geometry))
                .collect()
        };
        let kind = if link.collision.is_empty() {
            "visual"
        } else {
            "collision"
        };
        let parts = elements
            .iter()
            .enumerate()
            .map(|(i, (origin, geometry))| {
                Ok(Part {
                    shape: self.shape(&link.name, &format!("{kind} {i}"), geometry)?,
                    origin: pose_to_isometry(origin),
                })
            })
            .collect::<Result<Vec<_>, RobotError>>()?;
        Ok(Link {
            name: link.name.clone(),
            parts,
            inertial: self.inertial(&link.name, &link.inertial)?,
        })
    }

    fn inertial(&self, link: &str, i: &urdf_rs::Inertial) -> Result<Option<Inertial>, RobotError> {
        let m = i.mass.value;
        let t = &i.inertia;
        let inertia = Matrix3::new(
            t.ixx, t.ixy, t.ixz, //
            t.ixy, t.iyy, t.iyz, //
            t.ixz, t.iyz, t.izz,
        );
        if !(m.is_finite() && m >= 0.0) {
            return Err(self.invalid(
                link,
                "inertial mass".into(),
                ">= 0 and finite",
                m.to_string(),
            ));
        }
        if inertia.iter().any(|v| !v.is_finite()) {
            return Err(self.invalid(link, "inertial inertia".into(), "finite", format!("{t:?}")));
        }
        if m == 0.0 && inertia == Matrix3::zeros() {
            return Ok(None);
        }
        Ok(Some(Inertial {
            mass: m,
            origin: pose_to_isometry(&i.origin),
            inertia,
        }))
    }

    fn shape(&self, link: &str, element: &str, g: &urdf_rs::Geometry) -> Result<Shape, RobotError> {
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(self.invalid(link, format!("{element}: {what}"), "> 0", v.to_string()))
            }
        };
        Ok(match g {
            urdf_rs::Geometry::Box { size } => {
                if size.iter().any(|&s| !(s.is_finite() && s > 0.0)) {
                    let v = size.map(|s| s.to_string()).join(" ");
                    return Err(self.invalid(
                        link,
                        format!("{element}: box size"),
                        "> 0 on every axis",
                        v,
                    ));
                }
                Shape::Box {
                    size: Vector3::from(size.0),
                }
            }
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere {
                radius: positive("sphere radius", *radius)?,
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: positive("cylinder radius", *radius)?,
                length: positive("cylinder length", *length)?,
            },
            urdf_rs::Geometry::Capsule { radius, length } => {
                // length 0 is a sphere, still a valid capsule
                if !(length.is_finite() && *length >= 0.0) {
                    let field = format!("{element}: capsule length");
                    return Err(self.invalid(link, field, ">= 0", length.to_string()));
                }
                Shape::Capsule {
                    radius: positive("capsule radius", *radius)?,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let scale = scale.map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0));
                if scale.iter().any(|&s| !(s.is_finite() && s != 0.0)) {
                    let v = scale
                        .iter()
                        .map(|s| s.to_string())
                        .collect::<Vec<_>>()
                        .join(" ");
                    let field = format!("{element}: mesh '{filename}' scale");
                    return Err(self.invalid(link, field, "non-zero on every axis", v));
                }
                self.mesh(link, filename, scale)?
            }
        })
    }

    fn mesh(&self, link: &str, uri: &str, scale: Vector3<f64>) -> Result<Shape, RobotError> {
        let name_only = uri.rsplit('/').next().unwrap_or(uri);
        if !mesh::is_supported(Path::new(name_only)) {
            return Err(RobotError::UnsupportedGeometry {
                file: self.file.into(),
                link: link.into(),
                message: format!(
                    "mesh '{uri}': format not supported (supported: {})",
                    mesh::SUPPORTED_EXTENSIONS
                        .map(|e| format!(".{e}"))
                        .join(", ")
                ),
            });
        }
        let path: PathBuf = resolve::resolve(uri, self.base_dir, &self.opts.package_map, self.env)
            .map_err(|e| match e {
                ResolveError::NotFound { searched } => RobotError::MeshNotFound {
                    file: self.file.into(),
                    link: link.into(),
                    uri: uri.into(),
                    searched: PathList(searched),
                },
                ResolveError::Invalid { reason } => RobotError::BadUri {
                    file: self.file.into(),
                    link: link.into(),
                    uri: uri.into(),
                    reason,
                },
            })?;
        mesh::load(&path, scale).map_err(|message| RobotError::MeshLoad {
            file: self.file.into(),
            link: link.into(),
            uri: uri.into(),
            mesh: path,
            message,
        })
    }

    fn joint(&self, j: &urdf_rs::Joint, parent: usize, child: usize) -> Result<Joint, RobotError> {
        use urdf_rs::JointType as T;
        let bad = |message: String| RobotError::InvalidJoint {
            file: self.file.into(),
            joint: j.name.clone(),
            message,
        };
        let limits = || {
            let (lower, upper) = (j.limit.lower, j.limit.upper);
            if lower.is_nan() || upper.is_nan() || lower > upper {
                return Err(bad(format!("limit lower {lower} is above upper {upper}")));
            }
            Ok((lower, upper))
        };
        let kind = match j.joint_type {
            T::Fixed => JointKind::Fixed,
            T::Continuous => JointKind::Continuous,
            T::Revolute => {
                let (lower, upper) = limits()?;
                JointKind::Revolute { lower, upper }
            }
            T::Prismatic => {
                let (lower, upper) = limits()?;
                JointKind::Prismatic { lower, upper }
            }
            T::Floating | T::Planar | T::Spherical => {
                return Err(RobotError::UnsupportedJoint {
                    file: self.file.into(),
                    joint: j.name.clone(),
                    kind: format!("{:?}", j.joint_type).to_lowercase(),
                })
            }
        };
        let axis = Vector3::from(j.axis.xyz.0);
        let axis = match Unit::try_new(axis, 1e-12) {
            Some(a) if axis.iter().all(|v| v.is_finite()) => a,
            _ if kind == JointKind::Fixed => Vector3::x_axis(), // unused
            _ => return Err(bad(format!("axis {axis:?} has no direction"))),
        };
        Ok(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: pose_to_isometry(&j.origin),
            axis,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_from_message() {
        assert_eq!(
            reported_line("Parse error; Line: 12, Column: 3, Reason: x"),
            Some(12)
        );
        assert_eq!(reported_line("Elements not properly nested"), None);
    }

    #[test]
    fn rpy_is_fixed_axis_xyz() {
        let pose = urdf_rs::Pose {
            xyz: urdf_rs::Vec3([1.0, 2.0, 3.0]),
            rpy: urdf_rs::Vec3([0.1, 0.2, 0.3]),
        };
        let r = |axis: Unit<Vector3<f64>>, a: f64| UnitQuaternion::from_axis_angle(&axis, a);
        let want =
            r(Vector3::z_axis(), 0.3) * r(Vector3::y_axis(), 0.2) * r(Vector3::x_axis(), 0.1);
        let iso = pose_to_isometry(&pose);
        assert!(iso.rotation.angle_to(&want) < 1e-12);
        assert_eq!(iso.translation.vector, Vector3::new(1.0, 2.0, 3.0));
    }
}
