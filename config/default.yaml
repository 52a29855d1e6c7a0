# The default scene of `cargo run --release`: a small 3D dam break (3,000 particles) that runs in
# seconds on two cores. A later release replaces it with the two-link paddle arm sweeping a tank.
dim: 3
fluid:
  spacing: 0.04
  rest_density: 1000
  viscosity: 0.001
  xsph: 0.01
solver:
  method: pcisph
  eta: 0.001
  min_iterations: 2
  max_iterations: 100
time:
  dt: 0.002
  cfl: 0.4
  duration: 2.0
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [1.6, 0.8, 1.0]
  forces: true
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.6, 0.4, 0.8]
