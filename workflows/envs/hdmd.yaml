# The rules' software for cluster users without the repository's .venv:
#
#   snakemake --sdm conda --profile profiles/slurm --configfile configs/table1.yaml
#
# (the root Snakefile names this file in its global `conda:` directive; without --sdm conda
# it is ignored and the rules run in the interpreter that runs Snakemake).  The versions are
# those pinned in requirements.txt; keep the two in step.  The suite's own package, hdmdpy,
# is not installed here: the rules put the checkout's workflows/lib on PYTHONPATH
# (workflows/common.smk), so the code the jobs run is the code of the checkout.
name: hdmd
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - numpy=2.4.6
  - pandas=3.1.2
  - scipy=1.17.1
  - matplotlib-base=3.11.2
  - pyyaml=6.0.4
  - jsonschema=4.26.0
  - jinja2=3.1.6
  - markdown=3.11.4
  # the engine's build (build_engine: make -C engine, C11 with libc and libm only)
  - gcc
  - make
