# hdmd: the reproduction workflow of Bulut & Camata (2007), Table 1.
#
#   snakemake --cores 2 --configfile configs/table1.yaml     (what `make reproduce` runs)
#   snakemake --cores 2 --configfile configs/quick.yaml      (a few minutes, for CI)
#   snakemake --configfile configs/scaling.yaml --profile profiles/slurm   (on a cluster)
#   snakemake --cores 2 --configfile configs/tradeoff.yaml   (`make tradeoff`: speed against accuracy)
#   snakemake dynamic --cores 2 --configfile configs/dynamic.yaml   (`make dynamic`: "Table 2")
#   snakemake --cores 2 --configfile configs/table1.yaml configs/scaling.yaml configs/dynamic.yaml
#       (`make report-full`: the committed report, every section in one report/index.*)
#
# The rules live under workflows/, one file per concern; the settings are checked
# against workflows/schemas/config.schema.yaml before anything else happens.

from snakemake.utils import min_version

min_version("9.0")

# No `configfile:` directive: Snakemake would merge it with --configfile, so a
# scaling-only config would inherit Table 1's section.  common.smk loads
# configs/table1.yaml itself when no --configfile is given.


include: "workflows/common.smk"  # validate(config), paths, helpers, targets
include: "workflows/build.smk"  # engine build, machine record, cell geometry
include: "workflows/populations.smk"  # initial states, their pictures
include: "workflows/sweep.smk"  # scaling-factor / cell-factor sweeps, optimum choice
include: "workflows/repeats.smk"  # repeats at the optimum, the N-scaling runs
include: "workflows/aggregate.smk"  # results/*.csv
include: "workflows/report.smk"  # figures, report/index.html and index.md


if TO:

    include: "workflows/tradeoff.smk"  # the speed-against-accuracy study (`make tradeoff`)


if SK:

    include: "workflows/soak.smk"  # the soak: `snakemake soak` (docs/SOAK.md)


if DY:

    include: "workflows/dynamic.smk"  # "Table 2": growth and coagulation rates

    # its bookkeeping rules, local as the ones below (listed only where they exist)
    localrules:
        aggregate_dynamic,
        figure_dynamic,


report: "report/workflow.rst"


# Quick bookkeeping rules run in the Snakemake process itself, also on a cluster
# (no queue wait for a table or a figure); timed runs, builds and the machine
# record are jobs.
localrules:
    all,
    optimum,
    aggregate_table1,
    aggregate_scaling,
    population_file,
    tradeoff_population_file,
    geometry,
    figure_sweep,
    figure_ratios,
    figure_methods,
    figure_fig2,
    figure_scaling,
    render_report,


rule all:
    default_target: True
    input:
        all_targets(),
