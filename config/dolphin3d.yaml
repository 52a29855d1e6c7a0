# The paper's Fig. 7: a dolphin swims across a pool. urdf/dolphin.urdf: the fish body of
# fish.urdf scaled to 1.2 m (0.32 m tall, 0.22 m wide) with a 0.2 × 0.36 × 0.04 m fluke on the
# revolute joint `tail`, both kinematic. Scripted path: the root moves at 1 m/s along +x, straight
# across the pool, mid-depth, while `tail` oscillates ±0.3 rad at 2 Hz. Pool 3.0 × 0.6 m, water
# 0.48 m deep under gravity, walls on all sides, free surface. Table I (3D): r0 = 0.02 m, h =
# 0.04 m, Δt = 0.002 s (the largest step; CFL 0.4 below it), μ = 0.3 Pa·s. About 100k fluid
# particles (102,156); the two-layer shells give 3,080 solid particles (2,720 body, 360
# fluke), not the paper's 5k (its sampling is not stated). Turbulence and its dissipation on (fluid_bench --dissipation off for
# the paper's comparison, --turbulence off for none). The run lasts 1.2 s: the nose goes from
# x = 1.45 to 2.65 m.
dim: 3
fluid:
  spacing: 0.02
  rest_density: 1000
  viscosity: 0.3
  xsph: 0.01
solver:
  method: pcisph
  eta: 0.005
time:
  dt: 0.002
  cfl: 0.4
  duration: 1.2
  max_speed: 20
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [3.0, 0.6, 0.64]
fluid_blocks:
  - min: [0, 0, 0]
    max: [3.0, 0.6, 0.48]
bodies:
  - name: dolphin
    urdf: package://fluid_node/dolphin.urdf
    pose: {xyz: [0.85, 0.3, 0.24]}
    kind: kinematic
    velocity: [1.0, 0, 0]
    joint_motion:
      tail: {amplitude: 0.3, frequency: 2.0}
turbulence:
  enabled: true
  dissipation: true
