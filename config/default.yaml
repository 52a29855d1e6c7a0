# The default scene of `cargo run --release` (built into the binary; this file is the same one,
# for reading and editing): the two-link paddle arm of urdf/two_link_arm.urdf sweeping a 2D tank
# (x–z plane, z up). Its base hangs above the water; the shoulder swings the arm through it at
# 0.5 Hz from rest, the elbow bent back. The base link is pose-driven through /fluid_node/base/pose (it
# stays where it is while no pose arrives) and the joints through /joint_states (the scripted
# motion below while none arrive).
#
# The end blade (urdf/meshes/paddle_blade.stl) is thinner than the spacing: its y = 0 cross-section
# is a strip 0.01 m thick, sampled as a single layer at about r0/2 (docs/method.md, "Thin bodies").
dim: 2
fluid:
  spacing: 0.008
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.02
# DFSPH, not the paper's PCISPH: with it this scene runs 60 s without a guard trip, where PCISPH
# trips at t = 35.5 s (from half its last pressure) or 22.3 s (from the hydrostatic column). Its
# density solve starts from the hydrostatic column alone: 3.4 iterations a step and 1.24 times
# as fast as from 0.6 of its last pressure with 0.4 of the column (docs/benchmarks.md).
solver:
  method: dfsph
  eta: 0.002
  min_iterations: 2
  hydrostatic_start: true
  max_iterations: 100
time:
  dt: 0.002
  cfl: 0.4
  duration: 6.0
gravity: [0, 0, -9.81]
depth_2d: 0.08
tank:
  min: [0, 0]
  max: [1.0, 0.6]
fluid_blocks:
  - min: [0, 0]
    max: [1.0, 0.3]
bodies:
  - name: arm
    urdf: package://fluid_node/two_link_arm.urdf
    pose: {xyz: [0.5, 0, 0.36]}
    kind: kinematic
    # shoulder = 2.1708 + 0.6 sin(πt − π/2): starts hanging down (π/2) at rest, so the water
    # is not struck impulsively at t = 0.
    joints: {shoulder: 2.1708, elbow: -0.5}
    joint_motion:
      shoulder: {amplitude: 0.6, frequency: 0.5, phase: -1.5708}
# Solid-induced turbulence (paper Sec. IV) behind the arm, with the defaults of docs/scenes.md.
turbulence:
  enabled: true
# Pressure probes (~/probes/<name>/pressure, sensor_msgs/FluidPressure, absolute): one on the
# tank floor under the arm's base, one on the forearm's lower face (link frame), moving with it.
probes:
  - {name: floor, position: [0.5, 0.0]}
  - {name: forearm, body: arm, link: forearm, position: [0.075, 0, -0.015]}
