# The same pipeline as table1.yaml on reduced work: a few minutes, for CI and
# tests/test_workflow.py.  Numbers from it are smoke, not measurements.
name: quick

warmup_factor: 1

table1:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  multiplicity: [dedup, recheck]
  primary_multiplicity: dedup
  sweep:
    seed: 1
    repeats: 1
    scales: [0.5, 1, 2]
    cell_factors: [1, 2]
    collisions:
      generalized: 200000
      standard: 20000
    max_wall_seconds: 1
  repeats:
    seeds: [1, 2]         # seed 1 is also the sweep's state: one state fewer to make
    target_seconds: 0.3
    min_collisions: 20000
    max_collisions: 2000000
    max_wall_seconds: 5
