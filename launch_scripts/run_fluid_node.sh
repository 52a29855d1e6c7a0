#!/usr/bin/env bash
# Starts fluid_node from this checkout, without a ROS install, as the package's launch files do:
# the params file launch/fluid_node_params.yaml and no remaps. Extra arguments are passed on as
# ros-args, e.g.:
#   launch_scripts/run_fluid_node.sh -p scene:=config/dambreak3d.yaml -p duration:=2
# On a machine that must not send DDS packets to the network, run it inside a private network
# namespace:  unshare -n bash -c 'ip link set lo up; launch_scripts/run_fluid_node.sh'
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${FLUID_NODE_BIN:-$root/target/release/fluid_node}"
if [ ! -x "$bin" ]; then
  (cd "$root" && cargo build --release --bin fluid_node)
fi
exec "$bin" --ros-args --params-file "$root/launch/fluid_node_params.yaml" "$@"
