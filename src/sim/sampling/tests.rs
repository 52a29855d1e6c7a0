//! Sampling checked against geometry: counts of the layered lattice, depths against the exact
//! signed distance, radii of the layers, spacings, and closed-form mass properties.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

use super::*;

const R0: f64 = 0.01;
const BAND: f64 = 2.0 * R0;

fn part(shape: Shape, origin: Isometry3<f64>) -> Part {
    Part { shape, origin }
}

fn at_origin(shape: Shape) -> Vec<Part> {
    vec![part(shape, Isometry3::identity())]
}

fn pose(t: [f64; 3], axis: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(axis.normalize() * angle),
    )
}

/// Nearest-neighbour distance of every point (brute force; small sets only).
fn nearest(points: &[Point3<f64>]) -> Vec<f64> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            points
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, q)| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

/// A closed box mesh, counter-clockwise seen from outside, 12 triangles; `skip` drops faces
/// (0..6: −x, +x, −y, +y, −z, +z) to make an open mesh.
fn box_mesh(size: Vector3<f64>, skip: &[usize]) -> Shape {
    let h = size * 0.5;
    let vertices: Vec<Point3<f64>> = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    // Quads listed counter-clockwise seen from outside.
    let faces: [[u32; 4]; 6] = [
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // −z
        [4, 5, 7, 6], // +z
    ];
    let mut triangles = Vec::new();
    for (f, q) in faces.iter().enumerate() {
        if !skip.contains(&f) {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
    }
    Shape::Mesh {
        vertices,
        triangles,
    }
}

/// Points of the layered lattice of a box with n cells per edge and `layers` layers.
fn layered_count(n: [usize; 3], layers: usize) -> usize {
    let inner = n.map(|k| k.saturating_sub(2 * layers));
    n.iter().product::<usize>() - inner.iter().product::<usize>()
}

#[test]
fn box_matches_the_layered_lattice() {
    let size = Vector3::new(0.2, 0.3, 0.1);
    let parts = vec![part(
        Shape::Box { size },
        pose([0.3, -0.1, 0.7], Vector3::new(1.0, 2.0, 3.0), 0.7),
    )];
    let s = sample_surface(&parts, R0, BAND, 3, "box").unwrap();
    assert_eq!(s.points.len(), layered_count([20, 30, 10], 2));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let depths: Vec<f64> = s
        .points
        .iter()
        .map(|p| -signed_distance(&parts, p))
        .collect();
    let (dmin, dmax) = min_max(&depths);
    assert!((dmin - 0.5 * R0).abs() < 1e-9, "outermost layer at {dmin}");
    assert!(dmax < BAND && dmin > 0.0);
    assert!((dmax - 1.5 * R0).abs() < 1e-9, "innermost layer at {dmax}");
    let (nmin, nmax) = min_max(&nearest(&s.points));
    assert!((nmin - R0).abs() < 1e-9 && (nmax - R0).abs() < 1e-9);
}

#[test]
fn box_with_uneven_edges_fits_the_cells() {
    // 20.5 and 9.7 cells: spacing adjusted per edge, outermost layer at half a cell.
    let size = Vector3::new(0.205, 0.2, 0.097);
    let parts = at_origin(Shape::Box { size });
    let s = sample_surface(&parts, R0, BAND, 3, "box").unwrap();
    let n = [21, 20, 10];
    assert_eq!(s.points.len(), layered_count(n, 2));
    let (nmin, nmax) = min_max(&nearest(&s.points));
    assert!(nmin > 0.95 * R0 && nmax < 1.05 * R0, "{nmin} {nmax}");
    for p in &s.points {
        let d = -signed_distance(&parts, p);
        assert!(d > 0.45 * R0 && d < 1.6 * R0, "depth {d}");
    }
}

#[test]
fn sphere_layers_on_their_radii_with_area_over_r0_squared_points() {
    let radius = 0.1;
    let c = Point3::new(0.1, 0.2, -0.3);
    let parts = vec![part(
        Shape::Sphere { radius },
        Isometry3::translation(c.x, c.y, c.z),
    )];
    let s = sample_surface(&parts, R0, BAND, 3, "ball").unwrap();
    let radii = [radius - 0.5 * R0, radius - 1.5 * R0];
    let mut count = [0usize; 2];
    for p in &s.points {
        let r = (p - c).norm();
        let l = radii
            .iter()
            .position(|x| (x - r).abs() < 1e-12)
            .unwrap_or_else(|| panic!("point at radius {r}"));
        count[l] += 1;
    }
    for (n, rho) in count.iter().zip(radii) {
        let expected = 4.0 * PI * rho * rho / (R0 * R0);
        assert!(
            (*n as f64 / expected - 1.0).abs() < 0.02,
            "{n} vs {expected}"
        );
    }
    let (nmin, nmax) = min_max(&nearest(&s.points));
    assert!(nmin > 0.7 * R0 && nmax < 1.3 * R0, "{nmin} {nmax}");
}

/// Checks a 2D disc sampling: y = 0, circles of radius r − (l + ½) r0 with round(2πρ/r0) points.
fn check_disc(points: &[Point3<f64>], centre: [f64; 2], r: f64) {
    let radii = [r - 0.5 * R0, r - 1.5 * R0];
    let mut count = [0usize; 2];
    for p in points {
        assert_eq!(p.y, 0.0);
        let rho = (p.x - centre[0]).hypot(p.z - centre[1]);
        let l = radii
            .iter()
            .position(|x| (x - rho).abs() < 1e-12)
            .unwrap_or_else(|| panic!("point at radius {rho}"));
        count[l] += 1;
    }
    for (n, rho) in count.iter().zip(radii) {
        let expected = 2.0 * PI * rho / R0;
        assert!(
            (*n as f64 / expected - 1.0).abs() < 0.02,
            "{n} vs {expected}"
        );
    }
    let (nmin, nmax) = min_max(&nearest(points));
    assert!(nmin > 0.7 * R0 && nmax < 1.3 * R0, "{nmin} {nmax}");
}

#[test]
fn disc_2d_from_a_sphere_and_from_a_cylinder_along_y() {
    let r = 0.1;
    // A sphere centred 0.06 off the plane: its section has radius sqrt(r² − 0.06²) = 0.08.
    let sphere = vec![part(
        Shape::Sphere { radius: r },
        Isometry3::translation(0.2, 0.06, 0.1),
    )];
    let s = sample_surface(&sphere, R0, BAND, 2, "ball").unwrap();
    check_disc(&s.points, [0.2, 0.1], 0.08);

    let cylinder = vec![part(
        Shape::Cylinder {
            radius: r,
            length: 0.3,
        },
        pose([-0.1, 0.05, 0.4], Vector3::x(), -0.5 * PI),
    )];
    let s = sample_surface(&cylinder, R0, BAND, 2, "wheel").unwrap();
    check_disc(&s.points, [-0.1, 0.4], r);
}

#[test]
fn cylinder_and_capsule_layers_at_their_depths() {
    for shape in [
        Shape::Cylinder {
            radius: 0.08,
            length: 0.3,
        },
        Shape::Capsule {
            radius: 0.08,
            length: 0.3,
        },
    ] {
        let parts = vec![part(
            shape.clone(),
            pose([0.1, 0.0, 0.2], Vector3::y(), 0.4),
        )];
        let s = sample_surface(&parts, R0, BAND, 3, "limb").unwrap();
        for p in &s.points {
            let d = -signed_distance(&parts, p);
            let on_layer = (d - 0.5 * R0).abs() < 1e-9 || (d - 1.5 * R0).abs() < 1e-9;
            assert!(on_layer, "{shape:?}: depth {d}");
        }
        let (nmin, nmax) = min_max(&nearest(&s.points));
        assert!(
            nmin > 0.5 * R0 && nmax < 1.3 * R0,
            "{shape:?}: {nmin} {nmax}"
        );
        // The outer layer holds about area / r0² points.
        let outer = s
            .points
            .iter()
            .filter(|p| (signed_distance(&parts, p) + 0.5 * R0).abs() < 1e-9)
            .count() as f64;
        let (r, l) = (0.08 - 0.5 * R0, 0.3);
        let area = match shape {
            Shape::Cylinder { .. } => 2.0 * PI * r * (l - R0) + 2.0 * PI * r * r,
            _ => 2.0 * PI * r * l + 4.0 * PI * r * r,
        };
        let expected = area / (R0 * R0);
        assert!(
            (outer / expected - 1.0).abs() < 0.05,
            "{shape:?}: {outer} vs {expected}"
        );
    }
}

#[test]
fn closed_cube_mesh_matches_the_box_primitive() {
    let size = Vector3::new(0.2, 0.2, 0.2);
    assert!(
        matches!(box_mesh(size, &[]), Shape::Mesh { ref vertices, ref triangles } if is_closed(vertices, triangles))
    );
    let origin = pose([0.05, 0.1, -0.2], Vector3::new(1.0, 1.0, 0.0), 0.3);
    let mesh = vec![part(box_mesh(size, &[]), origin)];
    let boxed = vec![part(Shape::Box { size }, origin)];
    let m = sample_surface(&mesh, R0, BAND, 3, "cube").unwrap();
    let b = sample_surface(&boxed, R0, BAND, 3, "cube").unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let ratio = m.points.len() as f64 / b.points.len() as f64;
    assert!(
        (ratio - 1.0).abs() < 0.1,
        "{} vs {}",
        m.points.len(),
        b.points.len()
    );
    for p in &m.points {
        let d = -signed_distance(&boxed, p);
        assert!(d > 0.0 && d < BAND, "depth {d}");
    }
}

#[test]
fn signed_distance_signs() {
    let cases = [
        Shape::Box {
            size: Vector3::new(0.2, 0.1, 0.3),
        },
        Shape::Sphere { radius: 0.1 },
        Shape::Cylinder {
            radius: 0.1,
            length: 0.2,
        },
        Shape::Capsule {
            radius: 0.05,
            length: 0.2,
        },
        box_mesh(Vector3::new(0.2, 0.1, 0.3), &[]),
    ];
    let origin = pose([1.0, 2.0, 3.0], Vector3::new(0.3, -1.0, 0.2), 1.1);
    for shape in cases {
        let parts = vec![part(shape.clone(), origin)];
        let inside = origin * Point3::new(0.01, 0.02, 0.03);
        let outside = origin * Point3::new(0.0, 0.0, 0.5);
        assert!(signed_distance(&parts, &inside) < 0.0, "{shape:?}");
        assert!(signed_distance(&parts, &outside) > 0.0, "{shape:?}");
        // Just outside the +x face (or the side) along the part's x.
        let extent = match &shape {
            Shape::Box { size } => 0.5 * size.x,
            Shape::Sphere { radius } | Shape::Cylinder { radius, .. } => *radius,
            Shape::Capsule { radius, .. } => *radius,
            Shape::Mesh { .. } => 0.1,
        };
        let near = origin * Point3::new(extent + 0.003, 0.0, 0.0);
        assert!(
            (signed_distance(&parts, &near) - 0.003).abs() < 1e-9,
            "{shape:?}"
        );
        let below = origin * Point3::new(extent - 0.003, 0.0, 0.0);
        assert!(
            (signed_distance(&parts, &below) + 0.003).abs() < 1e-9,
            "{shape:?}"
        );
    }
}

#[test]
fn thin_box_gets_one_closed_layer_and_a_warning() {
    let parts = at_origin(Shape::Box {
        size: Vector3::new(0.2, 0.2, 0.5 * R0),
    });
    let s = sample_surface(&parts, R0, BAND, 3, "fin").unwrap();
    // One layer, its plane sampled at r0/2 so that no fluid particle fits through it.
    assert_eq!(s.points.len(), 1600);
    assert!(s.points.iter().all(|p| p.z == 0.0));
    let (nmin, nmax) = min_max(&nearest(&s.points));
    assert!((nmin - 0.5 * R0).abs() < 1e-9 && (nmax - 0.5 * R0).abs() < 1e-9);
    assert_eq!(s.warnings.len(), 1);
    assert!(s.warnings[0].contains("'fin'") && s.warnings[0].contains("single layer"));
}

#[test]
fn thin_mesh_plate_is_filled_where_the_lattice_misses_it() {
    // A plate 0.4 r0 thick, tilted within its own mesh so that lattice planes cross it unevenly.
    let origin = pose([0.0, 0.0, 0.0], Vector3::new(1.0, 0.5, 0.0), 0.35);
    let Shape::Mesh {
        vertices,
        triangles,
    } = box_mesh(Vector3::new(0.2, 0.2, 0.4 * R0), &[])
    else {
        unreachable!()
    };
    let vertices = vertices.iter().map(|v| origin * v).collect();
    let parts = at_origin(Shape::Mesh {
        vertices,
        triangles,
    });
    let s = sample_surface(&parts, R0, BAND, 3, "plate").unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("'plate'") && w.contains("thinner")),
        "{:?}",
        s.warnings
    );
    // Every point is inside the plate, and its mid-plane has no hole wider than ~r0.
    for p in &s.points {
        assert!(signed_distance(&parts, p) < 1e-9);
    }
    let mut worst: f64 = 0.0;
    for i in 0..19 {
        for j in 0..19 {
            let q = origin * Point3::new(-0.09 + 0.01 * i as f64, -0.09 + 0.01 * j as f64, 0.0);
            let d = s
                .points
                .iter()
                .map(|p| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    assert!(worst < 1.0 * R0, "hole of {worst}");
}

#[test]
fn open_mesh_warns_and_is_sampled_on_its_triangles() {
    let size = Vector3::new(0.2, 0.2, 0.2);
    let open = box_mesh(size, &[5]);
    if let Shape::Mesh {
        vertices,
        triangles,
    } = &open
    {
        assert!(!is_closed(vertices, triangles));
    }
    let parts = at_origin(open);
    let s = sample_surface(&parts, R0, BAND, 3, "bucket").unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("'bucket'") && w.contains("not closed")),
        "{:?}",
        s.warnings
    );
    let boxed = at_origin(Shape::Box { size });
    for p in &s.points {
        assert!(signed_distance(&boxed, p).abs() < 1e-9, "off the surface");
        assert!(p.z < 0.1 - 1e-9 || p.x.abs().max(p.y.abs()) >= 0.1 - 1e-9);
    }
    // Five faces of 20 × 20 r0², one point per r0².
    let expected = 5.0 * 400.0;
    let n = s.points.len() as f64;
    assert!((n / expected - 1.0).abs() < 0.15, "{n} vs {expected}");
    let (nmin, _) = min_max(&nearest(&s.points));
    assert!(nmin >= 0.5 * R0 - 1e-12);
}

#[test]
fn overlapping_parts_keep_the_union_band() {
    let size = Vector3::new(0.2, 0.2, 0.2);
    let parts = vec![
        part(Shape::Box { size }, Isometry3::identity()),
        part(Shape::Box { size }, Isometry3::translation(0.1, 0.05, 0.0)),
        part(
            Shape::Sphere { radius: 0.08 },
            Isometry3::translation(0.0, 0.0, 0.12),
        ),
    ];
    let s = sample_surface(&parts, R0, BAND, 3, "union").unwrap();
    let (nmin, _) = min_max(&nearest(&s.points));
    assert!(nmin >= 0.4 * R0 - 1e-12);
    for p in &s.points {
        let d = -signed_distance(&parts, p);
        assert!(d > 0.0 && d < BAND + 0.5 * R0, "union depth {d}");
    }
}

#[test]
fn tilted_box_in_2d_is_sampled_through_its_polygon_section() {
    // A box turned about x: its y = 0 section is a rectangle 0.2 × (0.1 / cos θ).
    let theta = 0.5f64;
    let parts = vec![part(
        Shape::Box {
            size: Vector3::new(0.2, 1.0, 0.1),
        },
        pose([0.0, 0.0, 0.0], Vector3::x(), theta),
    )];
    let s = sample_surface(&parts, R0, BAND, 2, "tilted").unwrap();
    let b = 0.1 / theta.cos();
    let sdf = LinkSdf::new(&parts, 2);
    for p in &s.points {
        assert_eq!(p.y, 0.0);
        let d = -sdf.distance(p);
        let exact = (0.1 - p.x.abs()).min(0.5 * b - p.z.abs());
        assert!(
            (d - exact).abs() < 1e-9 && d > 0.0 && d < BAND,
            "{d} vs {exact}"
        );
    }
    let expected = 20 * 11 - 16 * 7; // round(b / r0) = 11 cells across
    let n = s.points.len() as f64;
    assert!((n / expected as f64 - 1.0).abs() < 0.1, "{n} vs {expected}");
}

#[test]
fn stadium_2d_from_a_capsule_in_the_plane() {
    let parts = vec![part(
        Shape::Capsule {
            radius: 0.05,
            length: 0.2,
        },
        pose([0.1, 0.0, 0.1], Vector3::y(), 0.3),
    )];
    let s = sample_surface(&parts, R0, BAND, 2, "arm").unwrap();
    let sdf = LinkSdf::new(&parts, 2);
    for p in &s.points {
        assert_eq!(p.y, 0.0);
        let d = -sdf.distance(p);
        assert!(
            (d - 0.5 * R0).abs() < 1e-9 || (d - 1.5 * R0).abs() < 1e-9,
            "depth {d}"
        );
    }
    let (nmin, nmax) = min_max(&nearest(&s.points));
    assert!(nmin > 0.7 * R0 && nmax < 1.3 * R0, "{nmin} {nmax}");
}

#[test]
fn mass_properties_3d_closed_forms() {
    let rho = 1000.0;
    let size = Vector3::new(0.2, 0.3, 0.1);
    let origin = pose([0.1, 0.2, 0.3], Vector3::new(1.0, 0.0, 1.0), 0.6);
    let m = mass_properties(&[part(Shape::Box { size }, origin)], rho, 3);
    let mass = rho * 0.2 * 0.3 * 0.1;
    assert!((m.mass - mass).abs() < 1e-12);
    assert!((m.com - Point3::new(0.1, 0.2, 0.3)).norm() < 1e-12);
    let local = Matrix3::from_diagonal(&Vector3::new(0.09 + 0.01, 0.04 + 0.01, 0.04 + 0.09))
        * (mass / 12.0);
    let r = origin.rotation.to_rotation_matrix();
    let expected = r.matrix() * local * r.matrix().transpose();
    assert!((m.inertia - expected).norm() < 1e-12 * mass);
    assert!((volume(&[part(Shape::Box { size }, origin)], 3) - 0.006).abs() < 1e-15);

    // The mesh cube agrees with the box.
    let cube = mass_properties(&[part(box_mesh(size, &[]), origin)], rho, 3);
    assert!((cube.mass - mass).abs() < 1e-9);
    assert!((cube.inertia - expected).norm() < 1e-9);

    let radius = 0.1;
    let s = mass_properties(&at_origin(Shape::Sphere { radius }), rho, 3);
    let ms = rho * 4.0 / 3.0 * PI * radius.powi(3);
    assert!((s.mass - ms).abs() < 1e-9);
    assert!((s.inertia - Matrix3::identity() * 0.4 * ms * radius * radius).norm() < 1e-12);

    // Two boxes side by side are one box twice as long.
    let half = Vector3::new(0.1, 0.3, 0.1);
    let two = mass_properties(
        &[
            part(
                Shape::Box { size: half },
                Isometry3::translation(-0.05, 0.0, 0.0),
            ),
            part(
                Shape::Box { size: half },
                Isometry3::translation(0.05, 0.0, 0.0),
            ),
        ],
        rho,
        3,
    );
    let one = mass_properties(&at_origin(Shape::Box { size }), rho, 3);
    assert!((two.mass - one.mass).abs() < 1e-12);
    assert!(two.com.coords.norm() < 1e-12);
    assert!((two.inertia - one.inertia).norm() < 1e-12);
}

#[test]
fn mass_properties_of_cylinder_and_capsule_agree_with_parry() {
    use parry3d_f64::mass_properties::MassProperties;
    let (rho, r, l) = (800.0, 0.05, 0.3);
    let cyl = mass_properties(
        &at_origin(Shape::Cylinder {
            radius: r,
            length: l,
        }),
        rho,
        3,
    );
    // parry's cylinder is along y: swap y and z.
    let p = MassProperties::from_cylinder(rho, 0.5 * l, r);
    let pi = p.reconstruct_inertia_matrix();
    assert!((cyl.mass - p.mass()).abs() < 1e-9);
    assert!((cyl.inertia[(2, 2)] - pi[(1, 1)]).abs() < 1e-9);
    assert!((cyl.inertia[(0, 0)] - pi[(0, 0)]).abs() < 1e-9);

    let cap = mass_properties(
        &at_origin(Shape::Capsule {
            radius: r,
            length: l,
        }),
        rho,
        3,
    );
    let a = Point3::new(0.0, 0.0, -0.5 * l);
    let b = Point3::new(0.0, 0.0, 0.5 * l);
    let p = MassProperties::from_capsule(rho, a, b, r);
    assert!((cap.mass - p.mass()).abs() < 1e-9);
    assert!((cap.inertia - p.reconstruct_inertia_matrix()).norm() < 1e-9);
}

#[test]
fn mass_properties_2d_disc_and_rotated_box() {
    let (rho, r) = (1000.0, 0.1);
    for parts in [
        at_origin(Shape::Sphere { radius: r }),
        vec![part(
            Shape::Cylinder {
                radius: r,
                length: 0.05,
            },
            pose([0.0, 0.0, 0.0], Vector3::x(), 0.5 * PI),
        )],
    ] {
        let m = mass_properties(&parts, rho, 2);
        let mass = rho * PI * r * r;
        assert!((m.mass - mass).abs() < 1e-9);
        assert!((volume(&parts, 2) - PI * r * r).abs() < 1e-12);
        assert!((m.inertia[(1, 1)] - 0.5 * mass * r * r).abs() < 1e-9);
    }

    // A box turned about y, off the origin: a rotated rectangle in the plane.
    let parts = vec![part(
        Shape::Box {
            size: Vector3::new(0.2, 0.5, 0.1),
        },
        pose([0.3, 0.1, -0.2], Vector3::y(), 0.5),
    )];
    let m = mass_properties(&parts, rho, 2);
    let mass = rho * 0.02;
    assert!((m.mass - mass).abs() < 1e-12);
    assert!((m.com - Point3::new(0.3, 0.0, -0.2)).norm() < 1e-12);
    assert!((m.inertia[(1, 1)] - mass * (0.04 + 0.01) / 12.0).abs() < 1e-12);

    // The same box turned about x is sliced: a rectangle 0.2 × 0.1 / cos θ.
    let theta = 0.5f64;
    let parts = vec![part(
        Shape::Box {
            size: Vector3::new(0.2, 1.0, 0.1),
        },
        pose([0.3, 0.0, -0.2], Vector3::x(), theta),
    )];
    let m = mass_properties(&parts, rho, 2);
    let b = 0.1 / theta.cos();
    let mass = rho * 0.2 * b;
    assert!((m.mass - mass).abs() < 1e-9);
    assert!((m.com - Point3::new(0.3, 0.0, -0.2)).norm() < 1e-12);
    assert!((m.inertia[(1, 1)] - mass * (0.04 + b * b) / 12.0).abs() < 1e-9);

    // A tilted cylinder cuts an ellipse of semi-axes r and r / cos α (α: axis to the normal).
    let alpha = PI / 3.0;
    let parts = vec![part(
        Shape::Cylinder {
            radius: 0.05,
            length: 1.0,
        },
        pose([0.0, 0.0, 0.0], Vector3::x(), 0.5 * PI - alpha),
    )];
    let area = PI * 0.05 * 0.05 / alpha.cos();
    assert!((volume(&parts, 2) / area - 1.0).abs() < 1e-3);
}

#[test]
fn volume_sampling_fills_the_box() {
    let parts = at_origin(Shape::Box {
        size: Vector3::new(0.2, 0.3, 0.1),
    });
    let s = sample_volume(&parts, R0, 3, "jelly").unwrap();
    assert_eq!(s.points.len(), 20 * 30 * 10);
    let s = sample_volume(&parts, R0, 2, "jelly").unwrap();
    assert_eq!(s.points.len(), 20 * 10);
    // A sphere's volume sampling holds about V / r0³ points.
    let ball = at_origin(Shape::Sphere { radius: 0.1 });
    let n = sample_volume(&ball, R0, 3, "ball").unwrap().points.len() as f64;
    let expected = volume(&ball, 3) / R0.powi(3);
    assert!((n / expected - 1.0).abs() < 0.03, "{n} vs {expected}");
}

#[test]
fn same_input_same_output() {
    let parts = vec![
        part(
            box_mesh(Vector3::new(0.1, 0.2, 0.1), &[]),
            pose([0.0; 3], Vector3::z(), 0.3),
        ),
        part(
            Shape::Sphere { radius: 0.06 },
            Isometry3::translation(0.0, 0.1, 0.0),
        ),
    ];
    let a = sample_surface(&parts, R0, BAND, 3, "l").unwrap();
    let b = sample_surface(&parts, R0, BAND, 3, "l").unwrap();
    assert_eq!(a, b);
}

#[test]
fn errors_name_the_link() {
    let off_plane = vec![part(
        Shape::Sphere { radius: 0.05 },
        Isometry3::translation(0.0, 0.2, 0.0),
    )];
    let e = sample_surface(&off_plane, R0, BAND, 2, "ghost").unwrap_err();
    assert!(matches!(e, SampleError::Empty { .. }) && e.to_string().contains("'ghost'"));
    let bad = at_origin(Shape::Sphere { radius: -1.0 });
    let e = sample_surface(&bad, R0, BAND, 3, "neg").unwrap_err();
    assert!(matches!(e, SampleError::InvalidShape { part: 0, .. }));
    assert!(e.to_string().contains("'neg'"));
}

#[test]
fn mesh_cube_in_2d_is_sliced_like_the_box() {
    let size = Vector3::new(0.2, 0.2, 0.1);
    let origin = pose([0.05, 0.02, -0.1], Vector3::y(), 0.4);
    let mesh = vec![part(box_mesh(size, &[]), origin)];
    let boxed = vec![part(Shape::Box { size }, origin)];
    let m = sample_surface(&mesh, R0, BAND, 2, "slab").unwrap();
    let b = sample_surface(&boxed, R0, BAND, 2, "slab").unwrap();
    assert_eq!(b.points.len(), 20 * 10 - 16 * 6);
    let ratio = m.points.len() as f64 / b.points.len() as f64;
    assert!(
        (ratio - 1.0).abs() < 0.1,
        "{} vs {}",
        m.points.len(),
        b.points.len()
    );
    let sdf = LinkSdf::new(&boxed, 2);
    for p in &m.points {
        assert_eq!(p.y, 0.0);
        let d = -sdf.distance(p);
        assert!(d > 0.0 && d < BAND, "depth {d}");
    }
    let area = mass_properties(&mesh, 1.0, 2);
    assert!((area.mass - 0.02).abs() < 1e-12);
    assert!((area.com - Point3::new(0.05, 0.0, -0.1)).norm() < 1e-12);
}

#[test]
fn sphere_smaller_than_a_particle_is_one_point_with_a_warning() {
    let parts = at_origin(Shape::Sphere { radius: 0.3 * R0 });
    let s = sample_surface(&parts, R0, BAND, 3, "bead").unwrap();
    assert_eq!(s.points, vec![Point3::origin()]);
    assert!(s.warnings.len() == 1 && s.warnings[0].contains("'bead'"));
}
