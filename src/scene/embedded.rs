//! The default scene, its URDF and meshes, built into the binary so that `fluid_node` with no
//! arguments works from any working directory. The files in `config/` and `urdf/` are the same
//! ones, for reading and editing.

use std::path::PathBuf;

pub const DEFAULT_SCENE: &str = include_str!("../../config/default.yaml");
pub const DEFAULT_SCENE_NAME: &str = "config/default.yaml (embedded)";

/// Package `fluid_node` as the default scene needs it: path under the package, contents.
const FILES: &[(&str, &[u8])] = &[
    (
        "two_link_arm.urdf",
        include_bytes!("../../urdf/two_link_arm.urdf"),
    ),
    (
        "meshes/arm_link.stl",
        include_bytes!("../../urdf/meshes/arm_link.stl"),
    ),
    (
        "meshes/paddle_blade.stl",
        include_bytes!("../../urdf/meshes/paddle_blade.stl"),
    ),
];

/// Writes the embedded package to a directory of its own under the system's temporary
/// directory (keyed by version and contents, so concurrent runs share it safely) and returns it,
/// for the scene's `packages.fluid_node`.
pub fn extract_package() -> std::io::Result<PathBuf> {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for (p, b) in FILES {
        p.hash(&mut h);
        b.hash(&mut h);
    }
    let dir = std::env::temp_dir().join(format!(
        "fluid_node-{}-{:016x}",
        env!("CARGO_PKG_VERSION"),
        h.finish()
    ));
    for (rel, bytes) in FILES {
        let path = dir.join(rel);
        if std::fs::read(&path).ok().as_deref() == Some(*bytes) {
            continue;
        }
        std::fs::create_dir_all(path.parent().expect("a file in a directory"))?;
        // Write then rename, so a concurrent reader never sees a partial file.
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        std::fs::write(&tmp, bytes)?;
        std::fs::rename(&tmp, &path)?;
    }
    Ok(dir)
}
