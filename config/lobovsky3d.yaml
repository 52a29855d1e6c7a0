# Dam break against a wall, Lobovsky et al. 2014, 3D: lobovsky2d's tank and column 0.15 m wide
# (the experiment's width), probes on the far wall's centre line at 3, 30 and 80 mm. The
# benchmark beside the 2D test (docs/benchmarks.md). 30 particles across H.
dim: 3
fluid:
  spacing: 0.01
  rest_density: 1000
  viscosity: 0.001
  xsph: 0.02
solver:
  method: pcisph
  eta: 0.001
  min_iterations: 2
  max_iterations: 100
  warm_start: 0.5
time:
  dt: 0.001
  cfl: 0.4
  duration: 1.2241
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [1.61, 0.15, 0.6]
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.6, 0.15, 0.3]
probes:
  - {name: wall_3mm, position: [1.61, 0.075, 0.003]}
  - {name: wall_30mm, position: [1.61, 0.075, 0.03]}
  - {name: wall_80mm, position: [1.61, 0.075, 0.08]}
