# The same pipeline as table1.yaml on reduced work: a few minutes, for CI and
# tests/test_workflow.py.  Its numbers are a smoke test, not measurements.
name: quick
smoke: true               # the report opens with a banner: a smoke test, not measurements

warmup_factor: 0.2        # shorter than the paper's > N: smoke only

table1:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  multiplicity: [dedup, recheck]
  primary_multiplicity: dedup
  unswept_variants: [generalized-auto, hgrid]
  scenes:                 # one scene beyond Table 1, tiny (issue 12)
    powerlaw:
      description: "power law p(D) ~ D^-3, 1:100, 1,000 disks (smoke)"
      population_text: |
        box = 70
        [powerlaw]
        count = 1000
        dmin = 0.55
        dmax = 30
        exponent = -3
      collisions: {generalized: 20000, standard: 2000}
  scene_settings:
    scales: [0.5, 1]
    cell_factors: [1]
    sweep_repeats: 1
    seeds: [1, 2]
    target_seconds: 0.3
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
