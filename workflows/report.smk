# Figures and the report: report/index.html (self-contained) and its twin report/index.md.

FIG2_D = fmt(config["figures"]["fig2_diameter"])
REPORT_TEMPLATES = os.path.join(REPO, "report", "templates")


def initial_figures():
    out = []
    if T1:
        out += [f"results/figures/initial/{p}_seed{T1['sweep']['seed']}.png" for p in T1_POPS]
    if SC:
        for p in SC_POPS:
            if scaling_family(p)[1] <= config["figures"]["initial_state_max_n"]:
                out.append(f"results/figures/initial/{p}_seed{SC['seeds'][0]}.png")
    return out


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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/figures.py sweep --sweep {input.sweep} --summary {input.summary} "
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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/figures.py ratios --summary {input.summary} "
        "--out {output.ratios} --out-normalised {output.normalised} 2> {log}"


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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/figures.py fig2 --geometry {input.geometry} --paper {input.paper} --diameter {FIG2_D} "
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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/figures.py scaling --scaling {input.scaling} --out {output} 2> {log}"


def generation_reports():
    """`hdmd generate --report` of every state the Table 1 runs start from."""
    if not T1:
        return []
    seeds = sorted({T1["sweep"]["seed"], *T1_REPEAT_SEEDS})
    return [f"results/states/{p}/seed{s}.json" for p in T1_POPS for s in seeds]


def report_inputs(wildcards):
    inp = {
        "machine": "results/machine.json",
        "generation": generation_reports(),
        "fig2": "results/figures/fig2.png",
        "geometry": f"results/geometry/d{FIG2_D}-symmetric.json",
        "initial": initial_figures(),
        "script": f"{SCRIPTS}/render_report.py",
        "templates": [
            os.path.join(REPORT_TEMPLATES, "report.html.j2"),
            os.path.join(REPORT_TEMPLATES, "report.md.j2"),
        ],
    }
    if T1:
        inp.update(
            summary="results/summary.csv",
            table1="results/table1.csv",
            sweep="results/sweep.csv",
            build="results/build.json",
            paper=PAPER_TABLE,
            fig_sweep="results/figures/sweep.png",
            fig_ratios="results/figures/ratios.png",
            fig_normalised="results/figures/normalised.png",
        )
    if SC:
        inp.update(
            scaling="results/scaling.csv",
            build_scaling="results/build_scaling.json",
            fig_scaling="results/figures/scaling.png",
        )
    return inp


def _opt(name, value):
    return f"--{name} {value}" if value else ""


rule render_report:
    input:
        unpack(report_inputs),
    output:
        html="report/index.html",
        md="report/index.md",
        figures=directory("report/figures"),
    params:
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
                input.get("fig_scaling"),
            ]
            if f
        ),
        replication=PAPER_REPLICATION,
        notes=os.path.join(REPO, "report", "notes.md"),
        config_name=config["name"],
    log:
        "results/logs/render_report.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/render_report.py --templates {REPORT_TEMPLATES} "
        "--machine {input.machine} --geometry {input.geometry} {params.args} "
        "--replication {params.replication} --notes {params.notes} "
        "--config-name '{params.config_name}' --repo {REPO} "
        "--figures {params.figs} --initial {input.initial} --generation {input.generation} "
        "--out-html {output.html} --out-md {output.md} --out-figures {output.figures} 2> {log}"
