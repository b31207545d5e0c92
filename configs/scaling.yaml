# The paper's claim "collision rate figures similar to those of Table 1 ... up to
# N = 2,000,000": Table 1 rows 1 (mono) and 5 (lognormal) grown to N disks at
# their own area fractions, both methods, rate and peak memory against N.
name: scaling

warmup_factor: 1

figures:
  initial_state_max_n: 10000   # draw only the smallest systems

scaling:
  families:
    - {name: mono, like: mono, scale: 1, cell_factor: 1}
    - {name: lognormal, like: lognormal, scale: 0.5, cell_factor: 1}   # Table 1 sweep: best near s = 0.5
  n: [10000, 40000, 160000, 640000, 2000000]
  variants:
    generalized-dedup: {}
    standard: {}
  seeds: [201, 202, 203]
  collisions:
    per_disk: 2        # measured collisions = max(min, 2 N)
    min: 4000000
  max_wall_seconds: 120
