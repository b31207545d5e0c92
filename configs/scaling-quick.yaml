# The N-scaling study on reduced work (seconds on 2 cores): both families, both methods, two
# small N, one seed.  With configs/quick.yaml and configs/dynamic-quick.yaml it is the smoke
# test of the merged report (tests/test_workflow.py, README "The committed report").  Its
# numbers are not measurements.  No warmup_factor here: merged after quick.yaml, that file's
# applies (two files that set it differently are refused).
name: scaling-quick
smoke: true               # the report opens with a banner: a smoke test, not measurements

figures:
  initial_state_max_n: 1000   # draw only the smallest systems

scaling:
  families:
    - {name: mono, like: mono, scale: 1, cell_factor: 1}
    - {name: lognormal, like: lognormal, scale: 0.5, cell_factor: 1}
  n: [1000, 4000]
  variants:
    generalized-dedup: {}
    standard: {}
  seeds: [1]
  collisions:
    per_disk: 2
    min: 20000
  max_wall_seconds: 10
