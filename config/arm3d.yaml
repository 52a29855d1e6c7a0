# The default scene's two-link paddle arm (urdf/two_link_arm.urdf), blade included, in a 3D tank:
# 1.0 × 0.4 × 0.6 m with 0.3 m of water, the arm's base above the water at the tank's centre line,
# the shoulder sweeping it through the water at 0.5 Hz from rest. Spacing 0.015 (about 36k fluid
# particles). The robot case of `fluid_bench` in 3D. DFSPH, not the paper's PCISPH: on 2 cores it
# needs 2.1 density iterations a step against PCISPH's 5.3, at half the mean compression, and the
# step is 11% faster (docs/benchmarks.md).
dim: 3
fluid:
  spacing: 0.015
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.02
solver:
  method: dfsph
  eta: 0.002
  min_iterations: 2
  warm_start: 0.5
  max_iterations: 100
time:
  dt: 0.002
  cfl: 0.4
  duration: 1.0
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [1.0, 0.4, 0.6]
fluid_blocks:
  - min: [0, 0, 0]
    max: [1.0, 0.4, 0.3]
bodies:
  - name: arm
    urdf: package://fluid_node/two_link_arm.urdf
    pose: {xyz: [0.5, 0.2, 0.36]}
    kind: kinematic
    joints: {shoulder: 2.1708, elbow: -0.5}
    joint_motion:
      shoulder: {amplitude: 0.6, frequency: 0.5, phase: -1.5708}
turbulence:
  enabled: true
