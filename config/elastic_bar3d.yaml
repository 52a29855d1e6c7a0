# The paper's Fig. 1 (a: turbulence off, c: on) in 3D: urdf/elastic_bar.urdf (0.2 × 0.04 ×
# 0.02 m, 1100 kg/m³) stands upright (pitched −90°: 0.02 m along the tow, 0.04 m across), its top
# 0.03 m pinned to a drive that tows it along +x at 0.5 m/s through a pool 0.8 × 0.16 m with water
# 0.3 m deep under gravity; the rest of the bar is shape-matched (one cluster) and bends behind
# the towed top. r0 = 0.01 m, half Table I's 0.02 m: at 0.02 m the bar would be one particle
# thick. h = 2 r0, Δt = 0.002 s (Table I; the largest step, CFL 0.4 below it), μ = 0.3 Pa·s.
# Turbulence on (fluid_bench --turbulence off for Fig. 1 a). The run lasts 1 s.
dim: 3
fluid:
  spacing: 0.01
  rest_density: 1000
  viscosity: 0.3
  xsph: 0.01
solver:
  method: pcisph
  eta: 0.005
time:
  dt: 0.002
  cfl: 0.4
  duration: 1.0
  max_speed: 20
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [0.8, 0.16, 0.4]
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.8, 0.16, 0.3]
bodies:
  - name: bar
    urdf: package://fluid_node/elastic_bar.urdf
    pose: {xyz: [0.15, 0.08, 0.24], rpy: [0, -1.5707963267948966, 0]}
    kind: deformable
    velocity: [0.5, 0, 0]
    density: 1100
    msm:
      alpha: 0.5
      damping: 5
      pinned: {min: [0.07, -1, -1], max: [1, 1, 1]}
turbulence:
  enabled: true
