//! Running DDS tests inside a private network namespace (the project's network rule): a test
//! re-executes itself, exactly, under `unshare -n` (or `unshare -rn` without root) with only
//! loopback up, so no packet reaches a real network. Where neither is allowed, or the peers'
//! Python is missing, the test skips with a message, unless FLUID_NODE_REQUIRE_PEERS=1 (set by
//! .ci/run), where a skip is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

const IN_NETNS: &str = "FLUID_NODE_TEST_IN_NETNS";

pub fn require_peers() -> bool {
    std::env::var("FLUID_NODE_REQUIRE_PEERS").is_ok_and(|v| v == "1")
}

pub fn skip(why: &str) {
    assert!(!require_peers(), "FLUID_NODE_REQUIRE_PEERS=1 but {why}");
    eprintln!("skipping: {why}");
}

/// `unshare` flags that give a private network namespace here.
pub fn namespace_flags() -> Option<&'static str> {
    ["-n", "-rn"].into_iter().find(|f| {
        Command::new("unshare")
            .args([f, "true"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// True inside the namespace: the caller does the test's work there. Outside, runs test `name`
/// (its full path in the test binary) in a new namespace with `env` set, asserts it passed, and
/// returns false.
pub fn enter(name: &str, env: &[(&str, &str)]) -> bool {
    if std::env::var_os(IN_NETNS).is_some() {
        for v in [
            "ROS_DOMAIN_ID",
            "ROS_LOCALHOST_ONLY",
            "ROS_AUTOMATIC_DISCOVERY_RANGE",
        ] {
            std::env::remove_var(v);
        }
        return true;
    }
    let Some(flags) = namespace_flags() else {
        skip("neither `unshare -n` nor `unshare -rn` is allowed here");
        return false;
    };
    let exe = std::env::current_exe().expect("test binary path");
    let status = Command::new("unshare")
        .args([
            flags,
            "bash",
            "-c",
            "ip link set lo up && exec \"$@\"",
            "bash",
        ])
        .arg(exe)
        .args([
            name,
            "--exact",
            "--include-ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(IN_NETNS, "1")
        .envs(env.iter().copied())
        .status()
        .expect("run unshare");
    assert!(
        status.success(),
        "{name} failed inside the network namespace"
    );
    false
}

/// The peers' Python (FLUID_NODE_PYTHON, else the venv .ci/run makes) if it imports `modules`
/// (a comma-separated Python import list).
pub fn peer_python(modules: &str) -> Option<PathBuf> {
    let p = std::env::var_os("FLUID_NODE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/peers-venv/bin/python")
        });
    let ok = Command::new(&p)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(p)
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fluid_node_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}
