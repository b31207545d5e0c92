# Initial states: one per population and seed, made by `hdmd generate`.


rule population_file:
    """A population file for the N-scaling study: a Table 1 row's size distribution
    and area fraction at N disks (format: docs/POPULATIONS.md)."""
    input:
        engine=ENGINE,
    output:
        "results/populations/{scpop}.pop",
    log:
        "results/logs/population_file/{scpop}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        py=PY,
        scripts=SCRIPTS,
        like=lambda w: scaling_family(w.scpop)[0]["like"],
        n=lambda w: scaling_family(w.scpop)[1],
    shell:
        "{params.py} {params.scripts}/population_file.py --engine {input.engine} --like {params.like} "
        "--n {params.n} --name {wildcards.scpop} --out {output} 2> {log}"


rule tradeoff_population_file:
    """A trade-off scene's population-file text (config tradeoff.scenes.*.population_text)."""
    output:
        "results/populations/{topop}.pop",
    log:
        "results/logs/population_file/{topop}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=200,
        runtime=5,
    params:
        py=PY,
        text=lambda w: TO_TEXT_POPS[w.topop],
    shell:
        # a job like the others (PY: the venv's or, with --sdm conda, the environment's)
        "{params.py} -c 'import sys; from hdmdpy.common import atomic_write_text; "
        "atomic_write_text(sys.argv[1], sys.argv[2])' {output} {params.text:q} 2> {log}"


rule generate:
    """`hdmd generate`: sizes, placement (compression for the dense row 4), velocities."""
    input:
        unpack(population_inputs),
    output:
        state="results/states/{population}/seed{seed}.xyz",
        report="results/states/{population}/seed{seed}.json",
    log:
        "results/logs/generate/{population}_seed{seed}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=generate_mem_mb,
        runtime=60,
    params:
        py=PY,
        scripts=SCRIPTS,
        population=population_arg,
    shell:
        "{params.py} {params.scripts}/timed.py --label 'generate {wildcards.population} seed {wildcards.seed}' "
        "--log {log} -- {input.engine} generate --population {params.population} "
        "--seed {wildcards.seed} --out {output.state} --report {output.report} --progress 30"


rule initial_state_figure:
    """The starting configuration, disks to scale, coloured by diameter."""
    input:
        state="results/states/{population}/seed{seed}.xyz",
        script=f"{SCRIPTS}/figures.py",
    output:
        report(
            "results/figures/initial/{population}_seed{seed}.png",
            caption="../report/captions/initial.rst",
            category="Initial states",
            labels={"population": "{population}", "seed": "{seed}"},
        ),
    log:
        "results/logs/figures/initial_{population}_seed{seed}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        py=PY,
    shell:
        "{params.py} {input.script} initial --state {input.state} --out {output} 2> {log}"
