//! Running DDS tests inside a private network namespace (the project's network rule): a test
//! re-executes itself, exactly, under `unshare -n` (or `unshare -rn` without root) with only
//! loopback up, so no packet reaches a real network; the parent checks that the child ran exactly
//! that one test. The independent Python peers live in a venv that the first test to need it
//! creates (`target/peers-venv`, the pinned packages, behind a file lock so parallel tests share
//! one). Nothing here skips: a machine that cannot give a namespace or the venv fails the test
//! with the command that fixes it.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::Command;

const IN_NETNS: &str = "FLUID_NODE_TEST_IN_NETNS";

/// The peers' packages, pinned: Cyclone DDS for Python (the node's DDS interop test), the bag
/// readers mcap + mcap-ros2-support and rosbags (the recorder's tests), and websockets (the
/// Foxglove client).
pub const PEER_PACKAGES: &[&str] = &[
    "cyclonedds==11.0.1",
    "mcap==1.6.0",
    "mcap-ros2-support==0.6.0",
    "rosbags==0.11.9",
    "websockets==17.4",
];
const PEER_MODULES: &str =
    "cyclonedds.domain, mcap, mcap_ros2.decoder, rosbags.highlevel, websockets.sync.client";

fn imports(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", &format!("import {PEER_MODULES}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The peers' Python: `FLUID_NODE_PYTHON` where set (it must import every peer module), else
/// `target/peers-venv`, created or completed here on first use. Call it before [`enter`]: the
/// venv installs from the package registry, which the namespace cannot reach.
pub fn peers_python() -> PathBuf {
    if let Some(p) = std::env::var_os("FLUID_NODE_PYTHON") {
        let p = PathBuf::from(p);
        assert!(
            imports(&p),
            "FLUID_NODE_PYTHON={} cannot import {PEER_MODULES}; unset it and the tests make \
             target/peers-venv themselves",
            p.display()
        );
        return p;
    }
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let venv = target.join("peers-venv");
    let python = venv.join("bin/python");
    if imports(&python) {
        return python;
    }
    std::fs::create_dir_all(&target).expect("target/");
    let lock = File::create(target.join("peers-venv.lock")).expect("target/peers-venv.lock");
    lock.lock().expect("lock target/peers-venv.lock");
    if !imports(&python) {
        let fix = format!(
            "python3 -m venv target/peers-venv && target/peers-venv/bin/pip install {}",
            PEER_PACKAGES.join(" ")
        );
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .output();
        match made {
            Ok(o) if o.status.success() => {}
            Ok(o) => panic!(
                "python3 -m venv target/peers-venv failed:\n{}\nInstall Python's venv module \
                 (Debian: apt-get install python3-venv), then run the tests again",
                String::from_utf8_lossy(&o.stderr)
            ),
            Err(e) => panic!(
                "no python3 ({e}): install Python 3 with its venv module (Debian: apt-get \
                 install python3 python3-venv), then run the tests again"
            ),
        }
        let out = Command::new(&python)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .args(PEER_PACKAGES)
            .output()
            .expect("run the venv's pip");
        assert!(
            out.status.success(),
            "installing the peers failed:\n{}\nFix the cause and run: {fix}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            imports(&python),
            "the peers' venv cannot import {PEER_MODULES}; run: {fix}"
        );
    }
    python
}

/// `unshare` flags that give a private network namespace here.
pub fn namespace_flags() -> &'static str {
    ["-n", "-rn"]
        .into_iter()
        .find(|f| {
            Command::new("unshare")
                .args([f, "true"])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .expect(
            "neither `unshare -n` nor `unshare -rn` gives a private network namespace here: run \
             the tests as root, or allow unprivileged user namespaces \
             (sysctl kernel.unprivileged_userns_clone=1); util-linux provides unshare",
        )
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
    let flags = namespace_flags();
    let exe = std::env::current_exe().expect("test binary path");
    let out = Command::new("unshare")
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
        .output()
        .expect("run unshare");
    let stdout = String::from_utf8_lossy(&out.stdout);
    print!("{stdout}");
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "{name} failed inside the network namespace"
    );
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("test result: ok. 1 passed;")),
        "{name}: the namespace's child ran no test (is the name right?)"
    );
    false
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fluid_node_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}
