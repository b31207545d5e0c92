# The soak (docs/SOAK.md): 10^9 collisions over the five Table 1 rows, each run
# checkpointed every 10^7 collisions with the overlap and energy checks there.
#   .venv/bin/snakemake soak --cores 2 --configfile configs/soak.yaml
# Scaled down 100 x: configs/soak-small.yaml.
name: soak

soak:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  seed: 1
  method: generalized
  scale: 1
  collisions: 1000000000
  checkpoint_every: 10000000
