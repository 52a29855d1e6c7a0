#!/usr/bin/env python3
"""fluid-node's `dambreak3d` scene run with SPlisHSPlasH (PyPI `pysplishsplash`), headless.

Part of tests/peers/sph_peers.sh; not part of the test suite. Reads
config/dambreak3d.yaml and writes the matching SPlisHSPlasH scene:

* particleRadius = spacing / 2 (support radius 4 r = fluid-node's h = 2 spacing, cubic spline);
* each fluid block as a FluidBlock holding the same lattice as fluid-node's: first particle half a
  spacing from the tank wall, round(extent / spacing) particles per axis (SPlisHSPlasH puts the
  first particle one diameter from the block's start and round(extent / diameter) - 1 per axis,
  so the block is shifted and widened by one diameter);
* the tank as a box with `isWall: true`, Akinci 2012 wall particles (boundaryHandlingMethod 0),
  the box grown by one particle radius on each side, so that its single layer of wall particles
  lies where fluid-node's first wall layer lies (half a spacing outside the tank);
* z up: gravitation [0, 0, -9.81] (the scene's gravity), rest density, XSPH 0.01 and no other
  viscosity, fixed time step (no CFL), maxError 0.1 (percent, SPlisHSPlasH's unit = fluid-node's
  eta 0.001), 2 minimum and 100 maximum iterations; DFSPH: its default divergence solve.

The time-step and XSPH settings are set through the bindings after initSimulation() (SPlisHSPlasH
2.19's Python path does not apply them from the scene's Configuration block) and read back.

Per step: wall time between two time-step callbacks (the step alone; the measuring is outside it),
the solver's iteration count, and the density SPlisHSPlasH computed for each fluid particle at the
start of that step (FluidModel field "density"): mean compression mean(max(rho - rho0, 0)) / rho0
and the worst particle's rho / rho0 - 1, both averaged over the timed steps, as fluid_bench does.
Prints one JSON object on stdout (progress and SPlisHSPlasH's own log on stderr).
"""

import argparse
import json
import math
import os
import resource
import sys
import time

import numpy as np
import yaml

METHODS = {"pcisph": 1, "dfsph": 4}

UNIT_BOX_OBJ = """v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""


def lattice_count(blocks, spacing):
    return sum(
        math.prod(max(round((h - l) / spacing), 1) for l, h in zip(b["min"], b["max"]))
        for b in blocks
    )


def spacing_for(scene, particles):
    """The spacing fluid_bench --particles picks (src/cases.rs)."""
    s0 = scene["fluid"]["spacing"]
    blocks = scene["fluid_blocks"]
    s = s0 * (lattice_count(blocks, s0) / particles) ** (1.0 / 3.0)
    return min(
        (s * f for f in (1.0, 1.0 + 1e-6, 1.0 - 1e-6)),
        key=lambda x: abs(lattice_count(blocks, x) - particles),
    )


def write_scene(cfg, spacing, method, out_dir):
    r = spacing / 2.0
    solver = cfg["solver"]
    lo, hi = cfg["tank"]["min"], cfg["tank"]["max"]
    obj = os.path.join(out_dir, "UnitBox.obj")
    with open(obj, "w") as f:
        f.write(UNIT_BOX_OBJ)
    blocks = []
    for b in cfg["fluid_blocks"]:
        n = [max(round((h - l) / spacing), 1) for l, h in zip(b["min"], b["max"])]
        start = [l + spacing / 2.0 - spacing for l in b["min"]]
        end = [s + (k + 1) * spacing for s, k in zip(start, n)]
        blocks.append(
            {"denseMode": 0, "start": start, "end": end, "translation": [0, 0, 0], "scale": [1, 1, 1]}
        )
    max_error_percent = solver["eta"] * 100.0
    conf = {
        "particleRadius": r,
        "numberOfStepsPerRenderUpdate": 1,
        "density0": cfg["fluid"]["rest_density"],
        "simulationMethod": METHODS[method],
        "gravitation": cfg["gravity"],
        "cflMethod": 0,
        "timeStepSize": cfg["time"]["dt"],
        "minIterations": solver["min_iterations"],
        "maxIterations": solver["max_iterations"],
        "maxError": max_error_percent,
        "maxIterationsV": 100,
        "maxErrorV": 0.1,
        "enableDivergenceSolver": True,
        "boundaryHandlingMethod": 0,
        "enableVTKExport": False,
        "enablePartioExport": False,
        "enableRigidBodyExport": False,
        "enableStateExport": False,
        "enableAsyncExport": False,
    }
    scene = {
        "Configuration": conf,
        "Materials": [
            {
                "id": "Fluid",
                "viscosityMethod": 0,
                "viscosity": 0.0,
                "xsph": cfg["fluid"].get("xsph", 0.0),
                "xsphBoundary": 0.0,
            }
        ],
        "RigidBodies": [
            {
                "geometryFile": obj,
                "translation": [(l + h) / 2.0 for l, h in zip(lo, hi)],
                "rotationAxis": [1, 0, 0],
                "rotationAngle": 0,
                "scale": [h - l + 2.0 * r for l, h in zip(lo, hi)],
                "color": [0.1, 0.4, 0.6, 1.0],
                "isDynamic": False,
                "isWall": True,
            }
        ],
        "FluidBlocks": blocks,
    }
    path = os.path.join(out_dir, f"dambreak3d_{method}.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path, scene


def param_index(obj, name):
    names = [obj.getName(i) for i in range(obj.numParameters())]
    return names.index(name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/dambreak3d.yaml")
    ap.add_argument("--particles", type=int, default=24000)
    ap.add_argument("--spacing", type=float, help="override (sph_peers.sh passes fluid_bench's)")
    ap.add_argument("--method", choices=sorted(METHODS), default="pcisph")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--warmup-steps", type=int, default=20)
    ap.add_argument("--out-dir", default="target/sph-peers")
    ap.add_argument("--json", action="store_true", help="accepted (JSON is the only output)")
    a = ap.parse_args()
    # The first step is never timed (its callback comes after SPlisHSPlasH's deferred set-up).
    a.warmup_steps = max(a.warmup_steps, 1)

    with open(a.config) as f:
        cfg = yaml.safe_load(f)
    assert cfg["dim"] == 3, "a 3D scene"
    spacing = a.spacing or spacing_for(cfg, a.particles)
    expected = lattice_count(cfg["fluid_blocks"], spacing)
    out_dir = os.path.abspath(os.path.join(a.out_dir, f"{a.method}_{expected}"))
    os.makedirs(out_dir, exist_ok=True)
    scene_file, scene = write_scene(cfg, spacing, a.method, out_dir)

    # SPlisHSPlasH's own log goes to stdout: keep stdout for our JSON.
    sys.stdout.flush()
    json_out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)

    import pysplishsplash as sph

    base = sph.Exec.SimulatorBase()
    dt = cfg["time"]["dt"]
    total = a.warmup_steps + a.steps
    scene["Configuration"]["stopAt"] = (total + 0.5) * dt
    with open(scene_file, "w") as f:
        json.dump(scene, f, indent=1)
    base.init(useGui=False, sceneFile=scene_file, outputDir=os.path.join(out_dir, "output"))
    base.initSimulation()
    sim = sph.Simulation.getCurrent()
    ts = sim.getTimeStep()
    fm = sim.getFluidModel(0)
    xsph = fm.getXSPH()
    conf = scene["Configuration"]
    ts.setValueFloat(param_index(ts, "maxError"), conf["maxError"])
    ts.setValueUInt(param_index(ts, "minIterations"), conf["minIterations"])
    ts.setValueUInt(param_index(ts, "maxIterations"), conf["maxIterations"])
    xsph.setValueFloat(param_index(xsph, "xsph"), scene["Materials"][0]["xsph"])
    xsph.setValueFloat(param_index(xsph, "xsphBoundary"), 0.0)

    n = fm.numActiveParticles()
    x = np.array([fm.getPosition(i) for i in range(n)])
    if n != expected:
        sys.exit(f"SPlisHSPlasH made {n} fluid particles, fluid-node {expected}")
    print(
        f"[splishsplash {a.method}] {n} fluid particles in {x.min(0)} .. {x.max(0)}, spacing {spacing:.6g}",
        file=sys.stderr,
    )
    rho0 = fm.getDensity0()
    it_idx = param_index(ts, "iterations")
    itv_idx = param_index(ts, "iterationsV") if a.method == "dfsph" else None

    state = {"k": 0, "t_end": None, "last": time.perf_counter()}
    step_ms, iters, iters_v, err_avg, err_max = [], [], [], [], []
    settings = {}

    def on_step():
        t = time.perf_counter()
        state["k"] += 1
        k = state["k"]
        if k == 1:
            settings.update(
                maxError_percent=ts.getValueFloat(param_index(ts, "maxError")),
                minIterations=ts.getValueUInt(param_index(ts, "minIterations")),
                xsph=xsph.getValueFloat(param_index(xsph, "xsph")),
                gravitation=[float(g) for g in sim.getVec3ValueReal(sim.GRAVITATION)],
                dt=sph.TimeManager.getCurrent().getTimeStepSize(),
                boundary_particles=sim.getBoundaryModel(0).numberOfParticles(),
                boundary_model=type(sim.getBoundaryModel(0)).__name__,
                time_step=type(ts).__name__,
            )
        if state["t_end"] is not None and k <= total:
            ms = (t - state["t_end"]) * 1e3
            if k > a.warmup_steps:
                d = np.asarray(fm.getFieldBuffer("density"))[:n].astype(np.float64)
                step_ms.append(ms)
                iters.append(ts.getValueUInt(it_idx))
                if itv_idx is not None:
                    iters_v.append(ts.getValueUInt(itv_idx))
                err_avg.append(np.maximum(d - rho0, 0.0).mean() / rho0)
                err_max.append(d.max() / rho0 - 1.0)
            if time.perf_counter() - state["last"] > 2.0:
                print(f"[splishsplash {a.method}] step {k}/{total} {ms:.1f} ms", file=sys.stderr)
                state["last"] = time.perf_counter()
        state["t_end"] = time.perf_counter()

    base.setTimeStepCB(on_step)
    t0 = time.perf_counter()
    base.runSimulation()
    wall = time.perf_counter() - t0
    base.cleanup()

    out = {
        "case": "dambreak3d",
        "solver": "splishsplash",
        "version": getattr(sph, "__version__", "2.19.0"),
        "method": a.method,
        "fluid_particles": n,
        "spacing": spacing,
        "steps": len(step_ms),
        "warmup_steps": a.warmup_steps,
        "ms_per_step": float(np.median(step_ms)) if step_ms else None,
        "iterations": float(np.mean(iters)) if iters else None,
        "iterations_divergence": float(np.mean(iters_v)) if iters_v else None,
        "density_error_avg": float(np.mean(err_avg)) if err_avg else None,
        "density_error_max": float(np.mean(err_max)) if err_max else None,
        "threads": int(os.environ.get("OMP_NUM_THREADS", "0")) or None,
        "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY", "default"),
        "run_wall_s": wall,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "settings_read_back": settings,
    }
    json_out.write(json.dumps(out) + "\n")
    json_out.flush()


if __name__ == "__main__":
    main()
