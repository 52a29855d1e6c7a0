# Flow past a circular cylinder in 2D: Re = U·D/ν = 100 with U = 1 m/s, D = 0.1 m
# (urdf/cylinder.urdf's y = 0 section), ν = μ/ρ0 = 1e-3 m²/s (fluid.viscosity 0.5 gives
# Re = 200). r0 = D/20. The domain is periodic along the flow and across it: 16 D long, 20 D high,
# so the blockage D/H is 5% (the images across z make it a row of cylinders 20 D apart). A
# drive gives back, as a uniform acceleration, the momentum the cylinder's drag takes and holds
# the mean at U; a damping zone over the first 3 D wipes the wake before it comes round again
# (see src/sim/drive.rs). The cylinder sits 3.5 D behind the zone. With no free surface the
# pressure has no datum: a background pressure of ½ρU² lets the wake's low pressure pull instead
# of opening voids; more destabilises a fluid at rest (2ρU² grew a quiet lattice's density error
# to 10% in 150 steps at Δt 2.5 ms, measured). Δt: CFL 0.2·h/v_max, 1.5 ms (at 2.5 ms the
# impulsive start trips the guard, also without viscosity). speed_of_sound (10 U) is for --method
# wcsph only. fluid_bench reports cd and strouhal over the second half of the run (≥ 10 shedding
# cycles).
dim: 2
fluid:
  spacing: 0.005
  rest_density: 1000
  viscosity: 1.0
solver:
  method: pcisph
  eta: 0.005
  min_iterations: 2
  background_pressure: 500
  speed_of_sound: 10
time:
  dt: 0.0015
  cfl: 0.2
  duration: 16
  max_speed: 10
gravity: [0, 0, 0]
tank:
  min: [0, 0]
  max: [1.6, 2.0]
  periodic: [x, z]
fluid_blocks:
  - min: [0, 0]
    max: [1.6, 2.0]
    velocity: [1, 0]
drive:
  velocity: [1, 0]
  time_constant: 0.5
  damping_zone:
    min: [0, 0]
    max: [0.3, 2.0]
    time_constant: 0.05
bodies:
  - name: cylinder
    urdf: package://fluid_node/cylinder.urdf
    pose: {xyz: [0.65, 0, 1.0]}
    kind: fixed
