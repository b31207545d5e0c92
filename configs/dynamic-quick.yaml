# "Table 2" on reduced work (well under a minute on 2 cores): the smoke test of
# workflows/dynamic.smk in tests/test_workflow.py.  Its numbers are not measurements.
name: dynamic-quick
smoke: true               # the report opens with a banner: a smoke test, not measurements

dynamic:
  population: mono
  seeds: [1, 2]
  variants: [generalized-dedup, standard]
  growth:
    mode: dynamic
    checkpoint_every: 5000
    rate: 0.05                # fast: the cap comes first (area fraction ~0.16 -> ~0.2)
    collisions: 12000
    observe_every: 2000
  coagulation:
    mode: dynamic
    checkpoint_every: 300     # cut and resumed by a signal only; this many collisions apart otherwise
    until_disks: 9000         # 1000 merges
    collisions: 100000
    observe_every: 200
  validation:                 # a tiny version (seconds): the rules, tables and figure run; the
    jamming:                  # numbers are not the validation (configs/dynamic.yaml's are)
      n: [200]
      seeds: [1, 2]
      until_pressure: 200
    crystal:
      n: 100
      slow_rate: 0.01
      until_pressure: 100
    coagulation:
      n0: 2000
      until_disks: 500
      points: 5
