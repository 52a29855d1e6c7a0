#!/usr/bin/env bash
# Peers side by side: fluid-node PCISPH and DFSPH, SPlisHSPlasH 2.19 (PyPI pysplishsplash)
# PCISPH and DFSPH, and salva3d DFSPH on the identical dambreak3d scene (config/dambreak3d.yaml),
# at 24,000 and 98,304 fluid particles, equal threads; prints a table of ms per step,
# iterations, measured mean compression and worst particle, peak memory and fluid-node / peer.
#
# A documented command, not part of the test run:
#     tests/peers/sph_peers.sh
# Environment (all optional):
#     THREADS=2                 threads of every solver (OMP_NUM_THREADS, rayon)
#     SIZES="24000 98304"       fluid particle counts
#     STEPS_SMALL=500 WARMUP_SMALL=20    timed / untimed steps at the first size
#     STEPS_LARGE=300 WARMUP_LARGE=20    ... at the others
#         The timed window must cover the column's collapse: over the first ~0.12 s
#         SPlisHSPlasH's mean compression passes through zero (0.68% at step 1, 0.0006% at step
#         21, 0.3% by step 300 at 24k), so a short window measured it 7× below its level over
#         0.5 s (0.021% over steps 20-120, 0.154% over 20-520).
#     SPH_PEERS_VENV=target/sph-peers-venv   venv for pysplishsplash, numpy, pyyaml
#     SPH_PEERS_OUT=target/sph-peers         results.jsonl, peers.csv, logs, SPlisHSPlasH scenes
#     OMP_WAIT_POLICY           passed through to SPlisHSPlasH when set (default: libgomp's own)
#     PEERS_SKIP="salva"        leave out peers by name (fluidnode, sph_pcisph, sph_dfsph, salva)
#     FLUIDNODE_ARGS=""         more fluid_bench arguments, e.g. "--set solver.warm_start=0"
#                               (the published PCISPH start, p = 0; the scene starts from half
#                               the last step's pressure)
# Needs: python3 with venv, cargo, network to PyPI and crates.io on the first run, and the
# system's libGLdispatch.so.0 (apt-get install libglvnd0 libgl1; installed here when missing and
# apt-get can run). The pysplishsplash wheel bundles a libGLdispatch that clashes with the
# system's one: the system one is preloaded (LD_PRELOAD) to avoid a crash on import.
# Timings are wall milliseconds per step, median over the timed steps; fluid-node runs before
# and after the peers at each size and its row is the mean of the two medians.
set -euo pipefail
cd "$(dirname "$0")/../.."

THREADS=${THREADS:-2}
SIZES=${SIZES:-"24000 98304"}
VENV=${SPH_PEERS_VENV:-target/sph-peers-venv}
OUT=${SPH_PEERS_OUT:-target/sph-peers}
SKIP=${PEERS_SKIP:-}
read -r -a EXTRA <<<"${FLUIDNODE_ARGS:-}"
mkdir -p "$OUT"
RESULTS=$OUT/results.jsonl
LOG=$OUT/log.txt
: >"$RESULTS"
: >"$LOG"

say() { echo "[sph_peers] $*" >&2; }
skip() { [[ " $SKIP " == *" $1 "* ]]; }
as_root() { if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else return 1; fi; }

# --- what it needs --------------------------------------------------------------------------
find_gldispatch() {
    for p in /lib/x86_64-linux-gnu/libGLdispatch.so.0 /usr/lib/x86_64-linux-gnu/libGLdispatch.so.0 \
        /lib/aarch64-linux-gnu/libGLdispatch.so.0 /usr/lib64/libGLdispatch.so.0; do
        [ -e "$p" ] && { echo "$p"; return 0; }
    done
    ldconfig -p 2>/dev/null | awk '/libGLdispatch\.so\.0 / {print $NF; exit}'
}
GLD=$(find_gldispatch || true)
if [ -z "$GLD" ] || [ ! -x /usr/bin/time ]; then
    say "installing libglvnd0 libgl1 time (apt-get)"
    as_root apt-get update -qq >&2 && as_root apt-get install -y -qq libglvnd0 libgl1 time >&2 ||
        say "apt-get failed: install libglvnd0 libgl1 time by hand"
    GLD=$(find_gldispatch || true)
fi
[ -n "$GLD" ] || { say "no libGLdispatch.so.0 on this system"; exit 1; }

if [ ! -x "$VENV/bin/python" ]; then
    say "creating $VENV"
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -m pip show -q pysplishsplash numpy pyyaml >/dev/null 2>&1; then
    say "installing pysplishsplash 2.19.0, numpy, pyyaml into $VENV"
    "$VENV/bin/python" -m pip install -q "pysplishsplash==2.19.0" numpy pyyaml >&2
fi
PY=$VENV/bin/python

say "building fluid_bench and salva_peer (release)"
cargo build --release --bin fluid_bench >&2
skip salva || cargo build --release --features peers --bin salva_peer >&2

# --- one run: its JSON line, tagged, plus /usr/bin/time's max RSS ---------------------------
run_one() { # label size cmd...
    local label=$1 size=$2
    shift 2
    local tfile=$OUT/time.txt jfile=$OUT/out.json rss_kb=""
    say "$label at $size: $*"
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -v -o "$tfile" "$@" >"$jfile" 2>>"$LOG"
        rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$tfile")
    else
        "$@" >"$jfile" 2>>"$LOG"
    fi
    "$PY" - "$label" "$size" "${rss_kb:-0}" "$jfile" >>"$RESULTS" <<'EOF'
import json, sys
label, size, rss_kb, path = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
rows = [json.loads(l) for l in open(path) if l.strip().startswith("{")]
row = next(r for r in rows if "ms_per_step" in r and not r.get("summary"))
row.update(label=label, size=size, max_rss_mb=rss_kb / 1024.0 if rss_kb else row.get("peak_rss_mb"))
print(json.dumps(row))
EOF
    tail -n 1 "$RESULTS" >&2
}

LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
first=1
for N in $SIZES; do
    if [ $first = 1 ]; then
        STEPS=${STEPS_SMALL:-500} WARM=${WARMUP_SMALL:-20}
    else
        STEPS=${STEPS_LARGE:-300} WARM=${WARMUP_LARGE:-20}
    fi
    first=0
    bench=(target/release/fluid_bench dambreak3d --particles "$N" --threads "$THREADS"
        --steps "$STEPS" --warmup-steps "$WARM" --json "${EXTRA[@]}")
    run_one fluidnode_pcisph "$N" "${bench[@]}"
    run_one fluidnode_dfsph "$N" "${bench[@]}" --method dfsph
    SPACING=$(tail -n 1 "$RESULTS" | "$PY" -c 'import json,sys; print(json.loads(sys.stdin.read())["spacing"])')
    for m in pcisph dfsph; do
        skip "sph_$m" && continue
        run_one "splishsplash_$m" "$N" env OMP_NUM_THREADS="$THREADS" LD_PRELOAD="$GLD" \
            "$PY" tests/peers/splishsplash_dambreak.py --particles "$N" --spacing "$SPACING" \
            --method "$m" --steps "$STEPS" --warmup-steps "$WARM" --out-dir "$OUT/scenes"
    done
    if ! skip salva; then
        run_one salva_dfsph "$N" env RAYON_NUM_THREADS="$THREADS" target/release/salva_peer \
            --particles "$N" --threads "$THREADS" --steps "$STEPS" --warmup-steps "$WARM" --json
    fi
    run_one fluidnode_pcisph "$N" "${bench[@]}"
    run_one fluidnode_dfsph "$N" "${bench[@]}" --method dfsph
done
LOAD_END=$(cut -d' ' -f1-3 /proc/loadavg)

# --- the table --------------------------------------------------------------------------------
MACHINE="$(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores ($(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo)), load average $LOAD_START at start, $LOAD_END at end, threads $THREADS, OMP_WAIT_POLICY ${OMP_WAIT_POLICY:-unset (libgomp default)}${FLUIDNODE_ARGS:+, fluid_bench $FLUIDNODE_ARGS}"
"$PY" - "$RESULTS" "$OUT/peers.csv" "$MACHINE" <<'EOF'
import json, sys
from collections import defaultdict
rows = [json.loads(l) for l in open(sys.argv[1])]
machine = sys.argv[3]
names = {
    "fluidnode_pcisph": "fluid-node PCISPH",
    "fluidnode_dfsph": "fluid-node DFSPH",
    "splishsplash_pcisph": "SPlisHSPlasH 2.19 PCISPH",
    "splishsplash_dfsph": "SPlisHSPlasH 2.19 DFSPH",
    "salva_dfsph": "salva3d 0.11 DFSPH",
}
by = defaultdict(list)
for r in rows:
    by[(r["size"], r["label"])].append(r)

def merged(runs):
    if len(runs) == 1:
        return dict(runs[0], ms_list=[runs[0]["ms_per_step"]])
    m = dict(runs[0])
    for k in ("ms_per_step", "iterations", "density_error_avg", "density_error_max", "max_rss_mb"):
        vals = [r[k] for r in runs if r.get(k) is not None]
        m[k] = sum(vals) / len(vals) if vals else None
    m["max_rss_mb"] = max(r["max_rss_mb"] for r in runs)
    m["ms_list"] = [r["ms_per_step"] for r in runs]
    return m

def pct(x, signed=False):
    return "-" if x is None else (f"{100 * x:+.3f}" if signed else f"{100 * x:.3f}")

print(f"dambreak3d peers side by side: {machine}")
hdr = f"{'fluid':>7} {'solver':<26} {'ms/step':>9} {'iters':>6} {'mean compr %':>12} {'worst %':>8} {'peak MB':>8} {'fluid-node/peer':>15}"
print(hdr)
print("-" * len(hdr))
csv = ["size,solver,method,ms_per_step,iterations,density_error_avg,density_error_max,peak_rss_mb,steps,warmup_steps,threads"]
goals = []
for size in sorted({r["size"] for r in rows}):
    table = {lab: merged(by[(size, lab)]) for lab in names if by.get((size, lab))}
    # Each peer is compared with fluid-node running the same method (salva3d: DFSPH).
    ours_of = lambda lab: table.get("fluidnode_pcisph" if lab.endswith("pcisph") else "fluidnode_dfsph")
    for lab, r in table.items():
        ours = ours_of(lab)
        ratio = "" if lab.startswith("fluidnode") or not ours else f"{ours['ms_per_step'] / r['ms_per_step']:.3f}"
        ms = f"{r['ms_per_step']:.1f}"
        if len(r["ms_list"]) > 1:
            ms += "*"
        it = "n/a" if r.get("iterations") is None else f"{r['iterations']:.2f}"
        print(f"{r['fluid_particles']:>7} {names[lab]:<26} {ms:>9} {it:>6} {pct(r['density_error_avg']):>12} "
              f"{pct(r['density_error_max'], True):>8} {r['max_rss_mb']:>8.0f} {ratio:>15}")
        csv.append(",".join(str(v) for v in (size, lab.split("_")[0], r["method"], r["ms_per_step"], r.get("iterations"),
                   r["density_error_avg"], r["density_error_max"], r["max_rss_mb"], r["steps"], r["warmup_steps"], r.get("threads"))))
    for ours_lab, lab, want, what in (("fluidnode_pcisph", "splishsplash_pcisph", 1 / 3, "PCISPH at most 1/3 of SPlisHSPlasH PCISPH's time"),
                                      ("fluidnode_dfsph", "splishsplash_dfsph", 1 / 2, "DFSPH at most 1/2 of SPlisHSPlasH DFSPH's time")):
        ours, p = table.get(ours_lab), table.get(lab)
        if not ours or not p:
            continue
        ratio = ours["ms_per_step"] / p["ms_per_step"]
        t_ok = ratio <= want
        c_ok = ours["density_error_avg"] <= p["density_error_avg"]
        goals.append(f"  {size}: fluid-node {what}: ratio {ratio:.3f} (goal <= {want:.3f}) "
                     f"{'MET' if t_ok else 'MISSED by x%.2f' % (ratio / want)}; mean compression {pct(ours['density_error_avg'])}% vs "
                     f"{pct(p['density_error_avg'])}% {'(equal or lower: MET)' if c_ok else '(higher: MISSED by x%.2f)' % (ours['density_error_avg'] / p['density_error_avg'])}")
print("* fluid-node ran before and after the peers: mean of the two medians "
      + "; ".join(f"{s} {lab.split('_')[1]}: " + " / ".join(f"{m:.1f}" for m in merged(by[(s, lab)])["ms_list"])
                  for s in sorted({r['size'] for r in rows}) for lab in ("fluidnode_pcisph", "fluidnode_dfsph")
                  if by.get((s, lab))))
print("ms/step: wall median over the timed steps; mean compr: mean over particles of max(rho - rho0, 0) / rho0 and worst: max rho / rho0 - 1,")
print("both from each solver's own per-particle densities at the start of each step, averaged over the timed steps; peak MB: max RSS (/usr/bin/time -v),")
print("SPlisHSPlasH's includes the Python interpreter and numpy; fluid-node/peer: ratio of ms/step (below 1: fluid-node faster); salva reports no iteration count.")
print("Goals:")
print("\n".join(goals) if goals else "  (no pair to compare)")
open(sys.argv[2], "w").write("\n".join(csv) + "\n")
EOF
say "rows: $RESULTS, chart points: $OUT/peers.csv, solver logs: $LOG"
