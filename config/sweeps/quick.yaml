# The quick sweep (`fluid_bench sweep --quick --out DIR`, and tests/sweep.rs): every study of
# config/sweeps/full.yaml with small, short cells, to prove the pipeline on 2 cores in well
# under 2.5 minutes. Its figures are not the full sweep's: coarse and short on purpose.
threads: 2
accuracy:
  series:
    - {name: WCSPH, method: wcsph}
    - {name: "PCISPH η=0.01", method: pcisph, set: {solver.eta: 0.01}}
    - {name: "PCISPH η=0.001", method: pcisph, set: {solver.eta: 0.001}}
    - {name: "PCISPH η=0.0001", method: pcisph, set: {solver.eta: 0.0001}}
  cases:
    # Settle 0.3 s, average the floor force over the last 1 s (the case's own window).
    - case: hydrostatic2d
      errors: [floor_force_error]
      particles: [200, 450]
      set: {time.duration: 1.3, settle.time: 0.3}
    - case: dambreak2d
      errors: [front_error, height_error]
      particles: [300, 600]
      set: {time.duration: 0.25}
    - case: cube_flow2d
      errors: [{field: wake_fraction, complement: true}]
      particles: [1500, 2500]
stability:
  - name: dambreak2d
    case: dambreak2d
    duration: 0.2
    dt: [0.0005, 0.001, 0.002, 0.004, 0.008]
    particles: [200, 450]
    variants: &variants
      - {name: "WCSPH, turbulence off", method: wcsph, turbulence: false}
      - {name: "WCSPH, turbulence on", method: wcsph, turbulence: true}
      - {name: "WCSPH, on, no dissipation", method: wcsph, turbulence: true, set: {turbulence.dissipation: false}}
      - {name: "PCISPH, turbulence off", method: pcisph, turbulence: false}
      - {name: "PCISPH, turbulence on", method: pcisph, turbulence: true}
      - {name: "PCISPH, on, no dissipation", method: pcisph, turbulence: true, set: {turbulence.dissipation: false}}
  - name: square_stream2d
    case: square_stream2d
    duration: 0.05
    dt: [0.0005, 0.001, 0.004]
    variants:
      - {name: "α = 0.1", set: {bodies.0.msm.alpha: 0.1}}
      - {name: "α = 0.5", set: {bodies.0.msm.alpha: 0.5}}
      - {name: "α = 1", set: {bodies.0.msm.alpha: 1.0}}
scaling:
  case: dambreak3d
  particles: [2000, 4000, 8000]
  steps: 10
  warmup_steps: 3
  threads: [1, 2]
