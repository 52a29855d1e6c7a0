# The robot scenes' stability map (about 1.5 min on 2 cores; charts in docs/sweep/robot/):
#   cargo run --release --bin fluid_bench -- sweep config/sweeps/robot_stability.yaml --out sweep-robot
# 1. The largest stable Δt against body thickness, per pressure method: towed_body3d's plate
#    (urdf/plate.urdf, 0.01 m thick), its y = 0 section in 2D, towed at 1 m/s; the spacing sets
#    the thickness in r0 (0.5 to 3). A cell is stable when it runs 0.5 s with no guard trip, mean
#    compression within η and no fluid particle through the plate.
# 2. Each method's pressure iterations per step against Δt on the embedded default scene (2 s).
threads: 2
stability:
  - name: towed_plate2d
    case: towed_body3d
    duration: 0.5
    thickness: 0.01
    dt: [0.0005, 0.001, 0.002, 0.004, 0.008]
    # Spacings 0.02, 0.01, 0.00667, 0.005, 0.00333 m: the plate 0.5, 1, 1.5, 2 and 3 r0 thick.
    particles: [240, 936, 2160, 3840, 8640]
    # Without the case's particle shifting: the map is the pressure methods'.
    set:
      dim: 2
      fluid.shifting: 0
      bodies.0.pose.xyz: [0.1, 0, 0.12]
      bodies.0.velocity: [1.0, 0, 0]
    variants:
      - {name: WCSPH, method: wcsph}
      - {name: PCISPH, method: pcisph}
      - {name: DFSPH, method: dfsph}
  - name: default_scene
    case: default
    duration: 2.0
    dt: [0.0005, 0.001, 0.002, 0.004]
    # PCISPH from half its last pressure (from the scene's hydrostatic start it trips at 22 s).
    variants:
      - name: PCISPH
        method: pcisph
        set: {solver.hydrostatic_start: false, solver.warm_start: 0.5}
      - {name: DFSPH, method: dfsph}
