# The paper's Fig. 6 in 2D: a deformable propeller (the y = 0 section of urdf/propeller.urdf: a
# hub disc r = 0.02 m and three blades 0.07 m long, 0.0064 m thick in the section) held at its
# hub in a periodic stream along x, no gravity (the paper's 2D scenes ignore it). Table I: r0 =
# 0.008 m, h = 0.016 m, μ = 0.6 Pa·s; Δt = 0.001 s, half Table I's (see below). The propeller
# (aluminium, 2700 kg/m³, as urdf/propeller.urdf says) is shape-matched as one cluster (the
# paper's eq. 8-9, α = 0.1: soft), the particles of the hub (|x|, |z| ≤ 0.021 m in the link
# frame) pinned to its fixed drive, so the blades flex in the stream. Tank as
# config/cube_flow2d.yaml (0.8 m periodic along x, 0.48 m across), the stream at 0.5 m/s.
# Measured (fluid_bench propeller2d): stable for the whole 1 s; 1 m/s runs 1 s at Δt = 0.0005 s.
# The whole 1 s at 0.5 m/s also runs at Δt = 0.002 s (6.6 ms/step), but the step stays at 0.001 s:
# α is a fraction per step (eq. 9), so at 0.002 s the same α makes the blades a quarter as stiff.
# Coarsened to 2,600 fluid particles their largest deformation is 4.9 mm after 20 ms and 5.9 mm
# after 40 ms at 0.002 s, against 3.5 and 0.9 mm at 0.001 s.
dim: 2
fluid:
  spacing: 0.008
  rest_density: 1000
  viscosity: 0.6
  xsph: 0.1
solver:
  method: pcisph
  eta: 0.005
time:
  dt: 0.001
  cfl: 0.4
  duration: 1.0
  max_speed: 20
gravity: [0, 0, 0]
tank:
  min: [0, 0]
  max: [0.8, 0.48]
  periodic: [x]
fluid_blocks:
  - min: [0, 0]
    max: [0.8, 0.48]
    velocity: [0.5, 0]
bodies:
  - name: propeller
    urdf: package://fluid_node/propeller.urdf
    pose: {xyz: [0.25, 0, 0.24]}
    kind: deformable
    density: 2700
    msm:
      alpha: 0.1
      damping: 5
      pinned: {min: [-0.021, -1, -0.021], max: [0.021, 1, 0.021]}
turbulence:
  enabled: true
