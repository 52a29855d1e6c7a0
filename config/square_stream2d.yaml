# A deformable square in a stream, 2D: the section of urdf/box.urdf (0.1 m, 10 particles across)
# made deformable by shape matching (Müller et al. 2005) and pinned at its centre, so the stream
# loads it without carrying it away, in a 0.5 m/s stream periodic along x, no gravity. Small on
# purpose (about 1,700 fluid particles): `fluid_bench sweep` runs it once per shape-matching α
# (`bodies.0.msm.alpha`) and Δt for the stability map. Δt 0.5 ms: at 2 ms the guard trips by
# t = 0.1 s for α = 0.1, 0.5 and 1 (measured), as for the pinned bar of tests/bodies.rs.
dim: 2
fluid:
  spacing: 0.01
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.05
solver:
  method: pcisph
  eta: 0.002
time:
  dt: 0.0005
  cfl: 0.4
  duration: 0.3
  max_speed: 10
gravity: [0, 0, 0]
tank:
  min: [0, 0]
  max: [0.6, 0.3]
  periodic: [x]
fluid_blocks:
  - min: [0, 0]
    max: [0.6, 0.3]
    velocity: [0.5, 0]
bodies:
  - name: square
    urdf: package://fluid_node/box.urdf
    pose: {xyz: [0.2, 0, 0.15]}
    kind: deformable
    density: 1000
    msm: {alpha: 0.5, damping: 5, pinned: {min: [-0.02, -1, -0.02], max: [0.02, 1, 0.02]}}
