# The paper's Fig. 5 in 2D: a fixed square (the y = 0 section of urdf/box.urdf, 0.1 m) in a
# 20 m/s stream, periodic along x with a period of 8 body lengths, no gravity, r0 = 0.008 m
# (h = 0.016 m, the paper's Table I). The fluid has no free surface, so its pressure has no datum:
# a background pressure of 4ρU² (1.6 MPa) lets the suction behind the front corners pull instead
# of opening gaps (PCISPH clamps at p = 0; measured at 1 m/s: 2ρU² still left gaps and SPs on the
# side faces' front halves, 4ρU² none). Δt is CFL-limited, 0.3·h/(v_max + √(p_b/ρ0)), with XSPH
# 0.1 (the impulsive 20 m/s start blew up PCISPH at CFL 0.4 without it, measured). The run lasts
# until the stream has passed 3 body lengths (0.3 m / 20 m/s); fluid_bench reports wake_fraction
# then.
dim: 2
fluid:
  spacing: 0.008
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.1
solver:
  method: pcisph
  eta: 0.005
  background_pressure: 1600000
time:
  dt: 0.0003
  cfl: 0.3
  duration: 0.015
  max_speed: 80
gravity: [0, 0, 0]
tank:
  min: [0, 0]
  max: [0.8, 0.48]
  periodic: [x]
fluid_blocks:
  - min: [0, 0]
    max: [0.8, 0.48]
    velocity: [20, 0]
bodies:
  - name: cube
    urdf: package://fluid_node/box.urdf
    pose: {xyz: [0.2, 0, 0.24]}
    kind: fixed
turbulence:
  enabled: true
