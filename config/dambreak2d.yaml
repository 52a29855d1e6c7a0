# Dam break, 2D (x–z), against Martin & Moyce 1952 (n² = 2): a water column a = 0.146 m wide and
# 2a high at the back wall of a tank 5a long, 40 particles across a. Water-like viscosity
# μ = 1e-3 Pa·s plus XSPH ε = 0.02 (damps particle noise at this resolution, leaves the front).
dim: 2
fluid:
  spacing: 0.00365
  rest_density: 1000
  viscosity: 0.001
  xsph: 0.02
solver:
  method: pcisph
  eta: 0.001
  min_iterations: 3
  max_iterations: 100
time:
  dt: 0.0005
  cfl: 0.4
  duration: 0.4
gravity: [0, 0, -9.81]
tank:
  min: [0, 0]
  max: [0.73, 0.438]
fluid_blocks:
  - min: [0, 0]
    max: [0.146, 0.292]
