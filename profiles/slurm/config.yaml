# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, in
# requirements.txt):
#
#   .venv/bin/snakemake --profile profiles/slurm --configfile configs/table1.yaml
#
# Put your account and partition below (or pass --default-resources
# slurm_account=... slurm_partition=...).  Every rule declares threads, mem_mb and
# runtime, so each job asks for what it needs.  The timed runs (sweep_run, repeat_run,
# scaling_run) are NOT grouped: a group job asks for the sum of its members' resources
# and runs them at once on one node, so they would share cores and time each other.
# They go out as SLURM job arrays instead (one sbatch per rule and batch, one core per
# run).  For clean timings ask for whole nodes with slurm_extra "--exclusive" under
# set-resources below.
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
show-failed-logs: true
printshellcmds: false
default-resources:
  slurm_account: "CHANGE_ME"     # your SLURM account (or --slurm-no-account)
  slurm_partition: "CHANGE_ME"   # a partition of your cluster
  mem_mb: 1000
  runtime: 30
  cpus_per_task: 1
resources:
  - timing=1000
slurm-array-jobs: "sweep_run,repeat_run,scaling_run"
# untimed short jobs may share a node
groups:
  - generate=generate
group-components:
  - generate=10
set-resources:
  build_engine:
    runtime: 20
    cpus_per_task: 2
  # Long runs checkpoint (README, "Checkpoints"): SLURM sends SIGTERM 120 s before the
  # time limit to every process of the job (no "B:": that would reach the batch shell
  # only), the engine writes its checkpoint and stops, the job fails, and the rerun
  # (retries, or the next snakemake call) resumes from the checkpoint.
  scaling_run:
    slurm_extra: "'--signal=TERM@120'"
  # Uncomment for exclusive nodes while timing:
  # sweep_run:
  #   slurm_extra: "'--exclusive'"
  # repeat_run:
  #   slurm_extra: "'--exclusive'"
