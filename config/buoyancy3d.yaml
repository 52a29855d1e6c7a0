# Archimedes, 3D: a fixed box (urdf/box.urdf, 0.1 m, 20 particles across) fully submerged in a
# tank periodic in x and y. The water settles with damping for 2 s; the fluid's force on the box,
# averaged over the last 0.5 s, is compared with ρ0·g·V (fluid_bench reports buoyancy_error).
dim: 3
fluid:
  spacing: 0.005
  rest_density: 1000
  viscosity: 0.01
solver:
  method: pcisph
  eta: 0.005
  warm_start: 0.5
time:
  dt: 0.0015
  cfl: 0.4
  duration: 2.5
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [0.13, 0.13, 0.18]
  periodic: [x, y]
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.13, 0.13, 0.13]
settle:
  time: 2.0
  damping: 5.0
bodies:
  - name: box
    urdf: package://fluid_node/box.urdf
    pose: {xyz: [0.065, 0.065, 0.065]}
    kind: fixed
