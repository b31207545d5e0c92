# Workflow profile for a single machine (what `make reproduce` uses:
# `snakemake --workflow-profile profiles/local`).
cores: 2
rerun-incomplete: true
show-failed-logs: true
printshellcmds: false
# Timed runs (sweep_run, repeat_run, scaling_run) each hold one `timing` slot.
# Two slots let both cores measure at once; `--resources timing=1` measures one run
# at a time (quieter numbers, twice the wall time).
resources:
  - timing=2
default-resources:
  mem_mb: 1000
  runtime: 30
# Snakemake's progress ("N of M steps (x%) done") and one line per finished run with
# its rate, without the per-job rule blocks (drop this to see them).
quiet:
  - rules
