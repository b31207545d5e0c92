# results/table1.csv, sweep.csv, summary.csv (and scaling.csv) from the run summaries.


rule aggregate_table1:
    input:
        sweep=all_sweep_runs() if T1 else [],
        repeats=all_repeat_runs() if T1 else [],
        optima=all_optima() if T1 else [],
        paper=PAPER_TABLE,
        script=f"{SCRIPTS}/aggregate.py",
    output:
        table1=report(
            "results/table1.csv",
            caption="../report/captions/table1_csv.rst",
            category="Tables",
        ),
        sweep="results/sweep.csv",
        summary=report(
            "results/summary.csv",
            caption="../report/captions/summary_csv.rst",
            category="Tables",
        ),
        build="results/build.json",
    log:
        "results/logs/aggregate_table1.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
        primary=T1["primary_multiplicity"] if T1 else "dedup",
    shell:
        "{params.py} {input.script} table1 --paper {input.paper} "
        "--primary {params.primary} "
        "--out-table1 {output.table1} --out-sweep {output.sweep} "
        "--out-summary {output.summary} --out-build {output.build} "
        "--sweep {input.sweep} --repeats {input.repeats} --optima {input.optima} 2> {log}"


rule aggregate_scaling:
    input:
        runs=[f"results/scaling/{p}/{v}/seed{s}.json" for p, v, s in SC_RUNS],
        script=f"{SCRIPTS}/aggregate.py",
    output:
        scaling=report(
            "results/scaling.csv",
            caption="../report/captions/scaling_csv.rst",
            category="Tables",
        ),
        build="results/build_scaling.json",
    log:
        "results/logs/aggregate_scaling.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
    shell:
        "{params.py} {input.script} scaling --out-scaling {output.scaling} "
        "--out-build {output.build} --runs {input.runs} 2> {log}"
