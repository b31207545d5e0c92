# The same pipeline as table1.yaml on reduced work: a few minutes, for CI and
# tests/test_workflow.py.  Its numbers are a smoke test, not measurements.
name: quick

warmup_factor: 0.2        # shorter than the paper's > N: smoke only

table1:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  multiplicity: [dedup, recheck]
  primary_multiplicity: dedup
  sweep:
    seed: 1
    repeats: 1
    scales: [0.5, 1]
    cell_factors: [1, 1.5]
    collisions:
      generalized: 300000
      standard: 100000
    collisions_by_population:
      mono+1x50: {standard: 5000}
      mono+30lin: {standard: 5000}
      mono+200lin: {standard: 5000}
    max_wall_seconds: 1
  repeats:
    seeds: [1, 2]         # seed 1 is also the sweep's state: one state fewer to make
    target_seconds: 0.5
    min_collisions: 5000
    max_collisions: 2000000
    max_wall_seconds: 10
