# Configuration check, paths and helpers shared by every rule file.

import math
import os
import re
import sys

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config, validate

REPO = os.path.abspath(workflow.basedir)
SCRIPTS = os.path.join(REPO, "workflows", "scripts")
# With --sdm conda every job runs in workflows/envs/hdmd.yaml (CONDA_ENV, named by each rule):
# there `python` is the environment's, and hdmdpy comes from this checkout.  Otherwise the
# venv's interpreter that runs Snakemake, where hdmdpy is installed (editable).
USE_CONDA = any(
    getattr(m, "value", m) == "conda" for m in workflow.deployment_settings.deployment_method
)
PY = f"env PYTHONPATH={REPO}/workflows/lib python" if USE_CONDA else sys.executable
CONDA_ENV = "envs/hdmd.yaml"  # relative to the rule files in workflows/
DEFAULT_CONFIG = os.path.join(REPO, "configs", "table1.yaml")


def repo_path(p):
    """A path from the config: absolute as given, else relative to the repository."""
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(REPO, p))


# ---- the configuration ----------------------------------------------------
# No --configfile: the default is configs/table1.yaml (with --config overrides on top).
if not workflow.overwrite_configfiles:
    with open(DEFAULT_CONFIG) as _f:
        _base = yaml.safe_load(_f) or {}
    update_config(_base, dict(config))
    config.clear()
    config.update(_base)


def _check_config():
    """Snakemake's validate(); if it fails, say in one line which key is wrong."""
    schema_file = os.path.join(REPO, "workflows", "schemas", "config.schema.yaml")
    try:
        validate(config, schema=schema_file)
    except WorkflowError:
        import jsonschema

        with open(schema_file) as f:
            schema = yaml.safe_load(f)
        err = jsonschema.exceptions.best_match(
            jsonschema.Draft202012Validator(schema).iter_errors(config)
        )
        if err is None:
            raise
        where = ".".join(str(p) for p in err.absolute_path)
        if err.validator == "additionalProperties":
            known = set(err.schema.get("properties", {}))
            bad = [k for k in err.instance if k not in known]
            key = ", ".join(f"'{'.'.join([where, k]) if where else k}'" for k in bad)
            msg = f"unknown config key {key}"
            if known:
                msg += f" (known keys here: {', '.join(sorted(known))})"
        elif err.validator == "anyOf" and not where:
            msg = "the config needs a 'table1', 'scaling', 'tradeoff', 'soak' or 'dynamic' section"
        elif err.validator == "required":
            msg = f"config key '{where or '(top level)'}': {err.message}"
        else:
            msg = f"bad value for config key '{where}': {err.message}"
        raise WorkflowError(f"Invalid configuration: {msg}") from None


_check_config()


def _check_config_ranges():
    """What one key's schema cannot say: pairs of keys that must be in order."""
    rep = config.get("table1", {}).get("repeats", {})
    lo, hi = rep.get("min_collisions"), rep.get("max_collisions")
    if lo is not None and hi is not None and lo > hi:
        raise WorkflowError(
            f"Invalid configuration: config key 'table1.repeats.min_collisions' is {lo}, more than "
            f"'table1.repeats.max_collisions' ({hi}): a repeat's collisions are chosen between them"
        )


_check_config_ranges()

# ---- several --configfile: one run, one report ----------------------------------------
# `--configfile a.yaml b.yaml c.yaml` merges the files in order (Snakemake's update_config:
# nested keys merge, a later file's leaf wins).  The committed report is rendered so, from
# table1.yaml + scaling.yaml + dynamic.yaml (README, "The committed report").  A later file
# may override keys of a section (the tests' override files do), but the keys outside the
# sections (warmup_factor, figures, engine, paper, progress_seconds) apply to every
# section: one file's value would silently change the other files' runs, so two files
# that set one differently are refused (`--config key=value` sets it for the whole run).
CONFIG_SECTIONS = ("table1", "scaling", "tradeoff", "soak", "dynamic")


def _config_leaves(d, prefix=()):
    for k, v in d.items():
        if isinstance(v, dict) and v:
            yield from _config_leaves(v, prefix + (k,))
        else:
            yield prefix + (k,), v


def _config_files():
    """(path as given to the user, its YAML) of every --configfile, in order."""
    out = []
    for p in workflow.overwrite_configfiles:
        with open(p) as f:
            cfg = yaml.safe_load(f) or {}
        rel = os.path.relpath(p, REPO)
        out.append((str(p) if rel.startswith("..") else rel, cfg))
    return out


def _check_shared_keys(files):
    set_by_cli = set(workflow.config_settings.config)  # --config key=value wins anyway
    seen = {}
    for path, cfg in files:
        shared = {
            k: v
            for k, v in cfg.items()
            if k not in CONFIG_SECTIONS + ("name",) and k not in set_by_cli
        }
        for key, value in _config_leaves(shared):
            dotted = ".".join(map(str, key))
            if dotted in seen and seen[dotted][1] != value:
                first, before = seen[dotted]
                raise WorkflowError(
                    f"Invalid configuration: config key '{dotted}' is {before!r} in {first} but "
                    f"{value!r} in {path}; it applies to every section of the merged run: set it "
                    f"in one file only, or for all with --config {key[0]}=..."
                )
            seen.setdefault(dotted, (path, value))


def _config_name(files):
    """The report's "Configuration": every merged file's `name` (its file name without
    one), joined by ' + '; one file, or `--config name=...`: config['name']."""
    if len(files) < 2 or "name" in workflow.config_settings.config:
        return config["name"]
    names = [str(cfg.get("name") or os.path.splitext(os.path.basename(p))[0]) for p, cfg in files]
    # a file name may hold any character; the name is quoted in a shell command
    names = [re.sub(r"[^A-Za-z0-9_.+-]", "_", n) for n in names]
    return " + ".join(dict.fromkeys(names))


_CONFIG_FILES = _config_files()
_check_shared_keys(_CONFIG_FILES)
CONFIG_NAME = _config_name(_CONFIG_FILES)


def _paper_file(key, snapshot):
    """The paper's table / the brief as configured (default: the snapshot committed in
    report/paper/), else that snapshot, with a note."""
    p = repo_path(config["paper"][key])
    if os.path.exists(p):
        return p
    snap = os.path.join(REPO, "report", "paper", snapshot)
    print(
        f"note: paper.{key} '{config['paper'][key]}' not found; using the snapshot {snap}",
        file=sys.stderr,
    )
    return snap


PAPER_TABLE = _paper_file("table", "table1.csv")
PAPER_REPLICATION = _paper_file("replication", "REPLICATION.md")

# ---- names and helpers ------------------------------------------------------
T1 = config.get("table1")
SC = config.get("scaling")
SK = config.get("soak")
DY = config.get("dynamic")  # "Table 2": growth and coagulation (workflows/dynamic.smk)
TO = config.get("tradeoff")  # the trade-off study (workflows/tradeoff.smk)

# Defaults of the sweep collisions when a config gives only one method.
SWEEP_COLLISIONS_DEFAULT = {"generalized": 2000000, "standard": 200000}


def fmt(v):
    """A number as it appears in file names: 0.5, 1, 1.25, 2."""
    return f"{float(v):g}"


def split_variant(v):
    """'generalized-recheck' -> ('generalized', 'recheck'); 'standard' -> ('standard', None);
    'generalized-auto' -> ('generalized', 'auto'); 'hgrid' -> ('hgrid', None)."""
    if v in ("standard", "hgrid"):
        return v, None
    method, mult = v.split("-", 1)
    return method, mult


def knob_name(variant):
    return {"standard": "cell_factor", "hgrid": None}.get(variant, "scale")


# Table 1 section.  Scenes beyond Table 1 (issue 12) are populations "scene-<name>" made
# from population-file text; they run through the same rules with scene_settings.
T1_SCENES = {f"scene-{k}": v for k, v in (T1 or {}).get("scenes", {}).items()}
T1_SC = (T1 or {}).get("scene_settings", {})
# variants measured without a sweep: one value "auto" (the engine decides), issue 12
T1_UNSWEPT = list((T1 or {}).get("unswept_variants", []))
if T1:
    T1_POPS = list(T1["populations"]) + list(T1_SCENES)
    T1_VARIANTS = ["standard"] + [f"generalized-{m}" for m in T1["multiplicity"]] + T1_UNSWEPT
    if T1["primary_multiplicity"] not in T1["multiplicity"]:
        raise WorkflowError(
            "Invalid configuration: table1.primary_multiplicity "
            f"'{T1['primary_multiplicity']}' is not in table1.multiplicity {T1['multiplicity']}"
        )
    T1_REPEAT_SEEDS = list(T1["repeats"]["seeds"])
else:
    T1_POPS, T1_VARIANTS, T1_REPEAT_SEEDS = [], [], []


def repeat_seeds(pop):
    """Table 1 rows: repeats.seeds; scenes: scene_settings.seeds."""
    return list(T1_SC["seeds"]) if pop in T1_SCENES else T1_REPEAT_SEEDS


def sweep_repeats(pop):
    return T1_SC["sweep_repeats"] if pop in T1_SCENES else T1["sweep"]["repeats"]


def sweep_values(variant, pop=None):
    """The swept values of a variant ("auto" alone for the unswept ones)."""
    if variant in T1_UNSWEPT:
        return ["auto"]
    src = T1_SC if pop in T1_SCENES else T1["sweep"]
    return [fmt(v) for v in (src["cell_factors"] if variant == "standard" else src["scales"])]


def sweep_collisions(pop, variant):
    method, _ = split_variant(variant)
    sw = T1["sweep"]
    base = {**SWEEP_COLLISIONS_DEFAULT, **sw["collisions"]}
    base.setdefault("hgrid", base["generalized"])
    over = (
        T1_SCENES[pop].get("collisions", {})
        if pop in T1_SCENES
        else sw["collisions_by_population"].get(pop, {})
    )
    return int(over.get(method, base[method]))


def repeat_target_seconds(pop):
    return T1_SC["target_seconds"] if pop in T1_SCENES else T1["repeats"]["target_seconds"]


# Scaling section: populations are "<family>-N<n>"
SC_FAMILIES = {f["name"]: f for f in SC["families"]} if SC else {}
SC_POPS = []
SC_RUNS = []  # (pop, variant, seed)
if SC:
    for fam in SC["families"]:
        for n in SC["n"]:
            pop = f"{fam['name']}-N{n}"
            SC_POPS.append(pop)
            for variant, vopt in SC["variants"].items():
                if n <= vopt.get("max_n", 10**8):
                    for seed in SC["seeds"]:
                        SC_RUNS.append((pop, variant, seed))


def scaling_family(pop):
    fam, n = pop.rsplit("-N", 1)
    return SC_FAMILIES[fam], int(n)


def scaling_collisions(pop):
    _, n = scaling_family(pop)
    c = SC["collisions"]
    return int(max(c["min"], math.ceil(c["per_disk"] * n)))


# Trade-off scenes: a built-in population, or population-file text that becomes the
# population "scene-<name>" (results/populations/scene-<name>.pop).
TO_SCENES = dict(TO["scenes"]) if TO else {}
TO_TEXT_POPS = {
    f"scene-{name}": sc["population_text"]
    for name, sc in TO_SCENES.items()
    if "population_text" in sc
}
# the Table 1 scenes' texts come from the same rule (population files of text)
for _p, _sc in T1_SCENES.items():
    if TO_TEXT_POPS.get(_p, _sc["population_text"]) != _sc["population_text"]:
        raise WorkflowError(
            f"Invalid configuration: table1.scenes.{_p[6:]} and tradeoff.scenes.{_p[6:]} are "
            f"both the population '{_p}' with different population_text: rename one"
        )
    TO_TEXT_POPS[_p] = _sc["population_text"]


def scene_population(scene):
    sc = TO_SCENES[scene]
    return sc.get("population") or f"scene-{scene}"


def scene_state(scene):
    """The start state every setting of a scene shares (the `generate` rule)."""
    return f"results/states/{scene_population(scene)}/seed{TO_SCENES[scene]['seed']}.xyz"


SK_POPS = list(SK["populations"]) if SK else []
DY_POPS = [DY["population"]] if DY else []
ALL_POPS = list(
    dict.fromkeys(T1_POPS + SC_POPS + [scene_population(s) for s in TO_SCENES] + SK_POPS + DY_POPS)
)
# "Table 2": the processes the config enables, and the variants compared
DY_PROCESSES = [p for p in ("growth", "coagulation") if DY[p]["enabled"]] if DY else []
DY_VARIANTS = list(DY["variants"]) if DY else []


def _alternatives(names):
    return "|".join(re.escape(n) for n in names) if names else "(?!)"


wildcard_constraints:
    population=_alternatives(ALL_POPS),
    t1pop=_alternatives(T1_POPS),
    scpop=_alternatives(SC_POPS),
    soakpop=_alternatives(SK_POPS),
    dprocess=_alternatives(DY_PROCESSES),
    dvariant=_alternatives(DY_VARIANTS),
    topop=_alternatives(TO_TEXT_POPS),
    variant="standard|generalized-dedup|generalized-recheck|generalized-auto|hgrid",
    value=r"[0-9]+(\.[0-9]+)?|auto",
    rep=r"[0-9]+",
    seed=r"[0-9]+",


# ---- the engine every rule runs -----------------------------------------------
ENGINE = "results/engine/hdmd"
PRECISIONS = ["double", "float", "longdouble"]


def engine_for(precision):
    """The pinned engine of one floating-point type (float and long double: the trade-off
    study only, built by the same build_engine job)."""
    return ENGINE if precision == "double" else f"{ENGINE}-{precision}"


ENGINES = [engine_for(p) for p in PRECISIONS] if TO else [ENGINE]


def engine_cmd(*args):
    return " ".join([ENGINE, *map(str, args)])


# ---- targets ---------------------------------------------------------------------
def table1_targets():
    if not T1:
        return []
    return [
        "results/table1.csv",
        "results/sweep.csv",
        "results/summary.csv",
        "results/figures/sweep.png",
        "results/figures/ratios.png",
        "results/figures/normalised.png",
        "results/figures/methods.png",
    ]


def scaling_targets():
    if not SC:
        return []
    return ["results/scaling.csv", "results/figures/scaling.png"]


def tradeoff_targets():
    return ["report/tradeoff.md", "report/tradeoff.html"] if TO else []


def soak_collisions(wildcards):
    return max(1, SK["collisions"] // len(SK["populations"]))


def soak_targets():
    """The soak (docs/SOAK.md): its own target, `snakemake soak`, never in `all`."""
    return ["results/soak.csv"] if SK else []


def dynamic_targets():
    """ "Table 2" (workflows/dynamic.smk): `snakemake dynamic`, and part of `all`."""
    if not DY:
        return []
    return (
        [
            "results/dynamic.csv",
            "results/table2.csv",
            "results/figures/dynamic.png",
        ]
        + validation_targets()
        + [
            "report/index.html",
            "report/index.md",
        ]
    )


def all_targets():
    main = (
        [
            "results/machine.json",
            "results/figures/fig2.png",
            "report/index.html",
            "report/index.md",
        ]
        if T1 or SC or DY
        else []
    )
    return (
        table1_targets()
        + scaling_targets()
        + main
        + tradeoff_targets()
        + [t for t in dynamic_targets() if t not in main]
    )


# ---- helpers of the rules (kept here, apart from them, as Snakemake's lint asks)


# build.smk

import glob


def engine_sources():
    """Everything the engine build reads; a change rebuilds it and reruns what depends on it."""
    if config["engine"]["binary"]:
        return [repo_path(config["engine"]["binary"])]
    out = []
    for pat in ("**/*.c", "**/*.h", "**/Makefile", "**/*.mk"):
        out += glob.glob(os.path.join(REPO, "engine", pat), recursive=True)
    return sorted(p for p in out if not {"bin", "build"} & set(p.split(os.sep)))


# populations.smk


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


# sweep.smk


def sweep_state(wildcards):
    return f"results/states/{wildcards.t1pop}/seed{T1['sweep']['seed']}.xyz"


def sweep_runs(wildcards):
    reps = range(1, sweep_repeats(wildcards.t1pop) + 1)
    return [
        f"results/sweep/{wildcards.t1pop}/{wildcards.variant}/x{v}_r{r}.json"
        for v in sweep_values(wildcards.variant, wildcards.t1pop)
        for r in reps
    ]


# repeats.smk
def scaling_value(wildcards):
    fam, _ = scaling_family(wildcards.scpop)
    return fmt(fam["cell_factor"] if wildcards.variant == "standard" else fam["scale"])


def scaling_mem_mb(wildcards):
    _, n = scaling_family(wildcards.scpop)
    return int(300 + n * 1e-3)  # 1 kB per disk: generous next to the 300 B target


# aggregate.smk


def all_sweep_runs():
    return [
        f"results/sweep/{p}/{v}/x{x}_r{r}.json"
        for p in T1_POPS
        for v in T1_VARIANTS
        for x in sweep_values(v, p)
        for r in range(1, sweep_repeats(p) + 1)
    ]


def all_repeat_runs():
    return [
        f"results/repeats/{p}/{v}/seed{s}.json"
        for p in T1_POPS
        for v in T1_VARIANTS
        for s in repeat_seeds(p)
    ]


def all_optima():
    return [f"results/optimum/{p}/{v}.json" for p in T1_POPS for v in T1_VARIANTS]


# report.smk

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


def generation_reports():
    """`hdmd generate --report` of every state the Table 1 runs start from."""
    if not T1:
        return []
    return [
        f"results/states/{p}/seed{s}.json"
        for p in T1_POPS
        for s in sorted({T1["sweep"]["seed"], *repeat_seeds(p)})
    ]


def report_inputs(wildcards):
    inp = {
        "machine": "results/machine.json",
        "generation": generation_reports(),
        "fig2": "results/figures/fig2.png",
        "geometry": f"results/geometry/d{FIG2_D}-symmetric.json",
        "initial": initial_figures(),
        "script": f"{SCRIPTS}/render_report.py",
        # an input, not a parameter: an edit of the team's notes renders the report again
        "notes": os.path.join(REPO, "report", "notes.md"),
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
            fig_methods="results/figures/methods.png",
        )
    if SC:
        inp.update(
            scaling="results/scaling.csv",
            build_scaling="results/build_scaling.json",
            fig_scaling="results/figures/scaling.png",
        )
    if DY:
        inp.update(
            table2="results/table2.csv",
            build_dynamic="results/build_dynamic.json",
            fig_dynamic="results/figures/dynamic.png",
        )
    if DV:
        inp.update(
            validation="results/validation.csv", fig_validation="results/figures/validation.png"
        )
    return inp


def _opt(name, value):
    return f"--{name} {value}" if value else ""


# tradeoff.smk (the speed-against-accuracy study)
import itertools
import json
import shlex

TOD = "results/tradeoff"
TO_DEFAULT_KNOBS = dict(
    precision="double",
    root="stable",
    reset_every=0,
    queue="calendar",
    multiplicity="dedup",
    scale=1.0,
    hosts="symmetric",  # the engine's defaults (hdmd run --help)
    crossing_scan="auto",
)
TO_OBSERVABLES = [
    "none",
    "pressure",
    "velocity",
    "gr",
    "overlap",
    "frames-xyz",
    "frames-gsd",
    "events",
]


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
    if k["hosts"] != TO_DEFAULT_KNOBS["hosts"]:
        s += f"-{k['hosts']}"
    if k["crossing_scan"] != TO_DEFAULT_KNOBS["crossing_scan"]:
        s += f"-{k['crossing_scan']}"
    return s


def _settings(grid, variations):
    """{slug: knobs} of one grid and one list of variations, plus the baseline and the
    reference (always: the speeds are relative to one, the sequences compared with the other)."""
    out = {}
    base = to_knobs(TO["baseline"])
    ref = to_knobs(TO["reference"])
    g = {key: grid.get(key, [base[key]]) for key in ("precision", "root", "reset_every")}
    for p, r, n in itertools.product(g["precision"], g["root"], g["reset_every"]):
        k = to_knobs(base, dict(precision=p, root=r, reset_every=n))
        out.setdefault(to_slug(k), dict(k, kind="grid"))
    for v in variations:
        k = to_knobs(base, v)
        out.setdefault(to_slug(k), dict(k, kind="variation"))
    out[to_slug(base)] = dict(base, kind="baseline")
    out[to_slug(ref)] = dict(ref, kind="reference")
    return out


def _scene_settings(scene):
    """A scene's settings: its own `grid` / `variations` where it names them (a large
    scene restricts them), else the study's."""
    sc = TO_SCENES[scene]
    return _settings(sc.get("grid", TO["grid"]), sc.get("variations", TO["variations"]))


def to_collisions(scene, key):
    """A scene's collision count for one kind of run; 0 (sequence, allpairs): not run."""
    return int(TO_SCENES[scene].get("collisions", {}).get(key, TO["collisions"][key]))


def to_warmup(scene):
    return TO_SCENES[scene].get("warmup_factor", TO["warmup_factor"])


def to_speed_repeats(scene):
    return int(TO_SCENES[scene].get("speed", {}).get("repeats", TO["speed"]["repeats"]))


def to_plan():
    """What each scene runs, for tradeoff_aggregate.py --plan (shell-quoted JSON)."""
    plan = {
        sc: dict(
            settings=list(TO_SCENE_SETTINGS[sc]),
            speed_repeats=to_speed_repeats(sc),
            sequence=to_collisions(sc, "sequence") > 0,
            allpairs=to_collisions(sc, "allpairs") > 0,
        )
        for sc in TO_SCENES
    }
    return shlex.quote(json.dumps(plan))


def to_engine(setting):
    return engine_for(TO_SETTINGS[setting]["precision"])


def to_knob_args(setting):
    """The setting's knobs as `hdmd run` arguments (after run_engine.py's `--`)."""
    k = TO_SETTINGS[setting]
    return (
        f"--root {k['root']} --reset-every {k['reset_every']} --queue {k['queue']} "
        f"--hosts {k['hosts']} --crossing-scan {k['crossing_scan']}"
    )


def to_variant_args(setting):
    k = TO_SETTINGS[setting]
    return f"--variant generalized-{k['multiplicity']} --value {k['scale']:g}"


def to_setting_json(setting):
    """The knobs as a shell-quoted JSON string (recorded in the summaries)."""
    return shlex.quote(json.dumps(dict(TO_SETTINGS[setting], name=setting)))


def _run(phase):
    """run_engine.py's options common to every run of the study."""
    return (
        f"{PY} {SCRIPTS}/run_engine.py --phase {phase} --measure-accuracy --allow-failure "
        "--population {wildcards.scene} --state {input.state} --engine {input.engine} "
        "--summary {output.summary} --log {log}"
    )


def to_compare(ref, ref_summary, test, test_summary, out, extra=""):
    return (
        f"{PY} {SCRIPTS}/tradeoff_compare.py --ref {ref} --ref-summary {ref_summary} "
        f"--test {test} --test-summary {test_summary} --tol-tau {{params.tol}} "
        f"--window {{params.window}} {extra} --out {out}"
    )


def to_observe_every(wildcards):
    c = TO["observe_cost"]
    return (
        c["frames_every_per_disk"] if wildcards.obs.startswith("frames-") else c["every_per_disk"]
    )


def to_observe_args(wildcards):
    o = wildcards.obs
    if o.startswith("frames-"):
        return f"--observe frames --frames-format {o.split('-', 1)[1]}"
    return f"--observe {o}"


def to_aggregate_inputs(wildcards):
    runs = [(sc, st) for sc in TO_SCENES for st in TO_SCENE_SETTINGS[sc]]
    return {
        "long": [f"{TOD}/runs/{sc}/{st}/long.json" for sc, st in runs],
        "speed": [
            f"{TOD}/runs/{sc}/{st}/speed_r{r}.json"
            for sc, st in runs
            for r in range(to_speed_repeats(sc))
        ],
        "compare": [
            f"{TOD}/runs/{sc}/{st}/compare.json"
            for sc, st in runs
            if to_collisions(sc, "sequence") > 0
        ],
        "allpairs": [
            f"{TOD}/runs/{sc}/allpairs/compare.json"
            for sc in TO_SCENES
            if to_collisions(sc, "allpairs") > 0
        ],
        "start": [scene_state(sc) for sc in TO_SCENES],
        "observe": [
            f"{TOD}/observe/{o}_r{r}.json"
            for o in TO_OBSERVABLES
            for r in range(TO["observe_cost"]["repeats"])
        ],
    }


# computed once, with a tradeoff section only
if TO:
    TO_SCENE_SETTINGS = {sc: _scene_settings(sc) for sc in TO_SCENES}
    TO_SETTINGS = _settings(TO["grid"], TO["variations"])
    for _sts in TO_SCENE_SETTINGS.values():
        for _st, _k in _sts.items():
            TO_SETTINGS.setdefault(_st, _k)
    TO_BASELINE = to_slug(to_knobs(TO["baseline"]))
    TO_REFERENCE = to_slug(to_knobs(TO["reference"]))
    TO_OBS_SCENE = TO["observe_cost"]["scene"] or next(iter(TO_SCENES))
    if TO_OBS_SCENE not in TO_SCENES:
        raise WorkflowError(
            f"Invalid configuration: tradeoff.observe_cost.scene '{TO_OBS_SCENE}' is not one "
            f"of the scenes ({', '.join(TO_SCENES)})"
        )


# dynamic.smk ("Table 2")


def dynamic_runs():
    return [
        f"results/dynamic/{p}/{v}/seed{s}.json"
        for p in DY_PROCESSES
        for v in DY_VARIANTS
        for s in DY["seeds"]
    ]


def dynamic_value(wildcards):
    return fmt(DY["cell_factor"] if wildcards.dvariant == "standard" else DY["scale"])


def dynamic_collisions(wildcards):
    return int(DY[wildcards.dprocess]["collisions"])


def dynamic_args(wildcards):
    """The process's engine flags (none in mode static: an equilibrium run of the same
    length), and the series every run records."""
    p = DY[wildcards.dprocess]
    args = []
    if p["mode"] == "static":
        return ""
    if wildcards.dprocess == "growth":
        args += ["--grow", f"{p['rate']:g}"]
        if p["until_pressure"] is not None:
            args += ["--until-pressure", f"{p['until_pressure']:g}"]
    else:
        args += ["--coagulate", "--until-disks", str(p["until_disks"])]
        if p["thermostat"]:
            args += ["--thermostat"]
    return " ".join(args)


def dynamic_checkpoint(wildcards):
    """run_engine.py's checkpoint arguments (none with checkpoint_every 0)."""
    w = wildcards
    every = int(DY[w.dprocess]["checkpoint_every"])
    if not every:
        return ""
    path = f"results/checkpoints/dynamic/{w.dprocess}/{w.dvariant}/seed{w.seed}.ckpt"
    return f"--checkpoint {path} --checkpoint-every {every}"


def dynamic_setting(wildcards):
    """Recorded in the run's summary (`setting`): the aggregation and the report say which
    rows are static stand-ins."""
    setting = json.dumps({"mode": DY[wildcards.dprocess]["mode"]})
    return f"'{setting}'"


def dynamic_checks(wildcards):
    """Growth rescales the kinetic energy, coagulation loses it (a thermostat sets it):
    their runs are checked for overlaps only.  A static run keeps the energy check."""
    return "--no-energy-check" if DY[wildcards.dprocess]["mode"] == "dynamic" else ""


# dynamic.smk: the validation of issue 13 part 3 (dynamic.validation; off: none of it)

DV = DY["validation"] if DY and DY["validation"]["enabled"] else None


def validation_targets():
    return ["results/validation.csv", "results/figures/validation.png"] if DV else []


def validation_jam_runs():
    j = DV["jamming"]
    return [f"results/validation/grow/jam-n{n}-seed{s}.json" for n in j["n"] for s in j["seeds"]]


def validation_crystal_runs():
    return [f"results/validation/grow/crystal-{speed}.json" for speed in ("slow", "fast")]


def validation_coag_state():
    c = DV["coagulation"]
    return f"results/validation/states/mono-n{c['n0']}-phi{c['phi']:g}-seed{c['seed']}.xyz"


def _validation_grow(wildcards):
    """(state, G, until-pressure, seed) of a growth run: jam-n<N>-seed<S> or crystal-<speed>."""
    name = wildcards.vgrun
    if name.startswith("jam-"):
        j = DV["jamming"]
        n, seed = name[len("jam-n") :].split("-seed")
        state = f"results/validation/states/bidisperse-n{n}-phi{j['phi']:g}-seed{seed}.xyz"
        return state, j["rate"], j["until_pressure"], seed
    c = DV["crystal"]
    speed = name[len("crystal-") :]
    state = f"results/validation/states/mono-n{c['n']}-phi{c['phi']:g}-seed{c['seed']}.xyz"
    return state, c[f"{speed}_rate"], c["until_pressure"], c["seed"]


def validation_grow_state(wildcards):
    return _validation_grow(wildcards)[0]


def validation_grow_args(wildcards):
    _, rate, pressure, _seed = _validation_grow(wildcards)
    return f"--grow {rate:g} --until-pressure {pressure:g}"


def validation_coag_args(wildcards):
    c = DV["coagulation"]
    every = max(1, (c["n0"] - c["until_disks"]) // c["points"])
    return (
        f"--coagulate --thermostat --until-disks {c['until_disks']} --seed {c['seed']} "
        f"--observe frames --observe-every {every}"
    )
