# Dam break, 3D: the scene run side by side with SPlisHSPlasH. Tank 1.6 × 0.8 × 1.0 m (x, y, z up),
# fluid 0.6 × 0.4 × 0.8 m in the lowest corner, first particle one spacing from each wall layer;
# spacing 0.02 m → 24,000 fluid particles (fluid_bench --particles 98304: 0.0125 m). Cubic spline,
# h = 2 spacing, fixed Δt = 0.001 s, η = 0.001 mean compression, 2 minimum iterations, XSPH 0.01
# and no other viscosity, as in SPlisHSPlasH's setup. PCISPH starts each step from half the last
# step's pressure (IISPH's initial guess, Ihmsen et al. 2014), as the hydrostatic scenes do,
# where Solenthaler & Pajarola start from p = 0: the same η is met in fewer iterations (98k:
# 7.76 → 4.24 a step, at 0.098% → 0.090% mean compression). `--set solver.warm_start=0` runs
# the published start.
dim: 3
fluid:
  spacing: 0.02
  rest_density: 1000
  viscosity: 0.0
  xsph: 0.01
solver:
  method: pcisph
  eta: 0.001
  min_iterations: 2
  max_iterations: 100
  warm_start: 0.5
time:
  dt: 0.001
  duration: 1.0
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [1.6, 0.8, 1.0]
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.6, 0.4, 0.8]
