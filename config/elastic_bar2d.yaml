# The paper's Fig. 1 (a: turbulence off, c: on) in 2D: an elastic bar moved through water. The
# y = 0 section of urdf/elastic_bar.urdf (0.2 × 0.02 m, 1100 kg/m³) stands upright (pitched
# −90°), its top 0.03 m pinned to a drive that tows it along +x at 0.5 m/s through a pool 0.8 m
# long with water 0.3 m deep under gravity; the rest of the bar is shape-matched (one cluster)
# and bends behind the towed top. Table I (2D): r0 = 0.008 m, h = 0.016 m, μ = 0.6 Pa·s; Δt =
# 0.001 s (the largest step; CFL 0.4 below it), half Table I's. The whole 1 s also runs at
# 0.002 s (10.1 ms/step), but the step stays at 0.001 s: α is a fraction per step (eq. 9), and
# at 0.002 s the same α makes the bar a quarter as stiff (config/propeller2d.yaml). Turbulence
# on (fluid_bench --turbulence off for Fig. 1 a). The run lasts 1 s.
dim: 2
fluid:
  spacing: 0.008
  rest_density: 1000
  viscosity: 0.6
  xsph: 0.01
solver:
  method: pcisph
  eta: 0.005
time:
  dt: 0.001
  cfl: 0.4
  duration: 1.0
  max_speed: 20
gravity: [0, 0, -9.81]
tank:
  min: [0, 0]
  max: [0.8, 0.4]
fluid_blocks:
  - min: [0, 0]
    max: [0.8, 0.3]
bodies:
  - name: bar
    urdf: package://fluid_node/elastic_bar.urdf
    pose: {xyz: [0.15, 0, 0.24], rpy: [0, -1.5707963267948966, 0]}
    kind: deformable
    velocity: [0.5, 0, 0]
    density: 1100
    msm:
      alpha: 0.5
      damping: 5
      pinned: {min: [0.07, -1, -1], max: [1, 1, 1]}
turbulence:
  enabled: true
