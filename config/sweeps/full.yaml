# The full sweeps (hours on 2 cores):
#   cargo run --release --bin fluid_bench -- sweep config/sweeps/full.yaml --out sweep-full
# Writes sweep-full/runs.csv (one row per run), the charts (PNG and SVG) and summary.json.
# A spec may hold any of the three studies; copy this file and cut it down to run one.
threads: 2
accuracy:
  # One chart series each; every case runs with each at every resolution, for its whole
  # validated duration. WCSPH keeps the case's η (its speed of sound follows from it).
  series:
    - {name: WCSPH, method: wcsph}
    - {name: "PCISPH η=0.01", method: pcisph, set: {solver.eta: 0.01}}
    - {name: "PCISPH η=0.001", method: pcisph, set: {solver.eta: 0.001}}
    - {name: "PCISPH η=0.0001", method: pcisph, set: {solver.eta: 0.0001}}
  cases:
    # `errors` names the case's JSON fields that are errors (one chart each); a field where 1
    # is perfect takes `complement: true`.
    - case: dambreak2d
      errors: [front_error, height_error]
      particles: [800, 3200, 12800]
    - case: hydrostatic2d
      errors: [floor_force_error]
      particles: [800, 1800, 7200]
    - case: hydrostatic3d
      errors: [floor_force_error]
      particles: [1600, 5400, 18000]
    - case: buoyancy3d
      errors: [buoyancy_error]
      particles: [4000, 9576, 24000]
    - case: cube_flow2d
      errors: [{field: wake_fraction, complement: true}]
      particles: [3000, 6000, 24000]
    # D = 10, 15 and 20 r0, 16 s each (13 min per PCISPH run at 128k on 2 cores; WCSPH's
    # c = 10 U bounds its Δt to 0.2 ms, so its runs take hours).
    - case: cylinder2d
      errors: [cd_error, strouhal_error]
      particles: [32000, 72000, 128000]
stability:
  # Each cell runs `duration` at the fixed Δt named (the scene's CFL limit removed):
  # stable, guard tripped, or mean compression above the solver's η. Several resolutions add
  # the chart of the largest stable Δt against spacing.
  - name: dambreak2d
    case: dambreak2d
    duration: 1.0
    dt: [0.0005, 0.001, 0.002, 0.004, 0.008]
    particles: [800, 3200, 12800]
    variants:
      - {name: "WCSPH, turbulence off", method: wcsph, turbulence: false}
      - {name: "WCSPH, turbulence on", method: wcsph, turbulence: true}
      - {name: "WCSPH, on, no dissipation", method: wcsph, turbulence: true, set: {turbulence.dissipation: false}}
      - {name: "PCISPH, turbulence off", method: pcisph, turbulence: false}
      - {name: "PCISPH, turbulence on", method: pcisph, turbulence: true}
      - {name: "PCISPH, on, no dissipation", method: pcisph, turbulence: true, set: {turbulence.dissipation: false}}
  - name: square_stream2d
    case: square_stream2d
    duration: 0.3
    dt: [0.00025, 0.0005, 0.001, 0.002, 0.004]
    variants:
      - {name: "α = 0.1", set: {bodies.0.msm.alpha: 0.1}}
      - {name: "α = 0.2", set: {bodies.0.msm.alpha: 0.2}}
      - {name: "α = 0.4", set: {bodies.0.msm.alpha: 0.4}}
      - {name: "α = 0.6", set: {bodies.0.msm.alpha: 0.6}}
      - {name: "α = 0.8", set: {bodies.0.msm.alpha: 0.8}}
      - {name: "α = 1", set: {bodies.0.msm.alpha: 1.0}}
scaling:
  # Median ms per step of `steps` timed steps after the warm-up, per particle count and thread
  # count; the chart prints the fitted exponent of ms ∝ N^k.
  case: dambreak3d
  particles: [10000, 31623, 100000, 316228, 1000000]
  steps: 20
  warmup_steps: 5
  threads: [1, 2]
