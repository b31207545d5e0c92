# The default reproduction of Bulut & Camata (2007), Table 1 (`make reproduce`).
# Sized for about 30-45 minutes on a 2-core machine; every key is described in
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
    # The log-normal row is fastest near s = 0.5 (half its disks are large at s = 1),
    # the others near s = 0.75-1; s >= 2 is far slower everywhere but swept all the same.
    scales: [0.3, 0.4, 0.5, 0.6, 0.75, 1, 1.25, 1.5, 2, 3]
    cell_factors: [1, 1.25, 1.5, 2, 3]
    collisions:
      generalized: 3000000
      standard: 2000000
    collisions_by_population:   # the standard method is 50-200x slower with large disks
      mono+1x50: {standard: 30000}
      mono+30lin: {standard: 30000}
      mono+200lin: {standard: 30000}
      lognormal: {standard: 500000}
    max_wall_seconds: 5   # a sweep run's measurement is cut after 5 s (flagged in sweep.csv)
  repeats:
    seeds: [101, 102, 103, 104, 105]
    target_seconds: 20    # collisions per repeat = median rate at the optimum * 20 s
    min_collisions: 20000
    max_collisions: 500000000
