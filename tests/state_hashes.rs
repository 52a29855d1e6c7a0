//! Regression guard for changes that must not change results: every shipped scene (`config/*.yaml`,
//! the embedded default scene among them) is stepped 20 times and the particle state hashed, bit
//! for bit, against `tests/reference/state_hashes.txt`. A change that alters the physics on purpose
//! rewrites that file with `FLUID_NODE_WRITE_STATE_HASHES=1 cargo test --release state_hashes` and
//! says why in its commit.

use fluid_node::scene::{build, AnyWorld, Scene};
use fluid_node::sim::World;
use std::collections::BTreeMap;
use std::path::Path;

const STEPS: u64 = 20;
const REFERENCE: &str = "tests/reference/state_hashes.txt";

/// FNV-1a, 64 bits: stable across builds and platforms, unlike `DefaultHasher`.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f32(&mut self, v: f32) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
}

/// Hash of everything the step advances: fluid, boundary particles, bodies, turbulence.
fn state_hash<const D: usize>(w: &World<D>) -> u64 {
    let mut h = Fnv::new();
    let f = &w.fluid;
    h.u64(f.len() as u64);
    for i in 0..f.len() {
        h.u64(f.id[i] as u64);
        f.x[i].iter().for_each(|&c| h.f32(c));
        f.v[i].iter().for_each(|&c| h.f32(c));
        h.f32(f.density[i]);
        h.f32(f.pressure[i]);
    }
    let b = &w.walls;
    h.u64(b.len() as u64);
    for i in 0..b.len() {
        b.x[i].iter().for_each(|&c| h.f32(c));
        b.v[i].iter().for_each(|&c| h.f32(c));
        h.f32(b.psi[i]);
        b.force[i].iter().for_each(|&c| h.f32(c));
    }
    for body in &w.bodies.list {
        let p = body.pose.to_homogeneous();
        p.iter().for_each(|&c| h.f64(c));
        body.velocity.iter().for_each(|&c| h.f64(c));
        body.angular_velocity.iter().for_each(|&c| h.f64(c));
        body.wrench.force.iter().for_each(|&c| h.f64(c));
        body.wrench.torque.iter().for_each(|&c| h.f64(c));
    }
    if let Some(t) = w.turbulence() {
        for i in 0..t.len() {
            h.f32(t.vorticity_magnitude(i));
            h.f32(t.lifetime(i));
            h.u64(t.kind(i) as u64);
        }
    }
    let st = &w.last;
    h.u64(st.iterations as u64);
    h.f32(st.predicted_error);
    h.f32(st.dt);
    h.f64(w.time());
    h.0
}

fn step_and_hash<const D: usize>(w: &mut World<D>, name: &str) -> u64 {
    for _ in 0..STEPS {
        if let Err(e) = w.step() {
            panic!("{name}: {e}");
        }
    }
    state_hash(w)
}

/// Every shipped scene, by file name; the default scene with its URDF package from `urdf/`.
fn hashes() -> BTreeMap<String, u64> {
    let dir = env!("CARGO_MANIFEST_DIR");
    let mut files: Vec<_> = std::fs::read_dir(Path::new(dir).join("config"))
        .expect("config/")
        .map(|e| e.expect("config entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 15, "config/ holds {} scenes", files.len());
    let mut out = BTreeMap::new();
    for path in files {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let file = format!("config/{name}.yaml");
        let text = std::fs::read_to_string(&path).unwrap();
        let over = if name == "default" {
            vec![("packages.fluid_node".to_string(), format!("'{dir}/urdf'"))]
        } else {
            Vec::new()
        };
        let scene = Scene::from_yaml(&text, &file, &over).unwrap_or_else(|e| panic!("{e}"));
        let mut world = build(&scene, &file).unwrap_or_else(|e| panic!("{e}"));
        let hash = match &mut world {
            AnyWorld::D2(w) => step_and_hash(w, &name),
            AnyWorld::D3(w) => step_and_hash(w, &name),
        };
        out.insert(name, hash);
    }
    out
}

#[test]
fn every_shipped_scene_steps_to_the_recorded_state() {
    let got = hashes();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(REFERENCE);
    if std::env::var_os("FLUID_NODE_WRITE_STATE_HASHES").is_some() {
        let text: String = got.iter().map(|(k, v)| format!("{k} {v:016x}\n")).collect();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let want: BTreeMap<String, u64> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (k, v) = l
                .split_once(' ')
                .unwrap_or_else(|| panic!("{REFERENCE}: bad line {l:?}"));
            (k.to_string(), u64::from_str_radix(v.trim(), 16).unwrap())
        })
        .collect();
    let differ: Vec<String> = got
        .iter()
        .filter(|(k, v)| want.get(*k) != Some(v))
        .map(|(k, v)| {
            format!(
                "{k}: {v:016x} (recorded {:?})",
                want.get(k).map(|w| format!("{w:016x}"))
            )
        })
        .collect();
    assert!(
        differ.is_empty(),
        "state after {STEPS} steps differs:\n{}",
        differ.join("\n")
    );
    assert_eq!(
        got.len(),
        want.len(),
        "scenes: {:?} vs recorded {:?}",
        got.keys(),
        want.keys()
    );
}
