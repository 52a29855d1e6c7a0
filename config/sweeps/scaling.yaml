# The scaling study alone (`fluid_bench sweep config/sweeps/scaling.yaml --out DIR`, about 5
# minutes on 2 cores): median ms per step of the 3D dam break from 10k to 1M fluid particles, 1
# and 2 threads, log-log with the fitted exponent. Fewer timed steps than config/sweeps/full.yaml.
scaling:
  case: dambreak3d
  particles: [10000, 31623, 100000, 316228, 1000000]
  steps: 5
  warmup_steps: 2
  threads: [1, 2]
