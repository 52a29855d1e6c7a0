//! Scene `bodies` → simulation bodies: loads each URDF, poses its links by forward kinematics,
//! samples each link into boundary particles and sets its mass, drive and contact. Also removes
//! fluid spawned inside a body, and rejects a body outside the tank.

use super::config::{LinkKind, Scene, SceneError};
use crate::robot::{ros_name, LoadOptions, Robot};
use crate::sim::axes::{from_sim, space_axes};
use crate::sim::bodies::{Bodies, Body, BodyKind, ContactParams, Deformable, Drive};
use crate::sim::domain::Domain;
use crate::sim::geometry::Part;
use crate::sim::rig::{ForwardKinematics, JointPositions, Rig, Script};
use crate::sim::sampling;
use crate::sim::shape_matching::{MsmParams, ShapeMatching};
use crate::sim::Vect;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The bodies of a scene, with what the fluid set-up needs to know about their shapes.
pub struct BuiltBodies {
    pub bodies: Bodies,
    /// Per body: its geometry (link frame), to clear fluid from it at spawn.
    pub shapes: Vec<Vec<Part>>,
    pub warnings: Vec<String>,
}

/// Directory of this project's URDF files: the default for `package://fluid_node/`.
pub fn project_urdf_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf")
}

fn iso(xyz: &[f64], rpy: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn vec3(v: &Option<Vec<f64>>) -> Vector3<f64> {
    v.as_ref()
        .map_or_else(Vector3::zeros, |v| Vector3::new(v[0], v[1], v[2]))
}

/// Resolves a scene's URDF reference: `package://`, `file://` or relative to the scene file.
fn resolve_urdf(
    uri: &str,
    scene_dir: &Path,
    packages: &BTreeMap<String, PathBuf>,
) -> Result<PathBuf, String> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
        let mut searched = Vec::new();
        if let Some(dir) = packages.get(pkg) {
            let p = dir.join(rel);
            if p.is_file() {
                return Ok(p);
            }
            searched.push(p.display().to_string());
        }
        for var in ["AMENT_PREFIX_PATH", "ROS_PACKAGE_PATH"] {
            if let Ok(v) = std::env::var(var) {
                for prefix in v.split(':').filter(|s| !s.is_empty()) {
                    let p = if var == "AMENT_PREFIX_PATH" {
                        Path::new(prefix).join("share").join(pkg).join(rel)
                    } else {
                        Path::new(prefix).join(pkg).join(rel)
                    };
                    if p.is_file() {
                        return Ok(p);
                    }
                    searched.push(p.display().to_string());
                }
            }
        }
        return Err(format!(
            "'{uri}' not found; searched: {}",
            if searched.is_empty() {
                "(no package map entry, AMENT_PREFIX_PATH or ROS_PACKAGE_PATH)".into()
            } else {
                searched.join(", ")
            }
        ));
    }
    let p = match uri.strip_prefix("file://") {
        Some(abs) => PathBuf::from(abs),
        None => scene_dir.join(uri),
    };
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!("'{uri}' not found at {}", p.display()))
    }
}

/// Builds every body of `scene` (named `file` in errors).
pub fn build_bodies<const D: usize>(
    scene: &Scene,
    file: &str,
    domain: &Domain<D>,
) -> Result<BuiltBodies, SceneError> {
    let err = |field: String, message: String| SceneError {
        file: file.to_string(),
        field,
        message,
    };
    let scene_dir = Path::new(file)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut packages: BTreeMap<String, PathBuf> = BTreeMap::new();
    packages.insert("fluid_node".into(), project_urdf_dir());
    for (k, v) in &scene.packages {
        packages.insert(k.clone(), scene_dir.join(v));
    }
    let opts = LoadOptions {
        package_map: packages.clone(),
        ..Default::default()
    };
    let r0 = scene.fluid.spacing;
    let h = scene.support();
    let dim = D;
    let depth = if D == 2 { scene.depth_2d } else { 1.0 };

    // Robots first: a URDF loaded twice gets its links' names prefixed with the body's name.
    let mut robots = Vec::new();
    let mut uses: BTreeMap<PathBuf, usize> = BTreeMap::new();
    for (i, b) in scene.bodies.iter().enumerate() {
        let path = resolve_urdf(&b.urdf, &scene_dir, &packages)
            .map_err(|m| err(format!("bodies[{i}].urdf"), m))?;
        let robot = Robot::load(&path, &opts)
            .map_err(|e| err(format!("bodies[{i}].urdf"), e.to_string()))?;
        *uses.entry(path).or_default() += 1;
        robots.push(Arc::new(robot));
    }
    let paths: Vec<PathBuf> = scene
        .bodies
        .iter()
        .map(|b| resolve_urdf(&b.urdf, &scene_dir, &packages).expect("resolved above"))
        .collect();

    let mut out = BuiltBodies {
        bodies: Bodies::default(),
        shapes: Vec::new(),
        warnings: Vec::new(),
    };
    let mut names = std::collections::BTreeSet::new();
    for (i, (b, robot)) in scene.bodies.iter().zip(&robots).enumerate() {
        let field = |f: &str| format!("bodies[{i}].{f}");
        for j in b.joints.keys().chain(b.joint_motion.keys()) {
            if !robot.joints.iter().any(|jt| &jt.name == j) {
                return Err(err(
                    field(&format!("joints.{j}")),
                    format!("{}: no joint named '{j}'", robot.file.display()),
                ));
            }
        }
        for l in b.links.keys() {
            if robot.link_index(l).is_none() {
                return Err(err(
                    field(&format!("links.{l}")),
                    format!("{}: no link named '{l}'", robot.file.display()),
                ));
            }
        }
        let twice = uses[&paths[i]] > 1;
        let base = iso(&b.pose.xyz, &b.pose.rpy);
        let q0 = b.joints.clone();
        let moving = !b.joint_motion.is_empty();
        let (lin, ang) = (vec3(&b.velocity), vec3(&b.angular_velocity));
        let twist = lin != Vector3::zeros() || ang != Vector3::zeros();
        let link_name = |l: &str| {
            if twice {
                format!("{}_{}", ros_name(&b.name), ros_name(l))
            } else {
                ros_name(l)
            }
        };
        // The scene's motion of this robot: base pose and joint positions at time t.
        let script: Script = {
            let (motion, q0) = (b.joint_motion.clone(), q0.clone());
            Arc::new(move |t: f64| {
                let mut q = q0.clone();
                for (j, m) in &motion {
                    *q.entry(j.clone()).or_insert(0.0) += m.amplitude
                        * (2.0 * std::f64::consts::PI * m.frequency * t + m.phase).sin();
                }
                let root = Isometry3::from_parts(
                    Translation3::from(base.translation.vector + lin * t),
                    UnitQuaternion::from_scaled_axis(ang * t) * base.rotation,
                );
                (root, q)
            })
        };
        // Links start where the joint motion puts them at t = 0 (a phase may offset it).
        let poses0 = robot.link_poses(&script(0.0).1);
        let mut rig_links: Vec<(String, Option<usize>)> = robot
            .links
            .iter()
            .map(|l| (link_name(&l.name), None))
            .collect();
        for (li, link) in robot.links.iter().enumerate() {
            let ls = b.links.get(&link.name);
            let kind = ls.and_then(|l| l.kind).unwrap_or(b.kind);
            let in_fluid = ls.and_then(|l| l.fluid).unwrap_or(b.fluid);
            if link.parts.is_empty() || !in_fluid {
                continue;
            }
            let name = link_name(&link.name);
            if !names.insert(name.clone()) {
                return Err(err(
                    field("name"),
                    format!("link name '{name}' is used twice in the scene"),
                ));
            }
            let pose = base * poses0[li];
            if D == 2 && !planar(&pose) {
                return Err(err(
                    field("pose"),
                    format!(
                        "{}: link '{}': a 2D scene needs links in the x–z plane (y = 0, rotations about y only)",
                        robot.file.display(),
                        link.name
                    ),
                ));
            }
            let sampled = match kind {
                LinkKind::Deformable => sampling::sample_volume(&link.parts, r0, dim, &link.name),
                _ => sampling::sample_surface(&link.parts, r0, h, dim, &link.name),
            }
            .map_err(|e| err(field("urdf"), format!("{}: {e}", robot.file.display())))?;
            out.warnings.extend(
                sampled
                    .warnings
                    .iter()
                    .map(|w| format!("{}: {w}", robot.file.display())),
            );
            let local: Vec<Vector3<f64>> = sampled.points.iter().map(|p| p.coords).collect();
            let body_kind = match kind {
                LinkKind::Fixed | LinkKind::Kinematic => BodyKind::Kinematic,
                LinkKind::Dynamic => BodyKind::Dynamic,
                LinkKind::Deformable => BodyKind::Deformable,
            };
            let mut body = Body::new(name.clone(), body_kind, local, pose);
            body.contact = ContactParams {
                restitution: b.contact.restitution,
                friction: b.contact.friction,
            };
            body.hold_until = b.release_time;
            body.volume = sampling::volume(&link.parts, dim) * depth;
            body.aabb = aabb(&link.parts);
            if kind != LinkKind::Deformable {
                body.shape = Some(Arc::new(sampling::LinkSdf::new(&link.parts, dim)));
            }
            body.applied_force = vec3(&b.applied_force);
            body.applied_torque = vec3(&b.applied_torque);
            // The drive: kinematic links follow joints and the root's twist; a deformable
            // body's pinned particles follow the same.
            let drive = if kind == LinkKind::Fixed || (!moving && !twist) {
                Drive::Fixed
            } else if !moving && robot.links.len() == 1 {
                Drive::Twist {
                    linear: lin,
                    angular: ang,
                }
            } else {
                let (robot, script) = (robot.clone(), Arc::clone(&script));
                Drive::Trajectory(Arc::new(move |t: f64| {
                    let (root, q) = script(t);
                    root * robot.link_poses(&q)[li]
                }))
            };
            let density = ls.and_then(|l| l.density).or(b.density);
            if matches!(kind, LinkKind::Dynamic | LinkKind::Deformable) {
                let (mass, com, inertia) = match (density, &link.inertial) {
                    (Some(rho), _) => {
                        let mp = sampling::mass_properties(&link.parts, rho, dim);
                        (mp.mass * depth, mp.com.coords, mp.inertia * depth)
                    }
                    (None, Some(inr)) => {
                        let r = inr.origin.rotation.to_rotation_matrix();
                        (
                            inr.mass,
                            inr.origin.translation.vector,
                            r.matrix() * inr.inertia * r.matrix().transpose(),
                        )
                    }
                    (None, None) => {
                        return Err(err(
                            field("density"),
                            format!(
                                "{}: link '{}' is {:?} but has no <inertial> and the scene gives no density",
                                robot.file.display(),
                                link.name,
                                kind
                            ),
                        ))
                    }
                };
                if !(mass.is_finite() && mass > 0.0) {
                    return Err(err(
                        field("density"),
                        format!(
                            "{}: link '{}': mass must be positive, got {mass}",
                            robot.file.display(),
                            link.name
                        ),
                    ));
                }
                body.mass = mass;
                body.com = com;
                body.inertia = inertia;
            }
            if kind == LinkKind::Deformable {
                let n = body.local.len();
                let pm = vec![body.mass / n as f64; n];
                let pinned: Vec<bool> = body
                    .local
                    .iter()
                    .map(|p| {
                        b.msm.pinned.as_ref().is_some_and(|bx| {
                            (0..3).all(|k| {
                                let (lo, hi) = (
                                    bx.min[k.min(bx.min.len() - 1)],
                                    bx.max[k.min(bx.max.len() - 1)],
                                );
                                p[k] >= lo && p[k] <= hi
                            })
                        })
                    })
                    .collect();
                let params = MsmParams {
                    alpha: b.msm.alpha,
                    cluster_radius: b.msm.cluster_radius,
                    linear_beta: b.msm.linear_beta,
                    damping: b.msm.damping,
                };
                let model =
                    ShapeMatching::new(body.local.clone(), pm.clone(), pinned, &params, dim);
                let x: Vec<Vector3<f64>> = body
                    .local
                    .iter()
                    .map(|p| (pose * Point3::from(*p)).coords)
                    .collect();
                body.deformable = Some(Deformable {
                    model,
                    params,
                    u: vec![Vector3::zeros(); n],
                    x,
                    mass: pm,
                });
            }
            body.drive = drive;
            check_inside(&body, domain, r0).map_err(|m| {
                err(
                    field("pose"),
                    format!("{}: link '{}': {m}", robot.file.display(), link.name),
                )
            })?;
            if kind == LinkKind::Kinematic {
                rig_links[li].1 = Some(out.bodies.list.len());
            }
            out.shapes.push(link.parts.clone());
            out.bodies.list.push(body);
        }
        // The chain that poses this robot's links from a base pose and joint positions, for
        // commands from outside; the script is the one the link drives above follow.
        let fk_robot = robot.clone();
        let fk: ForwardKinematics = Arc::new(move |q: &JointPositions| fk_robot.link_poses(q));
        out.bodies.rigs.push(Rig::new(
            b.name.clone(),
            link_name(&robot.links[robot.root].name),
            robot
                .movable_joints()
                .iter()
                .map(|j| j.name.clone())
                .collect(),
            rig_links,
            fk,
            script,
            std::fs::read_to_string(&robot.file).unwrap_or_default(),
        ));
    }
    Ok(out)
}

/// Bounding box of a link's parts in the link frame.
fn aabb(parts: &[Part]) -> (Vector3<f64>, Vector3<f64>) {
    use crate::sim::geometry::Shape;
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in parts {
        let corners: Vec<Vector3<f64>> = match &p.shape {
            Shape::Box { size } => (0..8)
                .map(|i| {
                    Vector3::new(
                        if i & 1 == 0 { -0.5 } else { 0.5 },
                        if i & 2 == 0 { -0.5 } else { 0.5 },
                        if i & 4 == 0 { -0.5 } else { 0.5 },
                    )
                    .component_mul(size)
                })
                .collect(),
            Shape::Sphere { radius } => (0..8)
                .map(|i| {
                    Vector3::new(
                        if i & 1 == 0 { -1.0 } else { 1.0 },
                        if i & 2 == 0 { -1.0 } else { 1.0 },
                        if i & 4 == 0 { -1.0 } else { 1.0 },
                    ) * *radius
                })
                .collect(),
            Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                let cap = if matches!(p.shape, Shape::Capsule { .. }) {
                    *radius
                } else {
                    0.0
                };
                (0..8)
                    .map(|i| {
                        Vector3::new(
                            if i & 1 == 0 { -radius } else { *radius },
                            if i & 2 == 0 { -radius } else { *radius },
                            if i & 4 == 0 {
                                -0.5 * length - cap
                            } else {
                                0.5 * length + cap
                            },
                        )
                    })
                    .collect()
            }
            Shape::Mesh { vertices, .. } => vertices.iter().map(|v| v.coords).collect(),
        };
        for c in corners {
            let w = (p.origin * Point3::from(c)).coords;
            lo = lo.inf(&w);
            hi = hi.sup(&w);
        }
    }
    (lo, hi)
}

/// A link pose lies in the x–z plane: y = 0 and rotation about y only.
/// True when a pose keeps a link in the x–z plane (y = 0, rotation about y only): 2D scenes.
pub fn planar(p: &Isometry3<f64>) -> bool {
    let y = p.rotation * Vector3::y();
    p.translation.vector.y.abs() < 1e-9 && (y - Vector3::y()).norm() < 1e-9
}

/// A body that starts with a film of water under three particles thick between it and a tank
/// face (its surface lies r0/2 beyond its outermost particles), with fluid in that film.
/// Measured on the floating block validation case: over a 1 r0 film the
/// released block never moved, the film carrying exactly its weight; over a 2 r0 film the
/// settling water tripped the guard.
pub fn thin_film<const D: usize>(
    b: &Body,
    domain: &Domain<D>,
    r0: f64,
    fluid: &[Vect<D>],
) -> Option<String> {
    let axes = space_axes::<D>();
    let points = b.particle_positions();
    let bound = |a: usize| {
        points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[a]), h.max(p[a]))
            })
    };
    let extent: Vec<(f64, f64)> = axes.iter().map(|&a| bound(a)).collect();
    let mut worst: Option<(f64, usize, &str)> = None;
    for (k, &a) in axes.iter().enumerate() {
        if domain.periodic[k] {
            continue;
        }
        let (lo, hi) = (domain.lo[k] as f64, domain.hi[k] as f64);
        let (low, high) = extent[k];
        for (gap, face, below) in [
            (low - lo - 0.5 * r0, "min", true),
            (hi - high - 0.5 * r0, "max", false),
        ] {
            // A body resting on the face (no film) is fine, and so is one with no water there.
            let wet = || {
                fluid.iter().any(|x| {
                    let p = from_sim::<D>(x);
                    let beyond = if below { p[a] < low } else { p[a] > high };
                    beyond
                        && axes
                            .iter()
                            .enumerate()
                            .all(|(m, &o)| o == a || (extent[m].0..=extent[m].1).contains(&p[o]))
                })
            };
            if gap > 0.25 * r0 && gap < 2.75 * r0 && worst.is_none_or(|w| gap < w.0) && wet() {
                worst = Some((gap, a, face));
            }
        }
    }
    worst.map(|(gap, a, face)| {
        format!(
            "link '{}' starts {:.2} mm ({:.1} particle spacings) from the tank's {}-{face} face: a \
             water film under 3 spacings thick is not resolved, so the body may stick to the face \
             or the settling water may trip the guard; start it on the face (no water under it) \
             or 3 or more spacings off",
            b.name,
            gap * 1e3,
            gap / r0,
            ["x", "y", "z"][a]
        )
    })
}

/// Every particle of the body inside the tank (along axes with walls).
fn check_inside<const D: usize>(b: &Body, domain: &Domain<D>, r0: f64) -> Result<(), String> {
    let axes = space_axes::<D>();
    for p in b.particle_positions() {
        for (k, &a) in axes.iter().enumerate() {
            if domain.periodic[k] {
                continue;
            }
            let (lo, hi) = (domain.lo[k] as f64, domain.hi[k] as f64);
            if p[a] < lo + 0.25 * r0 || p[a] > hi - 0.25 * r0 {
                return Err(format!(
                    "lies outside the tank: a particle at {:.4} on axis {} is beyond [{lo}, {hi}]",
                    p[a],
                    ["x", "y", "z"][a]
                ));
            }
        }
    }
    Ok(())
}

/// Removes fluid particles inside a body, closer than about r0/2 to its surface (fluid on the
/// lattice at exactly r0/2 outside a face stays), or closer than 0.9 r0 to one of its particles
/// (curved bodies do not line up with the fluid lattice; a particle that starts that close is
/// over-dense and PCISPH's first correction then throws it). Fluid spawned in a body is the most
/// reported cause of explosions in other SPH tools. Returns how many were removed.
pub fn clear_fluid<const D: usize>(
    fluid: &mut Vec<Vect<D>>,
    built: &BuiltBodies,
    r0: f64,
) -> usize {
    let before = fluid.len();
    let sdf: Vec<sampling::LinkSdf> = built
        .shapes
        .iter()
        .map(|p| sampling::LinkSdf::new(p, D))
        .collect();
    // Body particles hashed by cell of size r0, in the world frame.
    let cell =
        |p: &Vector3<f64>| -> [i64; 3] { std::array::from_fn(|k| (p[k] / r0).floor() as i64) };
    let mut hash: std::collections::HashMap<[i64; 3], Vec<Vector3<f64>>> = Default::default();
    let mut info: Vec<(Isometry3<f64>, Vector3<f64>, f64)> = Vec::new();
    for b in &built.bodies.list {
        let pts = &b.local;
        let c = pts.iter().sum::<Vector3<f64>>() / pts.len().max(1) as f64;
        let r = pts.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
        info.push((b.pose.inverse(), c, r + r0));
        for p in b.particle_positions() {
            hash.entry(cell(&p)).or_default().push(p);
        }
    }
    let near_particle = |p: &Vector3<f64>| {
        let c = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = hash.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        if v.iter().any(|q| (q - p).norm_squared() < 0.81 * r0 * r0) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    };
    fluid.retain(|x| {
        let p = from_sim::<D>(x);
        for (k, (inv, c, r)) in info.iter().enumerate() {
            let local = inv * Point3::from(p);
            if (local.coords - c).norm() > *r {
                continue;
            }
            if sdf[k].distance(&local) < 0.45 * r0 {
                return false;
            }
        }
        !near_particle(&p)
    });
    before - fluid.len()
}
