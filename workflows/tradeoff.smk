# The speed-against-accuracy study (issue 5, docs/TRADEOFF.md).  Its own entry point:
#
#   snakemake -s workflows/tradeoff.smk --cores 2 --configfile configs/tradeoff.yaml
#   snakemake -s workflows/tradeoff.smk --cores 2 --configfile configs/tradeoff-quick.yaml
#
# (not included from the root Snakefile: that one validates its config against a schema
# that rejects any key but its own, so the study's settings could not travel through it.)
#
# Pipeline, per scene (a Table 1 population or population-file text) and setting (one
# combination of engine knobs):
#
#   tradeoff_build       engine/bin/hdmd, hdmd-float, hdmd-longdouble, pinned under results/
#   tradeoff_generate    hdmd generate: the start state every setting shares
#   tradeoff_long        the long run (after a warm-up): drift, overlaps sampled during the
#                        run, pressure
#   tradeoff_speed       speed runs (after a warm-up, --observe none), best of `speed.repeats`
#   tradeoff_sequence    the sequence run from the start state itself: the event log over
#                        the comparison window
#   tradeoff_compare     the event log against the reference setting's (long double)
#   tradeoff_allpairs    the reference itself against `allpairs` in long double
#   tradeoff_observe     the cost of each observable (--observe), on one scene
#   tradeoff_aggregate   results/tradeoff/{tradeoff,observe_cost}.csv
#   tradeoff_report      report/tradeoff.md, report/tradeoff.html, report/tradeoff/*.png
#
# Outputs are relative to the working directory (--directory), so a test can run the
# whole study in a temporary folder.

import itertools
import os
import sys

import yaml
from snakemake.utils import validate

REPO = os.path.abspath(os.path.join(workflow.basedir, ".."))
TO_SCRIPTS = os.path.join(REPO, "workflows", "scripts")
TO_PY = sys.executable
TO_DEFAULT_CONFIG = os.path.join(REPO, "configs", "tradeoff.yaml")

if not workflow.overwrite_configfiles:
    from snakemake.utils import update_config

    with open(TO_DEFAULT_CONFIG) as _f:
        _base = yaml.safe_load(_f) or {}
    update_config(_base, dict(config))
    config.clear()
    config.update(_base)

validate(config, schema=os.path.join(REPO, "workflows", "schemas", "tradeoff.schema.yaml"))

TO = "results/tradeoff"
TO_PRECISIONS = ["double", "float", "longdouble"]
TO_SCENES = dict(config["scenes"])
TO_DEFAULT_KNOBS = dict(precision="double", root="stable", reset_every=0, queue="calendar",
                        multiplicity="dedup", scale=1.0, hosts="dense", crossing_scan="full")


def to_knobs(*parts):
    k = dict(TO_DEFAULT_KNOBS)
    for p in parts:
        k.update(p or {})
    k["scale"] = float(k["scale"])
    k["reset_every"] = int(k["reset_every"])
    return k


def to_slug(k):
    """double-stable-r0, float-textbook-r20000, double-stable-r0-heap4, ...-s0.5, ...-sparse"""
    s = f"{k['precision']}-{k['root']}-r{k['reset_every']}"
    if k["queue"] != "calendar":
        s += f"-{k['queue']}"
    if k["multiplicity"] != "dedup":
        s += f"-{k['multiplicity']}"
    if k["scale"] != 1.0:
        s += f"-s{k['scale']:g}"
    if k["hosts"] != "dense":
        s += f"-{k['hosts']}"
    if k["crossing_scan"] != "full":
        s += f"-{k['crossing_scan']}"
    return s


def _settings():
    out = {}
    g = config["grid"]
    base = to_knobs(config["baseline"])
    ref = to_knobs(config["reference"])
    for p, r, n in itertools.product(g["precision"], g["root"], g["reset_every"]):
        k = to_knobs(base, dict(precision=p, root=r, reset_every=n))
        out.setdefault(to_slug(k), dict(k, kind="grid"))
    for v in config["variations"]:
        k = to_knobs(base, v)
        out.setdefault(to_slug(k), dict(k, kind="variation"))
    out[to_slug(base)] = dict(base, kind="baseline")
    out[to_slug(ref)] = dict(ref, kind="reference")
    return out


TO_SETTINGS = _settings()
TO_BASELINE = to_slug(to_knobs(config["baseline"]))
TO_REFERENCE = to_slug(to_knobs(config["reference"]))
TO_OBS_SCENE = config["observe_cost"]["scene"] or next(iter(TO_SCENES))
if TO_OBS_SCENE not in TO_SCENES:
    raise ValueError(f"Invalid configuration: observe_cost.scene '{TO_OBS_SCENE}' is not one of "
                     f"the scenes ({', '.join(TO_SCENES)})")
TO_OBSERVABLES = ["none", "pressure", "velocity", "gr", "overlap", "frames-xyz", "frames-gsd", "events"]


def to_collisions(scene, key):
    return int(TO_SCENES[scene].get("collisions", {}).get(key, config["collisions"][key]))


def to_engine(precision):
    return f"{TO}/engine/hdmd-{precision}"


def to_run_args(setting):
    k = TO_SETTINGS[setting]
    return (f"--method generalized --scale {k['scale']:g} --multiplicity {k['multiplicity']} "
            f"--root {k['root']} --reset-every {k['reset_every']} --queue {k['queue']} "
            f"--hosts {k['hosts']} --crossing-scan {k['crossing_scan']}")


def to_setting_json(setting):
    """The knobs as a shell-quoted JSON string (for the summaries)."""
    import json
    import shlex

    return shlex.quote(json.dumps(dict(TO_SETTINGS[setting], name=setting)))


wildcard_constraints:
    scene="|".join(map(lambda s: s.replace("+", r"\+"), TO_SCENES)),
    setting="|".join(map(lambda s: s.replace(".", r"\."), TO_SETTINGS)),
    precision="double|float|longdouble",
    obs="|".join(TO_OBSERVABLES),
    rep=r"[0-9]+",


rule tradeoff_all:
    input:
        "report/tradeoff.md",
        "report/tradeoff.html",
    default_target: True


rule tradeoff_build:
    """All three precisions from one source (make all-precisions), pinned for this study."""
    output:
        [to_engine(p) for p in TO_PRECISIONS],
    params:
        engine_dir=os.path.join(REPO, "engine"),
        make_args=config["engine"]["make_args"],
    log:
        f"{TO}/logs/build.log",
    threads: 2
    shell:
        """
        make -C {params.engine_dir} -j{threads} {params.make_args} all-precisions > {log} 2>&1 \
          || {{ echo "engine build failed, see {log}:" >&2; tail -n 30 {log} >&2; exit 1; }}
        for p in hdmd:double hdmd-float:float hdmd-longdouble:longdouble; do
          b=${{p%%:*}}; q=${{p##*:}}
          cp {params.engine_dir}/bin/$b {TO}/engine/hdmd-$q.tmp && mv {TO}/engine/hdmd-$q.tmp {TO}/engine/hdmd-$q
        done
        """


rule tradeoff_population:
    output:
        f"{TO}/scenes/{{scene}}/population.pop",
    run:
        text = TO_SCENES[wildcards.scene].get("population_text")
        if not text:
            raise ValueError(f"scene {wildcards.scene} has no population_text")
        with open(output[0], "w") as f:
            f.write(text)


def to_generate_inputs(wildcards):
    inp = {"engine": to_engine("double")}
    if "population_text" in TO_SCENES[wildcards.scene]:
        inp["popfile"] = f"{TO}/scenes/{wildcards.scene}/population.pop"
    return inp


rule tradeoff_generate:
    input:
        unpack(to_generate_inputs),
    output:
        f"{TO}/scenes/{{scene}}/generated.xyz",
    params:
        population=lambda w, input: input.get("popfile") or TO_SCENES[w.scene]["population"],
        seed=lambda w: TO_SCENES[w.scene]["seed"],
    log:
        f"{TO}/logs/generate_{{scene}}.log",
    shell:
        "{input.engine} generate --population {params.population} --seed {params.seed} "
        "--out {output} --quiet > {log} 2>&1"


rule tradeoff_long:
    """The long run, after each setting's own warm-up from the start state: energy and
    momentum drift, overlaps sampled during the run and at its end, pressure."""
    input:
        engine=lambda w: to_engine(TO_SETTINGS[w.setting]["precision"]),
        state=f"{TO}/scenes/{{scene}}/generated.xyz",
        script=f"{TO_SCRIPTS}/tradeoff_run.py",
    output:
        summary=f"{TO}/runs/{{scene}}/{{setting}}/long.json",
    params:
        args=lambda w: to_run_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "long"),
        every=lambda w: max(1, to_collisions(w.scene, "long") // config["collisions"]["overlap_samples"]),
        setting=lambda w: to_setting_json(w.setting),
        prefix=f"{TO}/runs/{{scene}}/{{setting}}/long",
        warmup=config["collisions"]["warmup_per_disk"],
    log:
        f"{TO}/logs/long/{{scene}}_{{setting}}.log",
    shell:
        "{TO_PY} {input.script} --engine {input.engine} --summary {output.summary} --log {log} "
        "--setting {params.setting} --warmup-per-disk {params.warmup} -- run --state {input.state} "
        "{params.args} --collisions {params.collisions} --observe pressure,overlap "
        "--observe-out {params.prefix} --observe-every {params.every}"


rule tradeoff_speed:
    """A speed run: the same warm-up, then --observe none; the study keeps the best of
    `speed.repeats` (CPU time, so other load on the machine dilutes it as little as can be)."""
    input:
        engine=lambda w: to_engine(TO_SETTINGS[w.setting]["precision"]),
        state=f"{TO}/scenes/{{scene}}/generated.xyz",
        script=f"{TO_SCRIPTS}/tradeoff_run.py",
    output:
        summary=f"{TO}/runs/{{scene}}/{{setting}}/speed_r{{rep}}.json",
    params:
        args=lambda w: to_run_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "speed"),
        setting=lambda w: to_setting_json(w.setting),
        warmup=config["collisions"]["warmup_per_disk"],
    log:
        f"{TO}/logs/speed/{{scene}}_{{setting}}_r{{rep}}.log",
    resources:
        timing=1,
    shell:
        "{TO_PY} {input.script} --engine {input.engine} --summary {output.summary} --log {log} "
        "--setting {params.setting} --warmup-per-disk {params.warmup} -- run --state {input.state} "
        "{params.args} --collisions {params.collisions} --observe none"


rule tradeoff_sequence:
    """The sequence run: the event log over the comparison window."""
    input:
        engine=lambda w: to_engine(TO_SETTINGS[w.setting]["precision"]),
        state=f"{TO}/scenes/{{scene}}/generated.xyz",
        script=f"{TO_SCRIPTS}/tradeoff_run.py",
    output:
        summary=f"{TO}/runs/{{scene}}/{{setting}}/sequence.json",
        log=temp(f"{TO}/runs/{{scene}}/{{setting}}/sequence.csv"),
    params:
        args=lambda w: to_run_args(w.setting),
        collisions=lambda w: to_collisions(w.scene, "sequence"),
        setting=lambda w: to_setting_json(w.setting),
    log:
        f"{TO}/logs/sequence/{{scene}}_{{setting}}.log",
    shell:
        "{TO_PY} {input.script} --engine {input.engine} --summary {output.summary} --log {log} "
        "--setting {params.setting} --needs {output.log} -- run --state {input.state} {params.args} "
        "--collisions {params.collisions} --observe none --event-log {output.log}"


rule tradeoff_compare:
    input:
        ref=f"{TO}/runs/{{scene}}/{TO_REFERENCE}/sequence.csv",
        ref_summary=f"{TO}/runs/{{scene}}/{TO_REFERENCE}/sequence.json",
        test=f"{TO}/runs/{{scene}}/{{setting}}/sequence.csv",
        test_summary=f"{TO}/runs/{{scene}}/{{setting}}/sequence.json",
        script=f"{TO_SCRIPTS}/tradeoff_compare.py",
    output:
        f"{TO}/runs/{{scene}}/{{setting}}/compare.json",
    params:
        tol=config["compare"]["match_tol_tau"],
        window=config["compare"]["divergence_window"],
    log:
        f"{TO}/logs/compare/{{scene}}_{{setting}}.log",
    shell:
        "{TO_PY} {input.script} --ref {input.ref} --ref-summary {input.ref_summary} "
        "--test {input.test} --test-summary {input.test_summary} --tol-tau {params.tol} "
        "--window {params.window} --out {output} 2> {log}"


rule tradeoff_allpairs:
    """The reference (generalized, long double) against `allpairs` in long double on the
    same state: the event logs must be identical (same bits by construction, sim.h)."""
    input:
        engine=to_engine("longdouble"),
        state=f"{TO}/scenes/{{scene}}/generated.xyz",
        ref=f"{TO}/runs/{{scene}}/{TO_REFERENCE}/sequence.csv",
        ref_summary=f"{TO}/runs/{{scene}}/{TO_REFERENCE}/sequence.json",
        run=f"{TO_SCRIPTS}/tradeoff_run.py",
        compare=f"{TO_SCRIPTS}/tradeoff_compare.py",
    output:
        summary=f"{TO}/runs/{{scene}}/allpairs/sequence.json",
        compare=f"{TO}/runs/{{scene}}/allpairs/compare.json",
        log=temp(f"{TO}/runs/{{scene}}/allpairs/sequence.csv"),
    params:
        collisions=lambda w: to_collisions(w.scene, "allpairs"),
        ref=TO_REFERENCE,
        tol=config["compare"]["match_tol_tau"],
        window=config["compare"]["divergence_window"],
    log:
        f"{TO}/logs/allpairs/{{scene}}.log",
    shell:
        "{TO_PY} {input.run} --engine {input.engine} --summary {output.summary} --log {log} "
        "--setting '{{\"name\": \"allpairs\", \"precision\": \"longdouble\", \"method\": \"allpairs\"}}' "
        "--needs {output.log} -- run --state {input.state} --method allpairs --root stable "
        "--collisions {params.collisions} --observe none --event-log {output.log} && "
        "{TO_PY} {input.compare} --ref {input.ref} --ref-summary {input.ref_summary} "
        "--test {output.log} --test-summary {output.summary} --tol-tau {params.tol} "
        "--window {params.window} --reference-is-test --out {output.compare} 2>> {log}"


def to_observe_every(wildcards):
    c = config["observe_cost"]
    return c["frames_every_per_disk"] if wildcards.obs.startswith("frames-") else c["every_per_disk"]


def to_observe_args(wildcards):
    o = wildcards.obs
    if o.startswith("frames-"):
        return f"--observe frames --frames-format {o.split('-', 1)[1]}"
    return f"--observe {o}"


rule tradeoff_observe:
    """One run with one observable on the baseline setting, files deleted afterwards."""
    input:
        engine=to_engine("double"),
        state=f"{TO}/scenes/{TO_OBS_SCENE}/generated.xyz",
        script=f"{TO_SCRIPTS}/tradeoff_run.py",
    output:
        f"{TO}/observe/{{obs}}_r{{rep}}.json",
    params:
        args=to_observe_args,
        every=to_observe_every,
        base=to_run_args(TO_BASELINE) if TO_BASELINE in TO_SETTINGS else "--method generalized",
        collisions=config["observe_cost"]["collisions"],
        prefix=f"{TO}/observe/{{obs}}_r{{rep}}_files",
        warmup=config["collisions"]["warmup_per_disk"],
    log:
        f"{TO}/logs/observe/{{obs}}_r{{rep}}.log",
    resources:
        timing=1,
    shell:
        "{TO_PY} {input.script} --engine {input.engine} --summary {output} --log {log} "
        "--setting '{{\"name\": \"{wildcards.obs}\"}}' --remove-prefix {params.prefix} "
        "--observe-every-per-disk {params.every} --warmup-per-disk {params.warmup} "
        "-- run --state {input.state} {params.base} "
        "--collisions {params.collisions} {params.args} --observe-out {params.prefix}"


def to_aggregate_inputs(wildcards):
    inp = {
        "long": [f"{TO}/runs/{sc}/{st}/long.json" for sc in TO_SCENES for st in TO_SETTINGS],
        "speed": [f"{TO}/runs/{sc}/{st}/speed_r{r}.json" for sc in TO_SCENES for st in TO_SETTINGS
                  for r in range(config["speed"]["repeats"])],
        "compare": [f"{TO}/runs/{sc}/{st}/compare.json" for sc in TO_SCENES for st in TO_SETTINGS],
        "allpairs": [f"{TO}/runs/{sc}/allpairs/compare.json" for sc in TO_SCENES],
        "start": [f"{TO}/scenes/{sc}/generated.xyz" for sc in TO_SCENES],
        "observe": [f"{TO}/observe/{o}_r{r}.json" for o in TO_OBSERVABLES
                    for r in range(config["observe_cost"]["repeats"])],
        "script": f"{TO_SCRIPTS}/tradeoff_aggregate.py",
    }
    return inp


rule tradeoff_aggregate:
    input:
        unpack(to_aggregate_inputs),
    output:
        table=f"{TO}/tradeoff.csv",
        observe=f"{TO}/observe_cost.csv",
        scenes=f"{TO}/scenes.csv",
    params:
        root=TO,
        scenes=" ".join(TO_SCENES),
        settings=" ".join(TO_SETTINGS),
        baseline=TO_BASELINE,
        reference=TO_REFERENCE,
        obs=" ".join(TO_OBSERVABLES),
        repeats=config["observe_cost"]["repeats"],
        speed_repeats=config["speed"]["repeats"],
        obs_scene=TO_OBS_SCENE,
    log:
        f"{TO}/logs/aggregate.log",
    shell:
        "{TO_PY} {input.script} --root {params.root} --scenes {params.scenes} "
        "--settings {params.settings} --baseline {params.baseline} --reference {params.reference} "
        "--observables {params.obs} --repeats {params.repeats} --speed-repeats {params.speed_repeats} "
        "--observe-scene {params.obs_scene} "
        "--out {output.table} --out-observe {output.observe} --out-scenes {output.scenes} 2> {log}"


rule tradeoff_report:
    input:
        table=f"{TO}/tradeoff.csv",
        observe=f"{TO}/observe_cost.csv",
        scenes=f"{TO}/scenes.csv",
        script=f"{TO_SCRIPTS}/tradeoff_report.py",
    output:
        md="report/tradeoff.md",
        html="report/tradeoff.html",
        fig="report/tradeoff/tradeoff.png",
        fig_obs="report/tradeoff/observe_cost.png",
    params:
        name=config["name"],
        baseline=TO_BASELINE,
        reference=TO_REFERENCE,
        repo=REPO,
        config=lambda w: " ".join(map(str, workflow.overwrite_configfiles)) or TO_DEFAULT_CONFIG,
    log:
        f"{TO}/logs/report.log",
    shell:
        "{TO_PY} {input.script} --table {input.table} --observe {input.observe} "
        "--scenes {input.scenes} --baseline {params.baseline} --reference {params.reference} "
        "--config-name '{params.name}' --config-file '{params.config}' --repo {params.repo} "
        "--out-md {output.md} --out-html {output.html} --out-fig {output.fig} "
        "--out-fig-observe {output.fig_obs} 2> {log}"
