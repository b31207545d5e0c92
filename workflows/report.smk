# Figures and the report: report/index.html (self-contained) and its twin report/index.md.


rule figure_sweep:
    input:
        sweep="results/sweep.csv",
        summary="results/summary.csv",
        script=f"{SCRIPTS}/figures.py",
    output:
        report(
            "results/figures/sweep.png",
            caption="../report/captions/sweep.rst",
            category="Sweep",
        ),
    log:
        "results/logs/figures/sweep.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
    shell:
        "{params.py} {input.script} sweep --sweep {input.sweep} --summary {input.summary} "
        "--out {output} 2> {log}"


rule figure_ratios:
    input:
        summary="results/summary.csv",
        script=f"{SCRIPTS}/figures.py",
    output:
        ratios=report(
            "results/figures/ratios.png",
            caption="../report/captions/ratios.rst",
            category="Table 1",
        ),
        normalised=report(
            "results/figures/normalised.png",
            caption="../report/captions/normalised.rst",
            category="Table 1",
        ),
    log:
        "results/logs/figures/ratios.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
    shell:
        "{params.py} {input.script} ratios --summary {input.summary} "
        "--out {output.ratios} --out-normalised {output.normalised} 2> {log}"


rule figure_methods:
    """Every method on every scene side by side (issue 12)."""
    input:
        summary="results/summary.csv",
        script=f"{SCRIPTS}/figures.py",
    output:
        report(
            "results/figures/methods.png",
            caption="../report/captions/methods.rst",
            category="Table 1",
        ),
    log:
        "results/logs/figures/methods.log",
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
        "{params.py} {input.script} methods --summary {input.summary} --primary {params.primary} "
        "--out {output} 2> {log}"


rule figure_fig2:
    input:
        geometry=f"results/geometry/d{FIG2_D}-symmetric.json",
        paper=f"results/geometry/d{FIG2_D}-sparse.json",
        script=f"{SCRIPTS}/figures.py",
    output:
        report(
            "results/figures/fig2.png",
            caption="../report/captions/fig2.rst",
            category="Geometry",
        ),
    log:
        "results/logs/figures/fig2.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
        fig2_d=FIG2_D,
    shell:
        "{params.py} {input.script} fig2 --geometry {input.geometry} --paper {input.paper} "
        "--diameter {params.fig2_d} "
        "--out {output} 2> {log}"


rule figure_scaling:
    input:
        scaling="results/scaling.csv",
        script=f"{SCRIPTS}/figures.py",
    output:
        report(
            "results/figures/scaling.png",
            caption="../report/captions/scaling.rst",
            category="Scaling",
        ),
    log:
        "results/logs/figures/scaling.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
    shell:
        "{params.py} {input.script} scaling --scaling {input.scaling} --out {output} 2> {log}"


rule render_report:
    input:
        unpack(report_inputs),
    output:
        html="report/index.html",
        md="report/index.md",
        figures=directory("report/figures"),
    log:
        "results/logs/render_report.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        py=PY,
        scripts=SCRIPTS,
        templates=lambda w: REPORT_TEMPLATES,
        repo=lambda w: REPO,
        args=lambda w, input: " ".join(
            a
            for a in [
                _opt("summary", input.get("summary")),
                _opt("table1", input.get("table1")),
                _opt("sweep", input.get("sweep")),
                _opt("build", input.get("build")),
                _opt("paper", input.get("paper")),
                _opt("scaling", input.get("scaling")),
                _opt("build-scaling", input.get("build_scaling")),
                _opt("table2", input.get("table2")),
                _opt("build-dynamic", input.get("build_dynamic")),
                _opt("validation", input.get("validation")),
                "--smoke" if config["smoke"] else "",
            ]
            if a
        ),
        figs=lambda w, input: " ".join(
            f
            for f in [
                input.fig2,
                input.get("fig_sweep"),
                input.get("fig_ratios"),
                input.get("fig_normalised"),
                input.get("fig_methods"),
                input.get("fig_scaling"),
                input.get("fig_dynamic"),
                input.get("fig_validation"),
            ]
            if f
        ),
        replication=PAPER_REPLICATION,
        config_name=CONFIG_NAME,
        primary=T1["primary_multiplicity"] if T1 else "dedup",
    shell:
        "{params.py} {params.scripts}/render_report.py --templates {params.templates} "
        "--machine {input.machine} --geometry {input.geometry} {params.args} "
        "--replication {params.replication} --notes {input.notes} "
        "--config-name '{params.config_name}' --repo {params.repo} --primary {params.primary} "
        "--figures {params.figs} --initial {input.initial} --generation {input.generation} "
        "--out-html {output.html} --out-md {output.md} --out-figures {output.figures} 2> {log}"
