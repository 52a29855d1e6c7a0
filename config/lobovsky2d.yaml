# Dam break against a wall, Lobovsky et al. 2014 (../shared/reference README section 1b; the data
# copy is src/analysis/dambreak_lobovsky_2014_wall_pressure.csv), 2D (x–z): a column 0.6 m long
# and H = 0.3 m high at one end of a tank 1.61 m long and 0.6 m high, released at t = 0; probes
# on the far wall at 3, 30 and 80 mm above the floor (the paper's sensors 1, 3 and 4). Runs to
# T = t·√(g/H) = 7, past the plateau (T 3.5–5.5). 60 particles across H. DFSPH: PCISPH trips
# the guard at the impact from 85 particles across H, DFSPH runs and is 28% faster at 60.
dim: 2
fluid:
  spacing: 0.005
  rest_density: 1000
  viscosity: 0.001
  xsph: 0.02
solver:
  method: dfsph
  eta: 0.001
  min_iterations: 3
  max_iterations: 100
time:
  dt: 0.0005
  cfl: 0.4
  duration: 1.2241
gravity: [0, 0, -9.81]
tank:
  min: [0, 0]
  max: [1.61, 0.6]
fluid_blocks:
  - min: [0, 0]
    max: [0.6, 0.3]
probes:
  - {name: wall_3mm, position: [1.61, 0.003]}
  - {name: wall_30mm, position: [1.61, 0.03]}
  - {name: wall_80mm, position: [1.61, 0.08]}
