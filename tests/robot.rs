//! Robot loader tests: URDF parsing, geometry, mesh URIs, forward kinematics, error messages,
//! the shipped bodies in urdf/ and ROS link names.

use std::collections::{BTreeMap, HashMap};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use fluid_node::robot::{ros_name, JointKind, LoadOptions, Robot, RobotError, SearchEnv};
use fluid_node::sim::geometry::Shape;
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

fn urdf_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf")
}

fn meshes_dir() -> PathBuf {
    urdf_dir().join("meshes")
}

/// The scene's package map: `fluid_node` → urdf/.
fn shipped_opts() -> LoadOptions {
    let mut opts = LoadOptions::default();
    opts.package_map.insert("fluid_node".into(), urdf_dir());
    opts
}

/// No ROS search path: tests do not depend on (or change) the process environment.
fn no_env() -> SearchEnv {
    SearchEnv::default()
}

fn load_shipped(name: &str) -> Robot {
    let path = urdf_dir().join(name);
    Robot::load_with_env(&path, &shipped_opts(), &no_env())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A fresh, empty directory under the system temp dir, unique to this test and process.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fluid_node_robot_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A one-link robot whose collision geometry is `geometry` (the inside of `<geometry>`).
fn one_link(geometry: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="t">
  <link name="thing">
    <collision>
      <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
      <geometry>{geometry}</geometry>
    </collision>
  </link>
</robot>
"#
    )
}

fn from_xml(xml: &str, file: &Path, opts: &LoadOptions, env: &SearchEnv) -> Robot {
    Robot::from_xml_with_env(xml, file, opts, env).unwrap_or_else(|e| panic!("{e}"))
}

fn error(xml: &str, file: &Path, opts: &LoadOptions, env: &SearchEnv) -> String {
    match Robot::from_xml_with_env(xml, file, opts, env) {
        Ok(_) => panic!("expected an error for:\n{xml}"),
        Err(e) => e.to_string(),
    }
}

fn bounding_box(shape: &Shape) -> (Point3<f64>, Point3<f64>) {
    let Shape::Mesh { vertices, .. } = shape else {
        panic!("not a mesh: {shape:?}")
    };
    let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
    let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
    for v in vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    (lo, hi)
}

fn assert_close(a: Vector3<f64>, b: Vector3<f64>, what: &str) {
    assert!((a - b).norm() < 1e-9, "{what}: {a:?} vs {b:?}");
}

/// Rotation by `angle` about +y: the arm's joints.
fn ry(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle)
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics

#[test]
fn two_link_arm_forward_kinematics() {
    let arm = load_shipped("two_link_arm.urdf");
    // From the URDF: shoulder 0.1 m above the base frame, upper arm 0.2 m, forearm 0.15 m.
    let (h, l1, l2) = (0.1, 0.2, 0.15);
    let idx = |n: &str| arm.link_index(n).unwrap_or_else(|| panic!("link {n}"));
    let (base, upper, fore, blade) = (idx("base"), idx("upper_arm"), idx("forearm"), idx("blade"));
    assert_eq!(arm.root, base);
    for (q1, q2) in [
        (0.0, 0.0),
        (FRAC_PI_2, 0.0),
        (FRAC_PI_4, -FRAC_PI_2),
        (-1.0, 2.0),
    ] {
        let q = BTreeMap::from([("shoulder".to_string(), q1), ("elbow".to_string(), q2)]);
        let poses = arm.link_poses(&q);
        assert_eq!(poses.len(), arm.links.len());
        // Closed form, planar arm in x-z: R_y(q) takes +x to (cos q, 0, -sin q).
        let dir = |a: f64| Vector3::new(a.cos(), 0.0, -a.sin());
        let shoulder = Vector3::new(0.0, 0.0, h);
        let elbow = shoulder + l1 * dir(q1);
        let tip = elbow + l2 * dir(q1 + q2);
        let what = format!("q = ({q1}, {q2})");
        assert_eq!(poses[base], Isometry3::identity(), "{what}");
        assert_close(poses[upper].translation.vector, shoulder, &what);
        assert_close(poses[fore].translation.vector, elbow, &what);
        assert_close(poses[blade].translation.vector, tip, &what);
        assert!(poses[upper].rotation.angle_to(&ry(q1)) < 1e-9, "{what}");
        assert!(poses[fore].rotation.angle_to(&ry(q1 + q2)) < 1e-9, "{what}");
        assert!(
            poses[blade].rotation.angle_to(&ry(q1 + q2)) < 1e-9,
            "{what}"
        );
        // A point of the forearm's frame maps as the closed form says.
        let p = poses[fore] * Point3::new(0.1, 0.0, 0.0);
        assert_close(p.coords, elbow + 0.1 * dir(q1 + q2), &what);
    }
}

#[test]
fn joint_limits_clamp_and_missing_joints_are_zero() {
    let arm = load_shipped("two_link_arm.urdf");
    let elbow = arm.joints.iter().find(|j| j.name == "elbow").unwrap();
    let JointKind::Revolute { lower, upper } = elbow.kind else {
        panic!("elbow is {:?}", elbow.kind)
    };
    assert!(lower < 0.0 && upper > 0.0);
    let fore = arm.link_index("forearm").unwrap();
    let at = |q2: f64| arm.link_poses(&BTreeMap::from([("elbow".to_string(), q2)]))[fore];
    let blade = arm.link_index("blade").unwrap();
    let beyond = arm.link_poses(&BTreeMap::from([("elbow".to_string(), upper + 1.0)]));
    let at_limit = arm.link_poses(&BTreeMap::from([("elbow".to_string(), upper)]));
    assert!(beyond[blade].rotation.angle_to(&at_limit[blade].rotation) < 1e-12);
    assert!((beyond[blade].translation.vector - at_limit[blade].translation.vector).norm() < 1e-12);
    assert!(beyond[blade].rotation.angle_to(&ry(upper)) < 1e-9);
    // The elbow joint moves the blade, not the forearm's origin.
    assert_close(
        at(1.0).translation.vector,
        at(0.0).translation.vector,
        "forearm origin",
    );
    // Unknown names are ignored; missing joints sit at 0.
    let zero = arm.link_poses(&BTreeMap::new());
    let other = arm.link_poses(&BTreeMap::from([("no_such_joint".to_string(), 1.0)]));
    assert_eq!(zero, other);
}

#[test]
fn prismatic_and_continuous_joints() {
    let xml = r#"<robot name="r">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="slide" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 2"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="b"/><child link="c"/><origin xyz="0 1 0"/><axis xyz="1 0 0"/>
  </joint>
</robot>"#;
    let r = from_xml(
        xml,
        Path::new("inline.urdf"),
        &LoadOptions::default(),
        &no_env(),
    );
    assert_eq!(r.movable_joints().len(), 2);
    let q = BTreeMap::from([("slide".to_string(), 0.8), ("spin".to_string(), 7.0)]);
    let poses = r.link_poses(&q);
    let (b, c) = (r.link_index("b").unwrap(), r.link_index("c").unwrap());
    // The axis is normalised and the slide clamps at 0.5.
    assert_close(
        poses[b].translation.vector,
        Vector3::new(1.0, 0.0, 0.5),
        "slide",
    );
    assert_close(
        poses[c].translation.vector,
        Vector3::new(1.0, 1.0, 0.5),
        "spin origin",
    );
    let want = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 7.0);
    assert!(
        poses[c].rotation.angle_to(&want) < 1e-9,
        "continuous joints do not clamp"
    );
}

// ---------------------------------------------------------------------------------------------
// Geometry

#[test]
fn primitive_geometries_load_with_their_origin() {
    let file = Path::new("inline.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    let cases: [(&str, Shape); 4] = [
        (
            r#"<box size="0.1 0.2 0.3"/>"#,
            Shape::Box {
                size: Vector3::new(0.1, 0.2, 0.3),
            },
        ),
        (r#"<sphere radius="0.05"/>"#, Shape::Sphere { radius: 0.05 }),
        (
            r#"<cylinder radius="0.04" length="0.2"/>"#,
            Shape::Cylinder {
                radius: 0.04,
                length: 0.2,
            },
        ),
        (
            r#"<capsule radius="0.03" length="0.1"/>"#,
            Shape::Capsule {
                radius: 0.03,
                length: 0.1,
            },
        ),
    ];
    for (geometry, want) in cases {
        let r = from_xml(&one_link(geometry), file, &opts, &env);
        assert_eq!(r.name, "t");
        assert_eq!(r.links.len(), 1);
        let link = &r.links[0];
        assert_eq!(link.name, "thing");
        assert_eq!(link.parts.len(), 1, "{geometry}");
        assert_eq!(link.parts[0].shape, want, "{geometry}");
        let origin = link.parts[0].origin;
        assert_close(
            origin.translation.vector,
            Vector3::new(0.1, 0.2, 0.3),
            geometry,
        );
        // rpy yaw π/2 turns x to y
        assert_close(origin.rotation * Vector3::x(), Vector3::y(), geometry);
        assert!(link.inertial.is_none());
    }
}

#[test]
fn all_geometries_kept_and_visual_used_without_collision() {
    let xml = r#"<robot name="r">
  <link name="two">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/>
      <inertia ixx="1" ixy="0.1" ixz="0.2" iyy="3" iyz="0.3" izz="4"/></inertial>
    <visual><geometry><sphere radius="9"/></geometry></visual>
    <collision><geometry><box size="1 1 1"/></geometry></collision>
    <collision><origin xyz="0 0 1"/><geometry><sphere radius="0.5"/></geometry></collision>
  </link>
  <link name="vis">
    <visual><geometry><sphere radius="0.25"/></geometry></visual>
  </link>
  <joint name="j" type="fixed"><parent link="two"/><child link="vis"/></joint>
</robot>"#;
    let r = from_xml(xml, Path::new("x.urdf"), &LoadOptions::default(), &no_env());
    let two = &r.links[r.link_index("two").unwrap()];
    assert_eq!(two.parts.len(), 2, "both collisions, not the visual");
    assert_eq!(two.parts[1].shape, Shape::Sphere { radius: 0.5 });
    assert_close(
        two.parts[1].origin.translation.vector,
        Vector3::z(),
        "second collision",
    );
    let inertial = two.inertial.expect("inertial");
    assert_eq!(inertial.mass, 2.0);
    assert_close(
        inertial.origin.translation.vector,
        Vector3::new(0.0, 0.0, 0.1),
        "com",
    );
    assert_eq!(inertial.inertia[(0, 1)], 0.1);
    assert_eq!(inertial.inertia[(1, 0)], 0.1);
    assert_eq!(inertial.inertia[(2, 1)], 0.3);
    assert_eq!(inertial.inertia[(2, 2)], 4.0);
    let vis = &r.links[r.link_index("vis").unwrap()];
    assert_eq!(vis.parts.len(), 1);
    assert_eq!(vis.parts[0].shape, Shape::Sphere { radius: 0.25 });
    assert!(r.movable_joints().is_empty());
}

#[test]
fn stl_obj_and_dae_meshes_load_with_scale() {
    // Relative paths resolve against the URDF's directory: here urdf/, so meshes/... works.
    let file = urdf_dir().join("inline_test.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    let cases = [
        // (file, its bounding box unscaled)
        (
            "meshes/arm_link.stl",
            [0.0, -0.015, -0.015],
            [0.2, 0.015, 0.015],
        ),
        ("meshes/cube.dae", [-0.5; 3], [0.5; 3]),
        (
            "meshes/fish.obj",
            [-0.15, f64::NAN, f64::NAN],
            [0.15, f64::NAN, f64::NAN],
        ),
    ];
    let scale = Vector3::new(2.0, 0.5, 3.0);
    for (mesh, lo, hi) in cases {
        let plain = from_xml(
            &one_link(&format!(r#"<mesh filename="{mesh}"/>"#)),
            &file,
            &opts,
            &env,
        );
        let scaled = from_xml(
            &one_link(&format!(r#"<mesh filename="{mesh}" scale="2 0.5 3"/>"#)),
            &file,
            &opts,
            &env,
        );
        let (plo, phi) = bounding_box(&plain.links[0].parts[0].shape);
        let (slo, shi) = bounding_box(&scaled.links[0].parts[0].shape);
        for k in 0..3 {
            if !lo[k].is_nan() {
                assert!(
                    (plo[k] - lo[k]).abs() < 1e-6,
                    "{mesh}: min[{k}] = {}",
                    plo[k]
                );
                assert!(
                    (phi[k] - hi[k]).abs() < 1e-6,
                    "{mesh}: max[{k}] = {}",
                    phi[k]
                );
            }
            assert!(
                (slo[k] - scale[k] * plo[k]).abs() < 1e-9,
                "{mesh}: scaled min[{k}]"
            );
            assert!(
                (shi[k] - scale[k] * phi[k]).abs() < 1e-9,
                "{mesh}: scaled max[{k}]"
            );
        }
        assert_close(
            scaled.links[0].parts[0].origin.translation.vector,
            Vector3::new(0.1, 0.2, 0.3),
            mesh,
        );
        let Shape::Mesh { triangles, .. } = &plain.links[0].parts[0].shape else {
            unreachable!()
        };
        assert!(!triangles.is_empty());
    }
}

#[test]
fn mirroring_scale_keeps_meshes_outward() {
    let file = urdf_dir().join("inline_test.urdf");
    let xml = one_link(r#"<mesh filename="meshes/cube.dae" scale="-1 1 1"/>"#);
    let r = from_xml(&xml, &file, &LoadOptions::default(), &no_env());
    assert!(signed_volume(&r.links[0].parts[0].shape) > 0.0);
}

/// Volume enclosed by a triangle mesh, positive when its triangles are counter-clockwise seen
/// from outside (divergence theorem).
fn signed_volume(shape: &Shape) -> f64 {
    let Shape::Mesh {
        vertices,
        triangles,
    } = shape
    else {
        panic!("not a mesh")
    };
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// Every undirected edge is shared by exactly two triangles, which use it in opposite
/// directions (closed and consistently oriented).
fn assert_closed(shape: &Shape, what: &str) {
    let Shape::Mesh { triangles, .. } = shape else {
        panic!("{what}: not a mesh")
    };
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *directed.entry((a, b)).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "{what}: edge {a}-{b} used twice in one direction");
        assert_eq!(
            directed.get(&(b, a)),
            Some(&1),
            "{what}: edge {a}-{b} has no twin"
        );
    }
}

#[test]
fn fish_mesh_is_closed_and_outward() {
    let fish = load_shipped("fish.urdf");
    let shape = &fish.links[0].parts[0].shape;
    assert_closed(shape, "fish.obj");
    let volume = signed_volume(shape);
    assert!(volume > 0.0, "fish volume {volume}: triangles wound inward");
    let (lo, hi) = bounding_box(shape);
    let length = hi.x - lo.x;
    assert!((length - 0.3).abs() < 0.01, "fish length {length}");
    assert!(
        hi.y - lo.y < length / 3.0 && hi.z - lo.z < length / 3.0,
        "streamlined"
    );
    // The URDF's mass is the mesh's volume at 1000 kg/m³ (neutral buoyancy).
    let mass = fish.links[0].inertial.unwrap().mass;
    assert!(
        (mass - 1000.0 * volume).abs() < 1e-3 * mass,
        "{mass} vs {volume}"
    );
}

#[test]
fn arm_meshes_are_closed_and_outward() {
    let arm = load_shipped("two_link_arm.urdf");
    for link in &arm.links {
        for part in &link.parts {
            if let Shape::Mesh { .. } = part.shape {
                assert_closed(&part.shape, &link.name);
                assert!(signed_volume(&part.shape) > 0.0, "{}", link.name);
            }
        }
    }
    // forearm = arm_link.stl scaled 0.75 along x
    let fore = &arm.links[arm.link_index("forearm").unwrap()];
    let (lo, hi) = bounding_box(&fore.parts[0].shape);
    assert!(
        (hi.x - lo.x - 0.15).abs() < 1e-6,
        "forearm length {}",
        hi.x - lo.x
    );
}

#[test]
fn every_shipped_urdf_loads() {
    let mut names: Vec<String> = std::fs::read_dir(urdf_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension() == Some(OsStr::new("urdf")))
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for want in [
        "box.urdf",
        "cylinder.urdf",
        "elastic_bar.urdf",
        "fish.urdf",
        "paddle.urdf",
        "propeller.urdf",
        "sphere.urdf",
        "two_link_arm.urdf",
    ] {
        assert!(names.iter().any(|n| n == want), "urdf/{want} missing");
    }
    for name in &names {
        let robot = load_shipped(name);
        for link in &robot.links {
            assert!(
                link.inertial.is_some(),
                "{name}: link {} has no inertial",
                link.name
            );
            assert!(link.inertial.unwrap().mass > 0.0, "{name}: {}", link.name);
            assert!(
                !link.parts.is_empty(),
                "{name}: link {} has no geometry",
                link.name
            );
        }
    }
    let sphere = load_shipped("sphere.urdf");
    assert_eq!(
        sphere.links[0].parts[0].shape,
        Shape::Sphere { radius: 0.05 }
    );
    let cube = load_shipped("box.urdf");
    assert_eq!(
        cube.links[0].parts[0].shape,
        Shape::Box {
            size: Vector3::repeat(0.1)
        }
    );
    let arm = load_shipped("two_link_arm.urdf");
    let movable: Vec<&str> = arm
        .movable_joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(movable, ["shoulder", "elbow"]);
    for j in arm.movable_joints() {
        assert_close(j.axis.into_inner(), Vector3::y(), &j.name);
    }
}

#[test]
fn propeller_blades_turn_about_y() {
    let prop = load_shipped("propeller.urdf");
    let parts = &prop.links[0].parts;
    let blades: Vec<_> = parts
        .iter()
        .filter(|p| matches!(p.shape, Shape::Box { .. }))
        .collect();
    assert!((2..=4).contains(&blades.len()), "{} blades", blades.len());
    let n = blades.len() as f64;
    for (k, b) in blades.iter().enumerate() {
        // in the y = 0 plane, at equal angles about y
        let c = b.origin.translation.vector;
        assert!(c.y.abs() < 1e-12, "blade {k} off the y = 0 plane");
        let radial = b.origin.rotation * Vector3::x();
        let phi = 2.0 * PI * k as f64 / n;
        assert_close(
            radial,
            Vector3::new(phi.cos(), 0.0, -phi.sin()),
            "blade radial axis",
        );
        assert!(c.normalize().dot(&radial) > 0.999);
    }
    // the hub's axis is y
    let hub = parts
        .iter()
        .find(|p| matches!(p.shape, Shape::Cylinder { .. }))
        .unwrap();
    let axis = hub.origin.rotation * Vector3::z();
    assert!(axis.cross(&Vector3::y()).norm() < 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Mesh URIs

/// A package `pkg` with meshes/m.stl (a copy of arm_link.stl) under `root/<layout>`.
fn make_package(root: &Path, package_dir: &Path) -> PathBuf {
    let dir = root.join(package_dir).join("meshes");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("m.stl");
    std::fs::copy(meshes_dir().join("arm_link.stl"), &mesh).unwrap();
    mesh
}

fn loads_mesh(xml_uri: &str, file: &Path, opts: &LoadOptions, env: &SearchEnv) {
    let r = from_xml(
        &one_link(&format!(r#"<mesh filename="{xml_uri}"/>"#)),
        file,
        opts,
        env,
    );
    let (lo, hi) = bounding_box(&r.links[0].parts[0].shape);
    assert!((hi.x - lo.x - 0.2).abs() < 1e-6, "{xml_uri}");
}

#[test]
fn package_uri_via_package_map() {
    let root = temp_dir("map");
    make_package(&root, Path::new("anywhere"));
    let mut opts = LoadOptions::default();
    opts.package_map.insert("pkg".into(), root.join("anywhere"));
    loads_mesh(
        "package://pkg/meshes/m.stl",
        Path::new("/nonexistent/r.urdf"),
        &opts,
        &no_env(),
    );
}

#[test]
fn package_uri_via_ament_prefix_path() {
    let root = temp_dir("ament");
    make_package(&root, Path::new("install/share/pkg"));
    let ament = std::env::join_paths([root.join("elsewhere"), root.join("install")]).unwrap();
    let env = SearchEnv::from_vars(Some(&ament), None);
    let file = Path::new("/nonexistent/r.urdf");
    loads_mesh(
        "package://pkg/meshes/m.stl",
        file,
        &LoadOptions::default(),
        &env,
    );
}

#[test]
fn search_env_in_load_options_is_used() {
    let root = temp_dir("opts_env");
    make_package(&root, Path::new("install/share/pkg"));
    let opts = LoadOptions {
        search_env: Some(SearchEnv::from_vars(
            Some(root.join("install").as_os_str()),
            None,
        )),
        ..Default::default()
    };
    let xml = one_link(r#"<mesh filename="package://pkg/meshes/m.stl"/>"#);
    let r = Robot::from_xml(&xml, Path::new("/nonexistent/r.urdf"), &opts).unwrap();
    assert_eq!(r.links[0].parts.len(), 1);
}

#[test]
fn package_uri_via_ros_package_path() {
    let root = temp_dir("rospath");
    make_package(&root, Path::new("ws/src/pkg"));
    let file = Path::new("/nonexistent/r.urdf");
    // a directory that holds the package
    let parent = root.join("ws/src").into_os_string();
    let env = SearchEnv::from_vars(None, Some(&parent));
    loads_mesh(
        "package://pkg/meshes/m.stl",
        file,
        &LoadOptions::default(),
        &env,
    );
    // the package directory itself
    let itself = root.join("ws/src/pkg").into_os_string();
    let env = SearchEnv::from_vars(None, Some(&itself));
    loads_mesh(
        "package://pkg/meshes/m.stl",
        file,
        &LoadOptions::default(),
        &env,
    );
}

#[test]
fn package_map_is_searched_before_the_environment() {
    let root = temp_dir("order");
    let mesh = make_package(&root, Path::new("mapped"));
    // Under AMENT_PREFIX_PATH, a same-named file that is not a mesh: loading it would fail.
    let bad = root.join("install/share/pkg/meshes");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("m.stl"), "not an stl").unwrap();
    let mut opts = LoadOptions::default();
    opts.package_map.insert("pkg".into(), root.join("mapped"));
    let env = SearchEnv::from_vars(Some(root.join("install").as_os_str()), None);
    loads_mesh(
        "package://pkg/meshes/m.stl",
        Path::new("/x/r.urdf"),
        &opts,
        &env,
    );
    // Without the map entry the environment's file is used, and it is not a mesh.
    let msg = error(
        &one_link(r#"<mesh filename="package://pkg/meshes/m.stl"/>"#),
        Path::new("/x/r.urdf"),
        &LoadOptions::default(),
        &env,
    );
    assert!(
        msg.contains(&bad.join("m.stl").display().to_string()),
        "{msg}"
    );
    assert!(mesh.is_file());
}

#[test]
fn file_uri_and_relative_paths() {
    let root = temp_dir("file");
    let mesh = make_package(&root, Path::new("robot"));
    let (opts, env) = (LoadOptions::default(), no_env());
    let uri = format!("file://{}", mesh.display());
    loads_mesh(&uri, Path::new("/nonexistent/r.urdf"), &opts, &env);
    // relative to the URDF file's directory
    let urdf = root.join("robot/r.urdf");
    loads_mesh("meshes/m.stl", &urdf, &opts, &env);
    // an absolute plain path
    loads_mesh(
        &mesh.display().to_string(),
        Path::new("/nonexistent/r.urdf"),
        &opts,
        &env,
    );
    // and Robot::load reads the file from disk, resolving against its own directory
    std::fs::write(&urdf, one_link(r#"<mesh filename="meshes/m.stl"/>"#)).unwrap();
    let r = Robot::load_with_env(&urdf, &opts, &env).unwrap();
    assert_eq!(r.file, urdf);
}

// ---------------------------------------------------------------------------------------------
// Errors

#[test]
fn malformed_xml_names_file_and_line() {
    let file = Path::new("urdf/broken.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    let mismatched =
        "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\">\n  </lnk>\n</robot>\n";
    let msg = error(mismatched, file, &opts, &env);
    assert!(msg.starts_with("urdf/broken.urdf: "), "{msg}");
    assert!(msg.contains("line 4"), "{msg}");
    let unquoted = "<robot name=\"r\">\n\n  <link name=\"a/>\n</robot>\n";
    let msg = error(unquoted, file, &opts, &env);
    assert!(msg.starts_with("urdf/broken.urdf: "), "{msg}");
    assert!(msg.contains("line 3"), "{msg}");
    let garbage = "<robot name=\"r\">\n<link name=\"a\"/>\n<<\n</robot>";
    let msg = error(garbage, file, &opts, &env);
    assert!(msg.contains("line 3"), "{msg}");
    let unclosed = "<robot name=\"r\">\n<link name=\"a\">\n";
    let msg = error(unclosed, file, &opts, &env);
    assert!(
        msg.contains("malformed XML") && msg.contains("line 2"),
        "{msg}"
    );
}

#[test]
fn missing_mesh_lists_uri_and_every_place_searched() {
    let root = temp_dir("missing");
    let mut opts = LoadOptions::default();
    opts.package_map.insert("pkg".into(), root.join("mapped"));
    let ament = std::env::join_paths([root.join("a1"), root.join("a2")]).unwrap();
    let ros = std::env::join_paths([root.join("ws"), root.join("src/pkg")]).unwrap();
    let env = SearchEnv::from_vars(Some(&ament), Some(&ros));
    let uri = "package://pkg/meshes/gone.stl";
    let msg = error(
        &one_link(&format!(r#"<mesh filename="{uri}"/>"#)),
        Path::new("urdf/arm.urdf"),
        &opts,
        &env,
    );
    assert!(msg.starts_with("urdf/arm.urdf: link 'thing': "), "{msg}");
    assert!(msg.contains(uri), "{msg}");
    for place in [
        "mapped/meshes/gone.stl",
        "a1/share/pkg/meshes/gone.stl",
        "a2/share/pkg/meshes/gone.stl",
        "ws/pkg/meshes/gone.stl",
        "src/pkg/pkg/meshes/gone.stl",
        "src/pkg/meshes/gone.stl",
    ] {
        let full = root.join(place).display().to_string();
        assert!(msg.contains(&full), "{full} not in: {msg}");
    }
    // a relative path names the one place it looked
    let msg = error(
        &one_link(r#"<mesh filename="meshes/gone.obj"/>"#),
        &root.join("r.urdf"),
        &opts,
        &env,
    );
    let full = root.join("meshes/gone.obj").display().to_string();
    assert!(
        msg.contains("'meshes/gone.obj'") && msg.contains(&full),
        "{msg}"
    );
}

#[test]
fn unsupported_geometry_and_joints_are_named() {
    let file = Path::new("urdf/odd.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    let msg = error(
        &one_link(r#"<mesh filename="meshes/part.ply"/>"#),
        file,
        &opts,
        &env,
    );
    assert!(msg.starts_with("urdf/odd.urdf: link 'thing': "), "{msg}");
    assert!(
        msg.contains("part.ply") && msg.contains("not supported"),
        "{msg}"
    );
    let msg = error(
        &one_link(r#"<mesh filename="http://host/m.stl"/>"#),
        file,
        &opts,
        &env,
    );
    assert!(msg.starts_with("urdf/odd.urdf: link 'thing': "), "{msg}");
    assert!(msg.contains("http://"), "{msg}");
    // an unknown geometry element: urdf-rs rejects it; the message still names link and line
    let msg = error(&one_link("<cone radius=\"1\"/>"), file, &opts, &env);
    assert!(
        msg.starts_with("urdf/odd.urdf: link 'thing' (line 3)"),
        "{msg}"
    );
    assert!(msg.contains("cone"), "{msg}");
    let floating = r#"<robot name="r"><link name="a"/><link name="b"/>
  <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint></robot>"#;
    let msg = error(floating, file, &opts, &env);
    assert!(msg.starts_with("urdf/odd.urdf: joint 'free': "), "{msg}");
    assert!(msg.contains("floating"), "{msg}");
}

#[test]
fn zero_or_negative_sizes_are_rejected() {
    let file = Path::new("urdf/bad.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    for (geometry, field, value) in [
        (r#"<box size="0.1 0 0.1"/>"#, "box size", "0.1 0 0.1"),
        (r#"<box size="0.1 0.1 -0.1"/>"#, "box size", "-0.1"),
        (r#"<sphere radius="0"/>"#, "sphere radius", "0"),
        (r#"<sphere radius="-0.5"/>"#, "sphere radius", "-0.5"),
        (
            r#"<cylinder radius="0.1" length="0"/>"#,
            "cylinder length",
            "0",
        ),
        (
            r#"<cylinder radius="-1" length="1"/>"#,
            "cylinder radius",
            "-1",
        ),
        (r#"<capsule radius="0" length="1"/>"#, "capsule radius", "0"),
        (
            r#"<capsule radius="1" length="-1"/>"#,
            "capsule length",
            "-1",
        ),
        (
            r#"<mesh filename="meshes/cube.dae" scale="1 0 1"/>"#,
            "scale",
            "1 0 1",
        ),
    ] {
        let msg = error(&one_link(geometry), file, &opts, &env);
        assert!(msg.starts_with("urdf/bad.urdf: link 'thing': "), "{msg}");
        assert!(
            msg.contains(field) && msg.contains(value),
            "{geometry}: {msg}"
        );
    }
    let negative_mass = r#"<robot name="r"><link name="heavy"><inertial><mass value="-1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let msg = error(negative_mass, file, &opts, &env);
    assert!(
        msg.contains("link 'heavy'") && msg.contains("mass"),
        "{msg}"
    );
}

#[test]
fn meshes_without_triangles_are_rejected() {
    let root = temp_dir("empty");
    std::fs::write(root.join("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    let msg = error(
        &one_link(r#"<mesh filename="points.obj"/>"#),
        &root.join("r.urdf"),
        &LoadOptions::default(),
        &no_env(),
    );
    assert!(
        msg.contains("link 'thing'") && msg.contains("no triangles"),
        "{msg}"
    );
    assert!(
        msg.contains(&root.join("r.urdf").display().to_string()),
        "{msg}"
    );
}

#[test]
fn tree_errors_are_named() {
    let file = Path::new("t.urdf");
    let (opts, env) = (LoadOptions::default(), no_env());
    let two_roots = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint></robot>"#;
    let msg = error(two_roots, file, &opts, &env);
    assert!(msg.starts_with("t.urdf: ") && msg.contains("root"), "{msg}");
    assert!(msg.contains('a') && msg.contains('b'), "{msg}");
    let unknown = r#"<robot name="r"><link name="a"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>"#;
    let msg = error(unknown, file, &opts, &env);
    assert!(msg.contains("joint 'j'") && msg.contains("ghost"), "{msg}");
    let cycle = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="j2" type="fixed"><parent link="c"/><child link="b"/></joint></robot>"#;
    let msg = error(cycle, file, &opts, &env);
    assert!(msg.contains("cycle"), "{msg}");
    let inverted = r#"<robot name="r"><link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
  <limit lower="1" upper="-1" effort="1" velocity="1"/></joint></robot>"#;
    let msg = error(inverted, file, &opts, &env);
    assert!(msg.contains("joint 'j'") && msg.contains("limit"), "{msg}");
}

#[test]
fn unreadable_file_is_named() {
    let path = Path::new("/nonexistent/dir/robot.urdf");
    let err = Robot::load_with_env(path, &LoadOptions::default(), &no_env()).unwrap_err();
    assert!(matches!(err, RobotError::Read { .. }));
    assert!(
        err.to_string().contains("/nonexistent/dir/robot.urdf"),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// Names

#[test]
fn ros_names_are_sanitised() {
    for (urdf, ros) in [
        ("base_link", "base_link"),
        ("Link2", "Link2"),
        ("upper-arm", "upper_arm"),
        ("arm.link 1", "arm_link_1"),
        ("2nd_link", "_2nd_link"),
        ("9", "_9"),
        ("_hidden", "_hidden"),
        ("/ns/link", "_ns_link"),
        ("flüssig", "fl_ssig"),
        ("", "_"),
    ] {
        assert_eq!(ros_name(urdf), ros, "ros_name({urdf:?})");
    }
}
