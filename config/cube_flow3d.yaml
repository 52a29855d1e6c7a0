# The paper's Fig. 5: a fixed cube (urdf/box.urdf, 0.1 m) in a 20 m/s stream, periodic along x
# with a period of 8 body lengths, no gravity, r0 = 0.01 m: about 100k fluid particles. A
# background pressure of 4ρU² (1.6 MPa) stands in for the ambient pressure of a fluid with no
# free surface (see cube_flow2d.yaml). Δt is CFL-limited, 0.3·h/(v_max + √(p_b/ρ0)). The run
# lasts until the stream has passed 3 body lengths (0.3 m / 20 m/s); fluid_bench reports
# wake_fraction then.
dim: 3
fluid:
  spacing: 0.01
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.1
solver:
  method: pcisph
  eta: 0.005
  background_pressure: 1600000
time:
  dt: 0.0004
  cfl: 0.3
  duration: 0.015
  max_speed: 80
gravity: [0, 0, 0]
tank:
  min: [0, 0, 0]
  max: [0.8, 0.36, 0.36]
  periodic: [x]
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.8, 0.36, 0.36]
    velocity: [20, 0, 0]
bodies:
  - name: cube
    urdf: package://fluid_node/box.urdf
    pose: {xyz: [0.2, 0.18, 0.18]}
    kind: fixed
turbulence:
  enabled: true
