# Initial states: one per population and seed, made by `hdmd generate`.


def population_arg(wildcards):
    """What `hdmd generate --population` gets: a built-in name or a population file."""
    if wildcards.population in SC_POPS or wildcards.population in TO_TEXT_POPS:
        return f"results/populations/{wildcards.population}.pop"
    return wildcards.population


def population_inputs(wildcards):
    inp = {"engine": ENGINE}
    if wildcards.population in SC_POPS or wildcards.population in TO_TEXT_POPS:
        inp["popfile"] = f"results/populations/{wildcards.population}.pop"
    return inp


def generate_mem_mb(wildcards):
    n = scaling_family(wildcards.population)[1] if wildcards.population in SC_POPS else 20000
    return int(200 + n * 2e-3)  # ~2 kB per disk covers the generator and its text output


rule population_file:
    """A population file for the N-scaling study: a Table 1 row's size distribution
    and area fraction at N disks (format: docs/POPULATIONS.md)."""
    input:
        engine=ENGINE,
    output:
        "results/populations/{scpop}.pop",
    params:
        like=lambda w: scaling_family(w.scpop)[0]["like"],
        n=lambda w: scaling_family(w.scpop)[1],
    log:
        "results/logs/population_file/{scpop}.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/population_file.py --engine {input.engine} --like {params.like} "
        "--n {params.n} --name {wildcards.scpop} --out {output} 2> {log}"


rule tradeoff_population_file:
    """A trade-off scene's population-file text (config tradeoff.scenes.*.population_text)."""
    output:
        "results/populations/{topop}.pop",
    params:
        text=lambda w: TO_TEXT_POPS[w.topop],
    threads: 1
    resources:
        mem_mb=200,
        runtime=5,
    run:
        from hdmdpy.common import atomic_write_text

        atomic_write_text(output[0], params.text)


rule generate:
    """`hdmd generate`: sizes, placement (compression for the dense row 4), velocities."""
    input:
        unpack(population_inputs),
    output:
        state="results/states/{population}/seed{seed}.xyz",
        report="results/states/{population}/seed{seed}.json",
    params:
        population=population_arg,
    log:
        "results/logs/generate/{population}_seed{seed}.log",
    threads: 1
    resources:
        mem_mb=generate_mem_mb,
        runtime=60,
    shell:
        "{PY} {SCRIPTS}/timed.py --label 'generate {wildcards.population} seed {wildcards.seed}' "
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
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "{PY} {SCRIPTS}/figures.py initial --state {input.state} --out {output} 2> {log}"
