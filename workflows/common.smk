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
# With --sdm conda every rule runs in workflows/envs/hdmd.yaml (Snakefile's global `conda:`):
# there `python` is the environment's, and hdmdpy comes from this checkout.  Otherwise the
# venv's interpreter that runs Snakemake, where hdmdpy is installed (editable).
USE_CONDA = any(
    getattr(m, "value", m) == "conda" for m in workflow.deployment_settings.deployment_method
)
PY = f"env PYTHONPATH={REPO}/workflows/lib python" if USE_CONDA else sys.executable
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
            msg = "the config needs a 'table1' or a 'scaling' section, or a 'tradeoff' section"
        elif err.validator == "required":
            msg = f"config key '{where or '(top level)'}': {err.message}"
        else:
            msg = f"bad value for config key '{where}': {err.message}"
        raise WorkflowError(f"Invalid configuration: {msg}") from None


_check_config()


def _paper_file(key, snapshot):
    """The paper's table / the brief from ../shared, else the snapshot committed in report/paper/."""
    p = repo_path(config["paper"][key])
    if os.path.exists(p):
        return p
    snap = os.path.join(REPO, "report", "paper", snapshot)
    print(f"note: paper.{key} '{config['paper'][key]}' not found; using the snapshot {snap}",
          file=sys.stderr)
    return snap


PAPER_TABLE = _paper_file("table", "table1.csv")
PAPER_REPLICATION = _paper_file("replication", "REPLICATION.md")

# ---- names and helpers ------------------------------------------------------
T1 = config.get("table1")
SC = config.get("scaling")
TO = config.get("tradeoff")  # the trade-off study (workflows/tradeoff.smk)

# Defaults of the sweep collisions when a config gives only one method.
SWEEP_COLLISIONS_DEFAULT = {"generalized": 2000000, "standard": 200000}


def fmt(v):
    """A number as it appears in file names: 0.5, 1, 1.25, 2."""
    return f"{float(v):g}"


def split_variant(v):
    """'generalized-recheck' -> ('generalized', 'recheck'); 'standard' -> ('standard', None)."""
    if v == "standard":
        return "standard", None
    method, mult = v.split("-", 1)
    return method, mult


def knob_name(variant):
    return "cell_factor" if variant == "standard" else "scale"


# Table 1 section
if T1:
    T1_POPS = list(T1["populations"])
    T1_VARIANTS = ["standard"] + [f"generalized-{m}" for m in T1["multiplicity"]]
    if T1["primary_multiplicity"] not in T1["multiplicity"]:
        raise WorkflowError(
            "Invalid configuration: table1.primary_multiplicity "
            f"'{T1['primary_multiplicity']}' is not in table1.multiplicity {T1['multiplicity']}"
        )
    T1_REPEAT_SEEDS = list(T1["repeats"]["seeds"])
else:
    T1_POPS, T1_VARIANTS, T1_REPEAT_SEEDS = [], [], []


def sweep_values(variant):
    sw = T1["sweep"]
    return [fmt(v) for v in (sw["cell_factors"] if variant == "standard" else sw["scales"])]


def sweep_collisions(pop, variant):
    method, _ = split_variant(variant)
    sw = T1["sweep"]
    base = {**SWEEP_COLLISIONS_DEFAULT, **sw["collisions"]}
    return int(sw["collisions_by_population"].get(pop, {}).get(method, base[method]))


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


def scene_population(scene):
    sc = TO_SCENES[scene]
    return sc.get("population") or f"scene-{scene}"


def scene_state(scene):
    """The start state every setting of a scene shares (the `generate` rule)."""
    return f"results/states/{scene_population(scene)}/seed{TO_SCENES[scene]['seed']}.xyz"


ALL_POPS = list(
    dict.fromkeys(T1_POPS + SC_POPS + [scene_population(s) for s in TO_SCENES])
)


def _alternatives(names):
    return "|".join(re.escape(n) for n in names) if names else "(?!)"


wildcard_constraints:
    population=_alternatives(ALL_POPS),
    t1pop=_alternatives(T1_POPS),
    scpop=_alternatives(SC_POPS),
    topop=_alternatives(TO_TEXT_POPS),
    variant="standard|generalized-dedup|generalized-recheck",
    value=r"[0-9]+(\.[0-9]+)?",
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
    ]


def scaling_targets():
    if not SC:
        return []
    return ["results/scaling.csv", "results/figures/scaling.png"]


def tradeoff_targets():
    return ["report/tradeoff.md", "report/tradeoff.html"] if TO else []


def all_targets():
    main = (
        [
            "results/machine.json",
            "results/figures/fig2.png",
            "report/index.html",
            "report/index.md",
        ]
        if T1 or SC
        else []
    )
    return table1_targets() + scaling_targets() + main + tradeoff_targets()
