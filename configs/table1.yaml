# The default reproduction of Bulut & Camata (2007), Table 1 (`make reproduce`).
# Sized for about 45 minutes on a 2-core machine; every key is described in
# workflows/schemas/config.schema.yaml.
name: table1

warmup_factor: 1          # warm up N+1 collisions before measuring (paper: > N)

table1:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  multiplicity: [dedup, recheck]
  primary_multiplicity: dedup
  sweep:
    seed: 1
    repeats: 3            # the optimum is the best median of 3 runs per point
    scales: [0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3]
    cell_factors: [1, 1.25, 1.5, 2, 3]
    collisions:
      generalized: 2000000
      standard: 200000
    max_wall_seconds: 4   # a sweep point's measurement is cut after 4 s
  repeats:
    seeds: [101, 102, 103, 104, 105]
    target_seconds: 10    # collisions per repeat = median rate at the optimum * 10 s
    min_collisions: 100000
    max_collisions: 200000000
