#!/usr/bin/env bash
# Builds fluid_node as a ROS 2 package with colcon, as a ROS user does, in a temporary workspace,
# and checks the install the way the ROS tools use it:
# - the ament index marker share/ament_index/resource_index/packages/fluid_node;
# - the executable found as `ros2 run fluid_node fluid_node` finds it (AMENT_PREFIX_PATH, after
#   sourcing the install's setup.sh → the prefix holding the marker → lib/fluid_node/fluid_node)
#   runs the installed default scene for 0.2 s of simulated time and exits 0, in a private network
#   namespace; once more with the scene's compiled-in package directory taken away, so that
#   package://fluid_node/... can only resolve through AMENT_PREFIX_PATH into the install;
# - share/fluid_node/ holds package.xml, both launch files and their params file, the RViz config,
#   the scenes, every URDF of urdf/ and every mesh those URDFs name by package://fluid_node/.
#
# colcon-core and colcon-ros-cargo (which brings cargo-ament-build) are installed from PyPI into
# target/colcon-venv, reused while it imports. colcon passes cargo `--target-dir <build base>`;
# the workspace's build base for fluid_node is a link to this checkout's cargo target directory,
# so after `cargo build --release` (or `cargo test --release`) nothing is compiled again.
# Usage: tests/colcon_package.sh    (run by .ci/run after cargo test; needs root for unshare -n)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$repo/target}"
case "$target" in /*) ;; *) target="$repo/$target" ;; esac
venv="$repo/target/colcon-venv"
pins=(colcon-core==0.21.3 colcon-ros-cargo==0.2.0 cargo-ament-build==0.1.11)

fail() {
  echo "colcon_package: FAIL: $*" >&2
  exit 1
}

start=$(date +%s)
if ! "$venv/bin/python" -c "import colcon_core, colcon_ros_cargo" >/dev/null 2>&1 \
  || [ ! -x "$venv/bin/cargo-ament-build" ]; then
  rm -rf "$venv"
  if ! python3 -m venv "$venv" >/dev/null 2>&1; then
    if command -v apt-get >/dev/null 2>&1; then
      apt-get update -qq && apt-get install -y -qq python3-venv
    fi
    rm -rf "$venv"
    python3 -m venv "$venv"
  fi
  "$venv/bin/pip" install -q --disable-pip-version-check "${pins[@]}"
fi
echo "colcon_package: venv ready after $(($(date +%s) - start)) s"

ws="$(mktemp -d "${TMPDIR:-/tmp}/fluid_node-colcon.XXXXXX")"
mkdir -p "$target"
# colcon writes its build-step files into the build base: remove them from the target dir after.
cleanup() {
  rm -rf "$ws"
  rm -f "$target"/colcon_build.rc "$target"/colcon_command_prefix_build.sh \
    "$target"/colcon_command_prefix_build.sh.env
}
trap cleanup EXIT
mkdir -p "$ws/src" "$ws/build"
ln -s "$repo" "$ws/src/fluid_node"
ln -s "$target" "$ws/build/fluid_node"

(
  cd "$ws"
  export PATH="$venv/bin:$PATH"
  colcon --log-base "$ws/log" build --paths "$ws/src/fluid_node" --build-base "$ws/build" \
    --install-base "$ws/install" --event-handlers console_direct- \
    --cargo-args " --release"
) || fail "colcon build failed (logs were in $ws/log)"
echo "colcon_package: colcon build done after $(($(date +%s) - start)) s"

# What `ros2 run` does: source the install, then look for the package in the ament index along
# AMENT_PREFIX_PATH.
set +u
# shellcheck disable=SC1091
. "$ws/install/setup.sh"
set -u
prefix=""
IFS=: read -ra prefixes <<<"${AMENT_PREFIX_PATH:-}"
for p in "${prefixes[@]}"; do
  if [ -f "$p/share/ament_index/resource_index/packages/fluid_node" ]; then
    prefix="$p"
    break
  fi
done
[ -n "$prefix" ] || fail "no prefix on AMENT_PREFIX_PATH (${AMENT_PREFIX_PATH:-unset}) holds share/ament_index/resource_index/packages/fluid_node"
share="$prefix/share/fluid_node"
for exe in fluid_node fluid_bench; do
  [ -x "$prefix/lib/fluid_node/$exe" ] || fail "lib/fluid_node/$exe is not installed"
done

for f in package.xml launch/fluid_node.launch.py launch/fluid_node.launch.xml \
  launch/fluid_node_params.yaml rviz/fluid_node.rviz config/default.yaml two_link_arm.urdf; do
  [ -f "$share/$f" ] || fail "share/fluid_node/$f is not installed"
done
for f in "$repo"/urdf/*.urdf "$repo"/config/*.yaml; do
  rel="${f#"$repo"/}"
  case "$rel" in urdf/*) rel="${rel#urdf/}" ;; esac
  cmp -s "$f" "$share/$rel" || fail "share/fluid_node/$rel is missing or differs from $f"
done
# Every package://fluid_node/ URI in the installed URDFs names an installed file.
uris=$(grep -oh 'package://fluid_node/[^"]*' "$share"/*.urdf | sort -u)
[ -n "$uris" ] || fail "no package://fluid_node/ URI in the installed URDFs"
for uri in $uris; do
  [ -f "$share/${uri#package://fluid_node/}" ] || fail "$uri does not resolve into the install"
done

# The installed node on the installed default scene, from a directory outside the checkout.
run_node() {
  unshare -n bash -c 'ip link set lo up; cd /; exec "$@"' run_node \
    "$prefix/lib/fluid_node/fluid_node" --ros-args -p scene:="$share/config/default.yaml" \
    -p duration:=0.2 -p real_time_factor:=0 -p record.enabled:=false --log-level warn "$@"
}
run_node || fail "lib/fluid_node/fluid_node on share/fluid_node/config/default.yaml exited $?"
run_node -p packages.fluid_node:=/nonexistent ||
  fail "with no package directory, package://fluid_node/ did not resolve through AMENT_PREFIX_PATH"

echo "colcon_package: ok: built, installed and ran from $prefix in $(($(date +%s) - start)) s"
