# The soak scaled down 100 x (docs/SOAK.md): 10^7 collisions over the five Table 1
# rows, a checkpoint and the checks every 2 x 10^5 collisions of each run.
#   .venv/bin/snakemake soak --cores 2 --configfile configs/soak-small.yaml
name: soak-small

soak:
  populations: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  seed: 1
  method: generalized
  scale: 1
  collisions: 10000000
  checkpoint_every: 200000
