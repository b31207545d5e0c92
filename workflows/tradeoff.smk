# The speed-against-accuracy study (docs/TRADEOFF.md): the config's `tradeoff` section.
#
#   make tradeoff      (snakemake --cores 2 --configfile configs/tradeoff.yaml)
#
# Per scene (a Table 1 population or population-file text: one start state from the
# `generate` rule that every setting shares) and setting (one combination of engine knobs):
#
#   tradeoff_long        the long run (after a warm-up): drift, overlaps sampled during the
#                        run, pressure
#   tradeoff_speed       speed runs (after a warm-up, --observe none), best of `speed.repeats`
#   tradeoff_sequence    the sequence run from the start state itself: the event log over
#                        the comparison window
#   tradeoff_compare     the event log against the reference setting's (long double)
#   tradeoff_allpairs    the reference itself against `allpairs` in long double
#
# A scene may override the study's grid, variations, warm-up, speed repeats and collision
# counts (a large scene: a few settings, short runs; sequence or allpairs 0 = not run).
#   tradeoff_observe     the cost of each observable (--observe), on one scene
#   tradeoff_aggregate   results/tradeoff/{tradeoff,observe_cost,scenes}.csv
#   tradeoff_report      report/tradeoff.md, report/tradeoff.html, report/tradeoff/*.png
#
# Every run goes through run_engine.py (the workflow's one run wrapper) with
# --measure-accuracy (the errors are what the study measures) and --allow-failure (a
# setting the engine refuses is a result); the three engines come from build_engine.


# bookkeeping in the Snakemake process itself, also on a cluster
localrules:
    tradeoff_compare,
    tradeoff_aggregate,
    tradeoff_report,


wildcard_constraints:
    scene=_alternatives(TO_SCENES),
    setting=_alternatives(TO_SETTINGS),
    obs=_alternatives(TO_OBSERVABLES),


rule tradeoff_long:
    """The long run, after each setting's own warm-up from the start state: energy and
    momentum drift, overlaps sampled during the run and at its end, pressure."""
    input:
        engine=lambda w: to_engine(w.setting),
        state=lambda w: scene_state(w.scene),
    output:
        summary=f"{TOD}/runs/{{scene}}/{{setting}}/long.json",
    log:
        f"{TOD}/logs/long/{{scene}}_{{setting}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=30,
    params:
        variant=lambda w: to_variant_args(w.setting),
        knobs=lambda w: to_knob_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "long"),
        every=lambda w: max(
            1, to_collisions(w.scene, "long") // TO["collisions"]["overlap_samples"]
        ),
        setting=lambda w: to_setting_json(w.setting),
        prefix=f"{TOD}/runs/{{scene}}/{{setting}}/long",
        warmup=lambda w: to_warmup(w.scene),
    shell:
        _run("long")
        + " {params.variant} --collisions {params.collisions} --warmup-factor {params.warmup} "
        "--setting {params.setting} -- {params.knobs} --quiet --observe pressure,overlap "
        "--observe-out {params.prefix} --observe-every {params.every}"


rule tradeoff_speed:
    """A speed run: the same warm-up, then --observe none; the study keeps the best of
    `speed.repeats` (CPU time, so other load on the machine dilutes it as little as can be)."""
    input:
        engine=lambda w: to_engine(w.setting),
        state=lambda w: scene_state(w.scene),
    output:
        summary=f"{TOD}/runs/{{scene}}/{{setting}}/speed_r{{rep}}.json",
    log:
        f"{TOD}/logs/speed/{{scene}}_{{setting}}_r{{rep}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=30,
        timing=1,
    params:
        variant=lambda w: to_variant_args(w.setting),
        knobs=lambda w: to_knob_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "speed"),
        setting=lambda w: to_setting_json(w.setting),
        warmup=lambda w: to_warmup(w.scene),
    shell:
        _run("speed")
        + " {params.variant} --collisions {params.collisions} --warmup-factor {params.warmup} "
        "--rep {wildcards.rep} --setting {params.setting} -- {params.knobs} --quiet"


rule tradeoff_sequence:
    """The sequence run from the start state itself: the event log over the comparison
    window."""
    input:
        engine=lambda w: to_engine(w.setting),
        state=lambda w: scene_state(w.scene),
    output:
        summary=f"{TOD}/runs/{{scene}}/{{setting}}/sequence.json",
        log=temp(f"{TOD}/runs/{{scene}}/{{setting}}/sequence.csv"),
    log:
        f"{TOD}/logs/sequence/{{scene}}_{{setting}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=30,
    params:
        variant=lambda w: to_variant_args(w.setting),
        knobs=lambda w: to_knob_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "sequence"),
        setting=lambda w: to_setting_json(w.setting),
    shell:
        _run("sequence") + " {params.variant} --collisions {params.collisions} --warmup-factor 0 "
        "--setting {params.setting} --needs {output.log} -- {params.knobs} --quiet "
        "--event-log {output.log}"


rule tradeoff_compare:
    input:
        ref=f"{TOD}/runs/{{scene}}/{TO_REFERENCE}/sequence.csv",
        ref_summary=f"{TOD}/runs/{{scene}}/{TO_REFERENCE}/sequence.json",
        test=f"{TOD}/runs/{{scene}}/{{setting}}/sequence.csv",
        test_summary=f"{TOD}/runs/{{scene}}/{{setting}}/sequence.json",
    output:
        f"{TOD}/runs/{{scene}}/{{setting}}/compare.json",
    log:
        f"{TOD}/logs/compare/{{scene}}_{{setting}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        tol=TO["compare"]["match_tol_tau"],
        window=TO["compare"]["divergence_window"],
    shell:
        to_compare(
            "{input.ref}",
            "{input.ref_summary}",
            "{input.test}",
            "{input.test_summary}",
            "{output}",
        )
        + " 2> {log}"


rule tradeoff_allpairs:
    """The reference (generalized, long double) against `allpairs` in long double on the
    same state: the event logs must be identical (same bits by construction, sim.h)."""
    input:
        engine=engine_for("longdouble"),
        state=lambda w: scene_state(w.scene),
        ref=f"{TOD}/runs/{{scene}}/{TO_REFERENCE}/sequence.csv",
        ref_summary=f"{TOD}/runs/{{scene}}/{TO_REFERENCE}/sequence.json",
    output:
        summary=f"{TOD}/runs/{{scene}}/allpairs/sequence.json",
        compare=f"{TOD}/runs/{{scene}}/allpairs/compare.json",
        log=temp(f"{TOD}/runs/{{scene}}/allpairs/sequence.csv"),
    log:
        f"{TOD}/logs/allpairs/{{scene}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=60,
    params:
        collisions=lambda w: to_collisions(w.scene, "allpairs"),
        setting=shlex.quote(
            json.dumps({"name": "allpairs", "precision": "longdouble", "method": "allpairs"})
        ),
        tol=TO["compare"]["match_tol_tau"],
        window=TO["compare"]["divergence_window"],
    shell:
        _run("allpairs")
        + " --variant allpairs --collisions {params.collisions} --warmup-factor 0 "
        "--setting {params.setting} --needs {output.log} -- --root stable --quiet "
        "--event-log {output.log} && "
        + to_compare(
            "{input.ref}",
            "{input.ref_summary}",
            "{output.log}",
            "{output.summary}",
            "{output.compare}",
            "--reference-is-test",
        )
        + " 2>> {log}"


rule tradeoff_observe:
    """One run with one observable on the baseline setting, its files deleted afterwards."""
    input:
        engine=ENGINE,
        state=scene_state(TO_OBS_SCENE),
    output:
        summary=f"{TOD}/observe/{{obs}}_r{{rep}}.json",
    log:
        f"{TOD}/logs/observe/{{obs}}_r{{rep}}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
        timing=1,
    params:
        py=PY,
        scripts=SCRIPTS,
        obs_scene=TO_OBS_SCENE,
        args=to_observe_args,
        every=to_observe_every,
        variant=to_variant_args(TO_BASELINE),
        knobs=to_knob_args(TO_BASELINE),
        collisions=TO["observe_cost"]["collisions"],
        prefix=f"{TOD}/observe/{{obs}}_r{{rep}}_files",
        warmup=TO["warmup_factor"],
    shell:
        "{params.py} {params.scripts}/run_engine.py --phase observe --measure-accuracy --allow-failure "
        "--population {params.obs_scene} --state {input.state} --engine {input.engine} "
        "--summary {output.summary} --log {log} {params.variant} "
        "--collisions {params.collisions} --warmup-factor {params.warmup} "
        '--setting \'{{"name": "{wildcards.obs}"}}\' --remove-prefix {params.prefix} '
        "--observe-every-factor {params.every} -- {params.knobs} --quiet {params.args} "
        "--observe-out {params.prefix}"


rule tradeoff_aggregate:
    input:
        unpack(to_aggregate_inputs),
    output:
        table=f"{TOD}/tradeoff.csv",
        observe=f"{TOD}/observe_cost.csv",
        scenes=f"{TOD}/scenes.csv",
    log:
        f"{TOD}/logs/aggregate.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        py=PY,
        scripts=SCRIPTS,
        root=lambda w: TOD,
        scenes=" ".join(TO_SCENES),
        settings=" ".join(TO_SETTINGS),
        baseline=TO_BASELINE,
        reference=TO_REFERENCE,
        obs=" ".join(TO_OBSERVABLES),
        repeats=TO["observe_cost"]["repeats"],
        speed_repeats=TO["speed"]["repeats"],
        plan=to_plan(),
        obs_scene=TO_OBS_SCENE,
    shell:
        "{params.py} {params.scripts}/tradeoff_aggregate.py --root {params.root} --scenes {params.scenes} "
        "--states {input.start} --settings {params.settings} --baseline {params.baseline} "
        "--reference {params.reference} --observables {params.obs} --repeats {params.repeats} "
        "--speed-repeats {params.speed_repeats} --plan {params.plan} --observe-scene {params.obs_scene} "
        "--out {output.table} --out-observe {output.observe} --out-scenes {output.scenes} 2> {log}"


rule tradeoff_report:
    """report/tradeoff.md and .html from report/templates/tradeoff.*.j2 (render_report.py)."""
    input:
        table=f"{TOD}/tradeoff.csv",
        observe=f"{TOD}/observe_cost.csv",
        scenes=f"{TOD}/scenes.csv",
        templates=[
            os.path.join(REPORT_TEMPLATES, "tradeoff.html.j2"),
            os.path.join(REPORT_TEMPLATES, "tradeoff.md.j2"),
        ],
    output:
        md="report/tradeoff.md",
        html="report/tradeoff.html",
        fig="report/tradeoff/tradeoff.png",
        fig_obs="report/tradeoff/observe_cost.png",
    log:
        f"{TOD}/logs/report.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        py=PY,
        scripts=SCRIPTS,
        templates=lambda w: REPORT_TEMPLATES,
        repo=lambda w: REPO,
        baseline=TO_BASELINE,
        reference=TO_REFERENCE,
        name=CONFIG_NAME,  # every merged file's name, as the main report's (common.smk)
        config=lambda w: " ".join(map(str, workflow.overwrite_configfiles)) or DEFAULT_CONFIG,
    shell:
        "{params.py} {params.scripts}/render_report.py tradeoff --templates {params.templates} "
        "--table {input.table} --observe {input.observe} --scenes {input.scenes} "
        "--baseline {params.baseline} --reference {params.reference} --config-name '{params.name}' "
        "--config-file '{params.config}' --repo {params.repo} --out-md {output.md} "
        "--out-html {output.html} --out-fig {output.fig} --out-fig-observe {output.fig_obs} "
        "2> {log}"
