#!/usr/bin/env bash
# Regenerates the figures under docs/ that docs/benchmarks.md shows:
#   docs/sweep/    the quick sweep's charts, and under robot/ config/sweeps/robot_stability.yaml's (fluid_bench sweep --quick; the full sweep is
#                  `fluid_bench sweep config/sweeps/full.yaml --out DIR`, hours)
#   docs/pictures/ a contact sheet of each paper scene, recorded by the node and drawn by
#                  `fluid_node render` (turbulence off / on side by side for the cube)
#   docs/peers.txt the side-by-side table against SPlisHSPlasH and salva3d, with PEERS=1 (9 min)
# Usage: docs/regenerate.sh   (from anywhere; about 2.5 min on 2 cores without PEERS=1)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bins
bin=target/release
work=target/docs
rm -rf "$work" && mkdir -p "$work" docs/sweep docs/pictures

"$bin/fluid_bench" sweep --quick --no-progress --out "$work/sweep" > "$work/sweep.json"
cp "$work"/sweep/*.png docs/sweep/
cp "$work/sweep/runs.csv" "$work/sweep/summary.json" docs/sweep/
# Scaling from 10k to 1M particles (about 25 s: five timed steps each).
"$bin/fluid_bench" sweep config/sweeps/scaling.yaml --no-progress --out "$work/scaling" > /dev/null
cp "$work/scaling/scaling.png" docs/sweep/scaling_10k_1m.png
cp "$work/scaling/runs.csv" docs/sweep/scaling_runs.csv
# The robot scenes' stability map: towed plate against thickness, default scene iterations
# against Δt (about 1.5 min).
"$bin/fluid_bench" sweep config/sweeps/robot_stability.yaml --no-progress --out "$work/robot" > /dev/null
mkdir -p docs/sweep/robot
cp "$work"/robot/*.png "$work/robot/runs.csv" "$work/robot/summary.json" docs/sweep/robot/

# The node speaks DDS: it runs in a private network namespace with only loopback (no packet leaves).
record() { # name scene seconds [extra -p ...]
  local name=$1 scene=$2 secs=$3; shift 3
  local extra=()
  for p in "$@"; do extra+=(-p "$p"); done
  unshare -n bash -c 'ip link set lo up; exec "$@"' bash \
    "$bin/fluid_node" --ros-args -p scene:="$scene" -p duration:="$secs" -p real_time_factor:=0.0 \
    -p cloud_rate:=60.0 -p record.path:="$work/bags/$name" --log-level warn "${extra[@]}" > /dev/null
}
record default config/default.yaml 2.0
record cube_flow2d_off config/cube_flow2d.yaml 0.015 turbulence.enabled:=false cloud_rate:=2000.0
record cube_flow2d_on config/cube_flow2d.yaml 0.015 cloud_rate:=2000.0
record cube_flow3d_off config/cube_flow3d.yaml 0.015 turbulence.enabled:=false cloud_rate:=2000.0
record cube_flow3d_on config/cube_flow3d.yaml 0.015 cloud_rate:=2000.0
record propeller2d config/propeller2d.yaml 0.5
record elastic_bar2d config/elastic_bar2d.yaml 0.5
record elastic_bar3d config/elastic_bar3d.yaml 0.2 cloud_rate:=30.0
record dolphin3d config/dolphin3d.yaml 0.2 cloud_rate:=30.0

draw() { # picture bag... [-- render options]
  local name=$1; shift
  "$bin/fluid_node" render "$@" --quiet --width 640 --out "$work/render/$name" > /dev/null
  cp "$work/render/$name/contact_sheet.png" "docs/pictures/$name.png"
}
draw default "$work/bags/default"
draw cube_flow2d "$work/bags/cube_flow2d_off" "$work/bags/cube_flow2d_on" --labels "turbulence off,turbulence on" --sheet 4
# A section 4 cm thick through the cube: the water in front of it would hide the wake.
draw cube_flow3d "$work/bags/cube_flow3d_off" "$work/bags/cube_flow3d_on" --labels "turbulence off,turbulence on" --sheet 4 --slab 0.16:0.20
draw propeller2d "$work/bags/propeller2d"
draw elastic_bar2d "$work/bags/elastic_bar2d"
draw elastic_bar3d "$work/bags/elastic_bar3d" --bodies-on-top
draw dolphin3d "$work/bags/dolphin3d" --bodies-on-top

if [ "${PEERS:-0}" = 1 ]; then
  tests/peers/sph_peers.sh | tee docs/peers.txt
fi
{ echo "Generated $(date -u +%Y-%m-%d) on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)) by docs/regenerate.sh"; } > docs/MACHINE.txt
ls docs/sweep docs/pictures
