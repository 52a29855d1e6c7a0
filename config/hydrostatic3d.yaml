# Hydrostatic tank, 3D: a column 30 particles deep settles with damping for 2 s, then
# stands still for 1 s while pressures and wall forces are averaged. Validates p = ρ0·g·d and the
# wall forces against the fluid's weight (Adami, Hu & Adams 2012, Sec. 6).
dim: 3
fluid:
  spacing: 0.01
  rest_density: 1000
  viscosity: 0.01
  xsph: 0.0
solver:
  method: pcisph
  eta: 0.001
  min_iterations: 3
  max_iterations: 100
  warm_start: 0.5
time:
  dt: 0.002
  cfl: 0.4
  duration: 3.0
gravity: [0, 0, -9.81]
tank:
  min: [0, 0, 0]
  max: [0.3, 0.06, 0.4]
  periodic: [y]
  forces: true
fluid_blocks:
  - min: [0, 0, 0]
    max: [0.3, 0.06, 0.3]
settle:
  time: 2.0
  damping: 5.0
# A pressure probe on the floor's centre: it reads rho0*g*d (fluid_bench probe_floor_error).
probes:
  - {name: floor, position: [0.15, 0.03, 0.0]}
