//! `fluid_node render` on small synthetic bags: a 2D patch of strong vorticity on the left, a
//! patch of none on the right, and a square body. Frames, contact sheets and side-by-side sheets
//! are checked pixel by pixel where the particles are, through the library and once through the
//! binary (which reads files only: no DDS).

use crate::netns::scratch;
use fluid_node::bag::{BagWriter, Provenance, Qos, TopicSpec};
use fluid_node::render::colormap::rd_yl_bu;
use fluid_node::render::frame::{BACKGROUND, BODY, STRIP};
use fluid_node::render::sheet::GAP;
use fluid_node::render::{render, RenderOptions, RenderReport, Selection};
use fluid_node::ros::cloud::{fill, CloudPoint, KIND_FLUID, KIND_SOLID, KIND_VORTEX};
use fluid_node::ros::msgs::{to_cdr, Header, PointCloud2, Time};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Particle spacing (m).
const R0: f32 = 0.01;
/// |ω| of the left patch (1/s).
const OMEGA: f32 = 50.0;
/// Clouds in each bag, at 10 Hz from t = 0.
const CLOUDS: u64 = 10;

/// 20×20 particles from (x0, z0) in the x–z plane.
fn patch(x0: f32, z0: f32, omega: f32, kind: u32) -> Vec<CloudPoint> {
    (0..400)
        .map(|k| CloudPoint {
            position: [x0 + (k % 20) as f32 * R0, 0.0, z0 + (k / 20) as f32 * R0],
            vorticity: omega,
            kind,
            density: 1000.0,
            ..Default::default()
        })
        .collect()
}

fn cloud(points: &[CloudPoint], t: u64) -> Vec<u8> {
    let mut c = PointCloud2::default();
    let header = Header {
        stamp: Time::from_secs(t as f64 * 1e-9),
        frame_id: "world".into(),
    };
    fill(&mut c, header, points.len(), |k| points[k]);
    to_cdr(&c)
}

/// A bag with `/<ns>/points` (left patch at |ω| = `omega_left`, right patch at 0) and
/// `/<ns>/solid_points` (a 10×10 square body, written after the fluid cloud of the same time).
fn make_bag(dir: &Path, ns: &str, omega_left: f32, with_fluid: bool) -> PathBuf {
    let mut w = BagWriter::create(dir, 0, &Provenance::default()).expect("bag");
    let qos = Qos {
        reliable: true,
        transient_local: false,
        depth: 10,
    };
    let points = format!("/{ns}/points");
    let solid = format!("/{ns}/solid_points");
    for name in [&points, &solid] {
        w.add_topic(&TopicSpec {
            name: name.clone(),
            type_name: "sensor_msgs/msg/PointCloud2".into(),
            qos,
        })
        .expect("topic");
    }
    let kind = if omega_left > 0.0 {
        KIND_VORTEX
    } else {
        KIND_FLUID
    };
    let mut fluid = patch(0.0, 0.0, omega_left, kind);
    fluid.extend(patch(0.3, 0.0, 0.0, KIND_FLUID));
    let body: Vec<CloudPoint> = patch(0.6, 0.0, 0.0, KIND_SOLID)
        .into_iter()
        .filter(|p| p.position[0] < 0.6 + 10.0 * R0 && p.position[2] < 10.0 * R0)
        .collect();
    for i in 0..CLOUDS {
        let t = i * 100_000_000;
        if with_fluid {
            w.write(&points, t, &cloud(&fluid, t)).expect("write");
        }
        w.write(&solid, t, &cloud(&body, t)).expect("write");
    }
    w.finish().expect("finish");
    dir.to_path_buf()
}

fn options(out: PathBuf) -> RenderOptions {
    RenderOptions {
        out,
        width: 320,
        progress: false,
        ..Default::default()
    }
}

fn pixel(img: &image::RgbImage, report: &RenderReport, x: f32, z: f32) -> [u8; 3] {
    let (px, py, _) = report.look.camera.to_pixel([x, 0.0, z]);
    img.get_pixel(px as u32, py as u32).0
}

fn ms(times: &[f64]) -> Vec<i64> {
    times.iter().map(|t| (t * 1e3).round() as i64).collect()
}

fn open(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

#[test]
fn frames_colour_vorticity_and_draw_bodies() {
    let dir = scratch("render_frames");
    let bag = make_bag(&dir.join("cube_on"), "fluid_node", OMEGA, true);
    let out = dir.join("out");
    let mut opts = options(out.clone());
    opts.selection = Selection::Every(2);
    let report = render(&[bag], &opts).expect("render");
    assert_eq!(report.frames.len(), 5);
    assert_eq!(ms(&report.times), vec![0, 200, 400, 600, 800]);
    assert_eq!(
        report.topics,
        vec![(
            "/fluid_node/points".to_string(),
            Some("/fluid_node/solid_points".to_string())
        )]
    );
    // 99th percentile of the non-zero |ω|, and discs from the lattice spacing.
    assert_eq!(report.look.color_max, OMEGA);
    assert!((report.look.radius - 0.75 * R0).abs() < 1e-4);
    assert!((report.look.body_radius - 0.75 * R0).abs() < 1e-4);
    let cam = report.look.camera;
    assert_eq!(cam.width, 320);
    for (k, f) in report.frames.iter().enumerate() {
        assert_eq!(f, &out.join(format!("frame_{k:04}.png")));
        let img = open(f);
        assert_eq!(img.dimensions(), (320, cam.height + STRIP));
        // Paper, Fig. 5: large |ω| red, small blue.
        let hot = pixel(&img, &report, 0.09, 0.09);
        assert_eq!(hot, rd_yl_bu(1.0), "high-|ω| patch");
        assert!(hot[0] > hot[1] + 100 && hot[0] > hot[2] + 100);
        let calm = pixel(&img, &report, 0.39, 0.09);
        assert_eq!(calm, rd_yl_bu(0.0), "zero-|ω| patch");
        assert!(calm[2] > calm[0] + 60);
        assert_eq!(pixel(&img, &report, 0.64, 0.04), BODY, "body");
        assert_eq!(
            pixel(&img, &report, 0.25, 0.1),
            BACKGROUND,
            "between the patches"
        );
        assert_eq!(
            pixel(&img, &report, 0.65, 0.17),
            BACKGROUND,
            "above the body"
        );
    }
    // The contact sheet: all 5 frames (of at most 8), 4 columns, half-width tiles.
    let sheet = open(report.contact_sheet.as_ref().expect("sheet"));
    let tile_h = (cam.height as f64 * 160.0 / 320.0).round() as u32 + STRIP;
    assert_eq!(
        sheet.dimensions(),
        (4 * 160 + 5 * GAP, 2 * (tile_h + GAP) + GAP + STRIP)
    );
    // A second render into the same directory with fewer frames leaves none of the first.
    opts.selection = Selection::Fps(4.0);
    opts.sheet_frames = 0;
    let again = render(&[dir.join("cube_on")], &opts).expect("render");
    assert_eq!(ms(&again.times), vec![0, 300, 500, 800]);
    let pngs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            n.to_string_lossy().starts_with("frame_")
        })
        .count();
    assert_eq!(pngs, 4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn side_by_side_at_matching_times() {
    let dir = scratch("render_compare");
    let off = make_bag(&dir.join("off"), "fluid_node", 0.0, true);
    let on = make_bag(&dir.join("on"), "robot/fluid_node", OMEGA, true);
    let out = dir.join("out");
    let mut opts = options(out.clone());
    opts.labels = vec!["turbulence off".into(), "turbulence on".into()];
    opts.selection = Selection::Every(3);
    opts.sheet_frames = 3;
    let report = render(&[off, on], &opts).expect("render");
    assert_eq!(ms(&report.times), vec![0, 300, 600, 900]);
    let cam = report.look.camera;
    let panel = (cam.width, cam.height + STRIP);
    for k in 0..4 {
        let img = open(&report.frames[k]);
        assert_eq!(
            img.dimensions(),
            (2 * panel.0 + GAP, STRIP + panel.1 + STRIP)
        );
        let at = |b: u32, x: f32, z: f32| {
            let (px, py, _) = cam.to_pixel([x, 0.0, z]);
            img.get_pixel(px as u32 + b * (panel.0 + GAP), py as u32 + STRIP)
                .0
        };
        assert_eq!(at(0, 0.09, 0.09), rd_yl_bu(0.0), "off: no vorticity");
        assert_eq!(at(1, 0.09, 0.09), rd_yl_bu(1.0), "on: the hot patch");
        assert_eq!(at(0, 0.64, 0.04), BODY);
        assert_eq!(at(1, 0.64, 0.04), BODY);
        // The labels are drawn in each panel's header strip.
        for b in 0..2 {
            let x0 = b * (panel.0 + GAP);
            let ink = (x0..x0 + panel.0)
                .flat_map(|x| (0..STRIP).map(move |y| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0 == [0, 0, 0])
                .count();
            assert!(ink > 50, "label of panel {b}");
        }
        for (b, label) in ["turbulence_off", "turbulence_on"].iter().enumerate() {
            let own = out.join(label).join(format!("frame_{k:04}.png"));
            assert_eq!(report.panels[b][k], own);
            assert_eq!(open(&own).dimensions(), panel);
        }
    }
    // One column per run, one row per time, a header row.
    let sheet = open(report.contact_sheet.as_ref().expect("sheet"));
    let tile_h = (cam.height as f64 * 160.0 / 320.0).round() as u32 + STRIP;
    assert_eq!(
        sheet.dimensions(),
        (
            2 * 160 + 3 * GAP,
            STRIP + GAP + 3 * (tile_h + GAP) + GAP + STRIP
        )
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn binary_renders_and_names_the_bag_in_errors() {
    let dir = scratch("render_cli");
    let bag = make_bag(&dir.join("run"), "fluid_node", OMEGA, true);
    let out = dir.join("out");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_fluid_node"))
            .arg("render")
            .args(args)
            .output()
            .expect("fluid_node render")
    };
    let o = run(&[
        bag.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--every",
        "5",
        "--width",
        "200",
        "--color-max",
        "100",
        "-q",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout} {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.starts_with("2 frames"), "{stdout}");
    assert!(stdout.contains("/fluid_node/points"), "{stdout}");
    for f in ["frame_0000.png", "frame_0001.png", "contact_sheet.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert_eq!(open(&out.join("frame_0000.png")).width(), 200);

    let help = run(&["--help"]);
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).contains("--color-max"));

    let empty = make_bag(&dir.join("bodies_only"), "fluid_node", OMEGA, false);
    let o = run(&[empty.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("no sensor_msgs/msg/PointCloud2 messages on a topic ending in /points")
            && stderr.contains("bodies_only"),
        "{stderr}"
    );
    let o = run(&[
        bag.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--points-topic",
        "/nope",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("/nope"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 3D bag: two 20×20 layers of fluid in x–z, the strongly rotating one at y = 0 and the calm
/// one at y = 0.1 (with `layers` > 2 the calm layers fill the space between), as `clouds` clouds
/// at 10 Hz.
fn make_bag_3d(dir: &Path, layers: usize, clouds: u64) -> PathBuf {
    let mut w = BagWriter::create(dir, 0, &Provenance::default()).expect("bag");
    w.add_topic(&TopicSpec {
        name: "/fluid_node/points".into(),
        type_name: "sensor_msgs/msg/PointCloud2".into(),
        qos: Qos {
            reliable: true,
            transient_local: false,
            depth: 10,
        },
    })
    .expect("topic");
    let mut fluid = vec![];
    for l in 0..layers {
        let y = l as f32 * 0.1 / (layers - 1).max(1) as f32;
        let omega = if l == 0 { OMEGA } else { 0.0 };
        fluid.extend(patch(0.0, 0.0, omega, KIND_FLUID).into_iter().map(|mut p| {
            p.position[1] = y;
            p
        }));
    }
    for i in 0..clouds {
        let t = i * 100_000_000;
        w.write("/fluid_node/points", t, &cloud(&fluid, t))
            .expect("write");
    }
    w.finish().expect("finish");
    dir.to_path_buf()
}

#[test]
fn projects_3d_clouds_nearest_in_front() {
    let dir = scratch("render_3d");
    let bag = make_bag_3d(&dir.join("bag"), 2, 2);
    let mut opts = options(dir.join("out"));
    opts.radius = Some(0.006);
    // Looking along +y from y < 0: the strongly rotating layer at y = 0 is in front.
    let report = render(std::slice::from_ref(&bag), &opts).expect("render");
    assert_eq!(report.topics[0].1, None, "no bodies");
    let img = open(&report.frames[1]);
    assert_eq!(pixel(&img, &report, 0.09, 0.09), rd_yl_bu(1.0));
    // Seen from +x (y to the right) both layers show, side by side.
    opts.view = fluid_node::render::View::Yz;
    let report = render(&[bag], &opts).expect("render");
    let img = open(&report.frames[0]);
    let at = |y: f32| {
        let (px, py, _) = report.look.camera.to_pixel([0.09, y, 0.09]);
        img.get_pixel(px as u32, py as u32).0
    };
    assert_eq!(at(0.0), rd_yl_bu(1.0));
    assert_eq!(at(0.1), rd_yl_bu(0.0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Timing of a dolphin3d-sized render (100k particles, 20 clouds, 960 px); prints figures,
/// asserts nothing about time. `cargo test --release --test tests render_timing -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn render_timing_100k_particles() {
    let dir = scratch("render_timing");
    let bag = make_bag_3d(&dir.join("bag"), 250, 20);
    let t0 = std::time::Instant::now();
    let report = render(&[bag], &options(dir.join("out"))).expect("render");
    println!(
        "{} frames of 100k particles in {:.2} s ({:.0} ms a frame, {} threads)",
        report.frames.len(),
        t0.elapsed().as_secs_f64(),
        1e3 * t0.elapsed().as_secs_f64() / report.frames.len() as f64,
        rayon::current_num_threads()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
