"""The reproduction workflow (Snakefile, workflows/, configs/): dry runs of every
config, the config schema rejecting bad keys by name, and the quick config end
to end in a temporary directory.

The end-to-end test is marked `workflow_e2e`; it runs in `make test` (a few
minutes on 2 cores).  Deselect it with `-m "not workflow_e2e"`.
"""
import json
import math
import os
import pathlib
import subprocess
import sys

import pytest

from conftest import script_module

ROOT = pathlib.Path(__file__).resolve().parent.parent
SNAKEFILE = ROOT / "Snakefile"
CONFIGS = ["table1.yaml", "quick.yaml", "scaling.yaml", "scaling-quick.yaml"]
VARIANTS = ["standard", "generalized-dedup", "generalized-recheck", "generalized-auto", "hgrid"]
POPS = ["mono", "mono+1x50", "mono+30lin", "mono+200lin", "lognormal"]
SCENES = ["scene-powerlaw"]  # quick.yaml's scene beyond Table 1 (issue 12)


def snakemake_exe():
    exe = pathlib.Path(sys.executable).parent / "snakemake"
    if not exe.exists():
        pytest.skip("snakemake is not installed in this interpreter's environment (make test makes .venv)")
    return str(exe)


def snakemake(workdir, *args, timeout=600):
    cmd = [snakemake_exe(), "--snakefile", str(SNAKEFILE), "--directory", str(workdir), *map(str, args)]
    env = dict(os.environ)
    env.setdefault("XDG_CACHE_HOME", str(pathlib.Path(workdir) / ".cache"))
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)


# ---- dry runs ---------------------------------------------------------------------
@pytest.mark.parametrize("config", CONFIGS)
def test_dry_run(tmp_path, config):
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2",
                  "--configfile", ROOT / "configs" / config)
    assert p.returncode == 0, p.stdout + p.stderr
    out = p.stdout + p.stderr
    assert "render_report" in out
    # localrules names only rules that exist (dynamic's are listed where it is included);
    # the paper's files default to the snapshot in the repository
    assert "localrules directive specifies rules that are not present" not in out, out
    assert "not found; using the snapshot" not in out, out
    if not config.startswith("scaling"):
        for rule in ("build_engine", "generate", "sweep_run", "optimum", "repeat_run",
                     "aggregate_table1", "figure_sweep", "figure_fig2"):
            assert rule in out, f"{rule} missing from the dry run of {config}"
    else:
        for rule in ("population_file", "generate", "scaling_run", "aggregate_scaling"):
            assert rule in out, f"{rule} missing from the dry run of {config}"


def test_dry_run_job_counts(tmp_path):
    """table1.yaml: 5 repeats x 3 variants x 5 populations, and the full sweep."""
    import yaml

    cfg = yaml.safe_load(open(ROOT / "configs" / "table1.yaml"))["table1"]
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2",
                  "--configfile", ROOT / "configs" / "table1.yaml")
    assert p.returncode == 0, p.stderr
    counts = {}
    for line in (p.stdout + p.stderr).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    npop = len(cfg["populations"])
    nmult = len(cfg["multiplicity"])
    nun = len(cfg["unswept_variants"])  # issue 12: generalized-auto (and hgrid)
    nsc = len(cfg["scenes"])
    sc = cfg["scene_settings"]
    nvar = 1 + nmult + nun
    assert counts["repeat_run"] == nvar * (npop * len(cfg["repeats"]["seeds"]) + nsc * len(sc["seeds"]))
    assert len(cfg["repeats"]["seeds"]) == len(set(cfg["repeats"]["seeds"])) == 5
    assert nsc == 3 and len(sc["seeds"]) == 5
    sw = cfg["sweep"]
    assert counts["sweep_run"] == npop * sw["repeats"] * (
        len(sw["cell_factors"]) + nmult * len(sw["scales"]) + nun) + nsc * sc["sweep_repeats"] * (
        len(sc["cell_factors"]) + nmult * len(sc["scales"]) + nun)
    assert counts["optimum"] == (npop + nsc) * nvar


def test_default_config_is_table1(tmp_path):
    """No --configfile: configs/table1.yaml."""
    a = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2")
    b = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2",
                  "--configfile", ROOT / "configs" / "table1.yaml")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    def count(p):
        return [l for l in (p.stdout + p.stderr).splitlines() if l.strip().startswith("total")]
    assert count(a) == count(b)


def test_slurm_profile_dry_run(tmp_path):
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--profile", ROOT / "profiles" / "slurm",
                  "--configfile", ROOT / "configs" / "quick.yaml")
    assert p.returncode == 0, p.stdout + p.stderr


def test_paper_files_default_to_the_snapshot_in_the_repository(tmp_path):
    """paper.table and paper.replication default to report/paper/ (a path outside the
    repository made every run print a note); a missing file the user names gets the note."""
    import yaml

    schema = yaml.safe_load(open(ROOT / "workflows" / "schemas" / "config.schema.yaml"))
    for key, props in schema["properties"]["paper"]["properties"].items():
        path = (ROOT / props["default"]).resolve()
        assert path.is_relative_to(ROOT / "report" / "paper") and path.is_file(), (key, path)
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "1", "--configfile",
                  ROOT / "configs" / "quick.yaml", "--config", "paper={table: missing.csv}")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "note: paper.table 'missing.csv' not found; using the snapshot" in p.stderr, p.stderr
    assert "paper.replication" not in p.stderr, p.stderr


@pytest.mark.parametrize("config,smoke", [("quick.yaml", True), ("scaling-quick.yaml", True),
                                          ("dynamic-quick.yaml", True), ("table1.yaml", False)])
def test_smoke_configs_pass_the_banner_to_the_report(tmp_path, config, smoke):
    """smoke: true (the quick configs) has the report open with a smoke-test banner."""
    p = snakemake(tmp_path, "-n", "-p", "--cores", "1", "--configfile", ROOT / "configs" / config)
    assert p.returncode == 0, p.stdout + p.stderr
    cmd = [ln for ln in p.stdout.splitlines() if "render_report.py --templates" in ln]
    assert len(cmd) == 1, p.stdout[-3000:]
    assert ("--smoke" in cmd[0].split()) == smoke, cmd[0]


# ---- the schema -----------------------------------------------------------------------
def write_config(tmp_path, text):
    f = tmp_path / "cfg.yaml"
    f.write_text(text)
    return f


@pytest.mark.parametrize("text,needle", [
    ("name: x\ntable1:\n  populations: [mono]\n  sweep:\n    scalez: [1, 2]\n", "table1.sweep.scalez"),
    ("name: x\nbogus_key: 1\ntable1:\n  populations: [mono]\n", "bogus_key"),
    ("name: x\ntable1:\n  populations: [mono]\n  repeats:\n    seedz: [1]\n", "table1.repeats.seedz"),
    ("name: x\ntable1:\n  populations: [mono, mono+2x50]\n", "mono+2x50"),
    ("name: x\ntable1:\n  populations: [mono]\n  sweep:\n    scales: [-1]\n", "table1.sweep.scales"),
    ("name: x\ntable1:\n  populations: [mono]\n  repeats:\n    seeds: [1, 1]\n", "table1.repeats.seeds"),
    ("name: x\n", "'table1', 'scaling', 'tradeoff', 'soak' or 'dynamic'"),
    ("name: x\ndynamic:\n  growth:\n    rates: 0.1\n", "dynamic.growth.rates"),
    ("name: x\ndynamic:\n  variants: [standard, cellz]\n", "dynamic.variants.1"),
    ("name: x\ndynamic:\n  mode: grow\n", "dynamic.mode"),
    ("name: x\nscaling:\n  families: [{name: a, like: mono, speed: 2}]\n  n: [10000]\n",
     "scaling.families.0.speed"),
    # issue 12's keys
    ("name: x\ntable1:\n  populations: [mono]\n  unswept_variants: [generalized-magic]\n",
     "table1.unswept_variants.0"),
    ("name: x\ntable1:\n  populations: [mono]\n  scenes:\n    a: {population_txt: 'box = 9'}\n",
     "table1.scenes.a.population_txt"),
    ("name: x\ntable1:\n  populations: [mono]\n  scenes:\n    a: {description: b}\n",
     "population_text"),
    ("name: x\ntable1:\n  populations: [mono]\n  scenes:\n    Bad Name: {population_text: 'box = 9'}\n",
     "Bad Name"),
    ("name: x\ntable1:\n  populations: [mono]\n  scene_settings:\n    seeds: [3, 3]\n",
     "table1.scene_settings.seeds"),
    ("name: x\ntable1:\n  populations: [mono]\n  scene_settings:\n    scalez: [1]\n",
     "table1.scene_settings.scalez"),
    ("name: x\ntable1:\n  populations: [mono]\n  scenes:\n    a:\n      population_text: 'box = 9'\n"
     "      collisions: {hgird: 5}\n", "table1.scenes.a.collisions.hgird"),
    # two keys out of order, which no one key's schema can see
    ("name: x\ntable1:\n  populations: [mono]\n  repeats:\n    min_collisions: 5000000\n"
     "    max_collisions: 2000000\n", "'table1.repeats.min_collisions' is 5000000, more than"),
])
def test_schema_rejects_bad_config(tmp_path, text, needle):
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", write_config(tmp_path, text))
    assert p.returncode != 0
    out = p.stdout + p.stderr
    assert "Invalid configuration" in out, out
    assert needle in out, out


def test_schema_accepts_minimal_config(tmp_path):
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "1", "--configfile",
                  write_config(tmp_path, "table1:\n  populations: [mono]\n"))
    assert p.returncode == 0, p.stdout + p.stderr


# ---- scripts on their own ----------------------------------------------------------
def test_choose_optimum_takes_the_best_median(tmp_path):
    choose = script_module("choose_optimum").choose

    def run(v, r):
        return {"workflow": {"value": v}, "collisions_per_minute": r}

    # one lucky run at s=2 must not win against a consistently better s=1
    runs = [run(1, 100), run(1, 101), run(1, 99), run(2, 150), run(2, 80), run(2, 81)]
    best, points, coll = choose(runs, target_seconds=6, cmin=10, cmax=10**9)
    assert best["value"] == 1
    assert best["median_per_min"] == 100
    assert coll == 10  # 100/min * 6 s = 10 collisions, at the minimum
    best, _, coll = choose(runs, target_seconds=6e6, cmin=10, cmax=10**9)
    assert coll == 10**7
    # with CPU-time rates the choice follows them, not the wall clock (other load)
    runs = [dict(run(1, 50), collisions_per_cpu_second=2.0), dict(run(2, 90), collisions_per_cpu_second=1.6)]
    best, _, _ = choose(runs, target_seconds=6, cmin=10, cmax=10**9)
    assert best["value"] == 1


def test_run_engine_rejects_bad_variant(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "workflows" / "scripts" / "run_engine.py"),
                        "--engine", "/bin/false", "--state", str(tmp_path / "s.xyz"),
                        "--variant", "generalised", "--value", "1", "--collisions", "10",
                        "--summary", str(tmp_path / "o.json"), "--log", str(tmp_path / "l")],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert "--variant" in p.stderr and "generalised" in p.stderr
    assert not (tmp_path / "o.json").exists()


# ---- end to end ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """configs/quick.yaml end to end in a fresh directory (the engine is built once, by
    `make test`, in engine/; the workflow pins a copy in its results/)."""
    wd = tmp_path_factory.mktemp("quick")
    return wd, run_workflow(wd, [ROOT / "configs" / "quick.yaml"], "quick", timeout=1500)


def run_workflow(wd, configs, what, timeout):
    """`all` of the merged configs in wd; the test fails with the log's tail if it fails."""
    # timing=1: one timed run at a time, so the two cores do not disturb each other's rates
    p = snakemake(wd, "--cores", "2", "--configfile", *configs,
                  "--workflow-profile", ROOT / "profiles" / "local", "--resources", "timing=1",
                  timeout=timeout)
    if p.returncode != 0:
        log = "\n".join((p.stdout + p.stderr).splitlines()[-80:])
        pytest.fail(f"{what} workflow failed ({p.returncode}):\n{log}")
    return p


@pytest.mark.workflow_e2e
def test_quick_files_exist(quick_run):
    wd, _ = quick_run
    for f in ["results/table1.csv", "results/sweep.csv", "results/summary.csv",
              "results/machine.json", "results/build.json", "results/figures/sweep.png",
              "results/figures/ratios.png", "results/figures/normalised.png",
              "results/figures/fig2.png", "report/index.html", "report/index.md"]:
        assert (wd / f).is_file() and (wd / f).stat().st_size > 0, f
    for pop in POPS + SCENES:
        assert (wd / f"results/figures/initial/{pop}_seed1.png").is_file()
    assert (wd / "results/figures/methods.png").stat().st_size > 0
    assert (wd / "report/figures/fig2.png").is_file()
    html = (wd / "report/index.html").read_text()
    assert "data:image/png;base64," in html  # self-contained
    assert "Table 1, side by side" in html
    md = (wd / "report/index.md").read_text()
    assert "](figures/" in md
    for pop in POPS + SCENES:
        assert pop in md
    assert "The methods side by side" in md and "Conclusion (computed from the numbers above)" in md
    # a smoke test says so first; the team's notes (on the full report) are pointed to, not quoted
    for text in (md, html):
        assert "A smoke test, not measurements." in text.split("Table 1, side by side", 1)[0]
        assert "Notes by the team" not in text and "are in report/notes.md" in text
    # the every-variant table: hgrid's setting is its levels, as in the methods side by side
    variants = md.split("| row | population | variant | optimum |", 1)[1].split("\n\n", 1)[0]
    assert "nan" not in variants.lower() and "| hgrid | levels " in variants, variants
    # the machine table stays a table: the engine's multi-line `hdmd version` on one row
    machine = md.split("## Machine and build", 1)[1].split("\n## ", 1)[0].strip().splitlines()
    rows = [ln for ln in machine if ln.strip()]
    assert rows and all(ln.startswith("|") and ln.rstrip().endswith("|") for ln in rows), rows
    assert any(ln.startswith("| engine version | hdmd ") and "revision:" in ln for ln in rows)


@pytest.mark.workflow_e2e
def test_quick_methods(quick_run):
    """Issue 12: generalized-auto beside the swept optimum, the scene, the computed conclusion."""
    import pandas as pd

    wd, _ = quick_run
    s = pd.read_csv(wd / "results/summary.csv")
    auto = s[s["variant"] == "generalized-auto"].set_index("population")
    assert set(auto.index) == set(POPS + SCENES)
    # auto's knob value is the engine's own choice in every repeat's summary
    for pop in POPS + SCENES:
        runs = sorted((wd / f"results/repeats/{pop}/generalized-auto").glob("seed*.json"))
        chosen = [json.loads(p.read_text())["scale_auto"]["chosen"] for p in runs]
        assert len(chosen) >= 2
        assert math.isclose(auto.loc[pop, "optimum"], sum(chosen) / len(chosen), rel_tol=1e-9)
        assert math.isfinite(auto.loc[pop, "swept_optimum"])
        gen = s[(s["population"] == pop) & (s["variant"] == "generalized-dedup")].iloc[0]
        assert math.isclose(auto.loc[pop, "ratio_to_generalized_cpu"],
                            auto.loc[pop, "mean_per_cpu_min"] / gen["mean_per_cpu_min"], rel_tol=1e-9)
    md = (wd / "report/index.md").read_text()
    sec = md.split("## The methods side by side", 1)[1].split("\n## ", 1)[0]
    assert "generalized (auto s)" in sec and "scene-powerlaw" in sec
    assert "wins" in sec and "x the runner-up" in sec


@pytest.mark.workflow_e2e
def test_quick_progress_lines(quick_run):
    _, p = quick_run
    out = p.stdout + p.stderr
    assert "[repeat] mono generalized-dedup" in out and "coll/s" in out
    assert "[optimum]" in out


@pytest.mark.workflow_e2e
def test_quick_tables(quick_run):
    import pandas as pd
    import yaml

    wd, _ = quick_run
    cfg = yaml.safe_load(open(ROOT / "configs" / "quick.yaml"))["table1"]
    t = pd.read_csv(wd / "results/table1.csv")
    seeds = cfg["repeats"]["seeds"]
    scene_seeds = cfg["scene_settings"]["seeds"]
    assert len(t) == len(VARIANTS) * (len(POPS) * len(seeds) + len(SCENES) * len(scene_seeds))
    for col in ["population", "variant", "method", "repeat_seed", "collisions", "wall_seconds",
                "collisions_per_minute", "pair_checks", "events", "cell_crossings", "n"]:
        assert col in t.columns, col
    assert (t["collisions_per_minute"] > 0).all()
    assert (t["wall_seconds"] > 0).all()
    assert set(t["repeat_seed"]) == set(seeds) | set(scene_seeds)
    rate = t["collisions"] / t["wall_seconds"] * 60
    assert ((rate / t["collisions_per_minute"] - 1).abs() < 1e-6).all()

    sw = pd.read_csv(wd / "results/sweep.csv")
    nun = len(cfg["unswept_variants"])  # generalized-auto, hgrid: one point each
    sweep_runs = cfg["sweep"]["repeats"] * (
        len(cfg["sweep"]["cell_factors"]) + 2 * len(cfg["sweep"]["scales"]) + nun)
    sc = cfg["scene_settings"]
    scene_runs = sc["sweep_repeats"] * (len(sc["cell_factors"]) + 2 * len(sc["scales"]) + nun)
    assert len(sw) == len(POPS) * sweep_runs + len(SCENES) * scene_runs
    assert (sw.groupby(["population", "variant"])["is_optimum"].any()).all()

    s = pd.read_csv(wd / "results/summary.csv")
    assert len(s) == (len(POPS) + len(SCENES)) * len(VARIANTS)
    for col in ["mean_per_min", "sd_per_min", "ratio_to_standard", "normalised_to_row1",
                "paper_per_min", "paper_ratio", "optimum"]:
        assert col in s.columns, col
    assert (s["mean_per_min"] > 0).all()
    # the mean is the mean of the repeats
    for _, r in s.iterrows():
        g = t[(t["population"] == r["population"]) & (t["variant"] == r["variant"])]
        assert math.isclose(r["mean_per_min"], g["collisions_per_minute"].mean(), rel_tol=1e-9)
        if r["variant"] == "hgrid":  # no knob: its setting is the recipe's levels
            assert math.isnan(r["optimum"]) and r["levels"] >= 1
        else:
            assert math.isclose(r["optimum"], g["value"].mean())
    # ratio columns consistent with the rates
    std = s[s["variant"] == "standard"].set_index("population")["mean_per_min"]
    row1 = s[s["population"] == "mono"].set_index("variant")["mean_per_min"]
    for _, r in s.iterrows():
        assert math.isclose(r["ratio_to_standard"], r["mean_per_min"] / std[r["population"]],
                            rel_tol=1e-9)
        assert math.isclose(r["normalised_to_row1"], r["mean_per_min"] / row1[r["variant"]],
                            rel_tol=1e-9)
    # the standard method does more work per collision than the generalized one on rows
    # 2-5 (its cells are as wide as the largest disk).  Judged on the engine's work
    # counters, which are deterministic: a speed comparison of these short smoke runs is
    # a benchmark, not a test (with the vector kernels the standard method's short runs
    # came close enough to flip under load).
    gen = s[(s["method"] == "generalized") & (s["row"] >= 2)]
    assert len(gen) == 12
    work = (t["pair_checks"] / t["collisions"]).groupby([t["population"], t["variant"]]).mean()
    for _, r in gen.iterrows():
        assert work[(r["population"], "standard")] > work[(r["population"], r["variant"])], r["population"]
    # the paper's numbers beside ours
    paper = s[s["variant"] == "generalized-dedup"].set_index("population")
    assert math.isclose(paper.loc["mono+1x50", "paper_ratio"], 57)
    assert math.isclose(paper.loc["mono", "paper_per_min"], 6776000)


@pytest.mark.workflow_e2e
def test_quick_machine_record(quick_run):
    wd, _ = quick_run
    m = json.loads((wd / "results/machine.json").read_text())
    assert m["cpu"]["model"] and m["cpu"]["logical_cores"] >= 1
    b = json.loads((wd / "results/build.json").read_text())["build"]
    for k in ("compiler", "flags", "revision"):
        assert k in b


@pytest.mark.workflow_e2e
def test_quick_rerun_is_a_noop(quick_run):
    wd, _ = quick_run
    p = snakemake(wd, "-n", "--cores", "2", "--configfile", ROOT / "configs" / "quick.yaml")
    assert p.returncode == 0, p.stderr
    assert "Nothing to be done" in p.stdout + p.stderr


@pytest.mark.workflow_e2e
def test_quick_snakemake_report(quick_run):
    wd, _ = quick_run
    out = wd / "report" / "snakemake-report.html"
    p = snakemake(wd, "--cores", "1", "--configfile", ROOT / "configs" / "quick.yaml",
                  "--report", out, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert out.is_file() and out.stat().st_size > 10000


# ---- one report from several configs (README, "The committed report") ------------------------
# The committed report: Table 1, the N-scaling study and "Table 2" merged by Snakemake's multiple
# --configfile into one run of `all`, one report/index.*; the quick versions for the test.
FULL = [ROOT / "configs" / c for c in ("table1.yaml", "scaling.yaml", "dynamic.yaml")]
MERGED_QUICK = [ROOT / "configs" / c for c in ("quick.yaml", "scaling-quick.yaml", "dynamic-quick.yaml")]
SECTIONS_MD = ["## Table 1, side by side", "## Rates against N", "## Table 2"]


def job_counts(p):
    counts = {}
    for line in (p.stdout + p.stderr).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts


def test_merged_dry_run_is_the_union(tmp_path):
    """table1 + scaling + dynamic merged: `all` runs every job of each config alone (the
    states they share once), one report, whose header names the three configs."""
    def dry(*configs):
        p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2", "--configfile", *configs)
        assert p.returncode == 0, p.stdout + p.stderr
        return job_counts(p)

    merged = dry(*FULL)
    alone = [dry(c) for c in FULL]
    for rule in ("sweep_run", "repeat_run", "optimum", "scaling_run", "dynamic_run",
                 "validation_grow", "aggregate_table1", "aggregate_scaling", "aggregate_dynamic"):
        assert merged.get(rule) == sum(a.get(rule, 0) for a in alone), (rule, merged, alone)
    assert merged["render_report"] == 1
    p = snakemake(tmp_path, "-n", "-p", "--cores", "1", "--configfile", *FULL, "--", "report/index.md")
    assert p.returncode == 0, p.stdout + p.stderr
    cmd = [l for l in p.stdout.splitlines() if "render_report.py --templates" in l]
    assert cmd, p.stdout[-3000:]
    for opt in ("--summary", "--scaling", "--table2", "--validation",
                "--config-name 'table1 + scaling + dynamic'"):
        assert opt in cmd[0], (opt, cmd[0][-2000:])


def test_merged_configs_refuse_a_shared_key_set_twice(tmp_path):
    """warmup_factor (like figures, engine, paper) applies to every section of a merged run:
    two files that set it differently are refused by name; --config settles it."""
    other = write_config(tmp_path, "warmup_factor: 0.5\n")
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", FULL[0], FULL[1], other)
    out = p.stdout + p.stderr
    assert p.returncode != 0 and "Invalid configuration" in out, out
    assert "'warmup_factor' is 1 in configs/table1.yaml but 0.5 in" in out, out
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "1", "--configfile", FULL[0], FULL[1],
                  other, "--config", "warmup_factor=0.5")
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.fixture(scope="module")
def merged_run(quick_run, tmp_path_factory):
    """quick + scaling-quick + dynamic-quick merged, in a copy of quick_run's directory: Table 1's
    runs are reused (the merge must not change them), the scaling and Table 2 runs are made and
    the report is rendered again with every section."""
    import shutil

    src, _ = quick_run
    wd = tmp_path_factory.mktemp("merged") / "run"
    shutil.copytree(src, wd, symlinks=True)
    return wd, run_workflow(wd, MERGED_QUICK, "merged quick", timeout=900)


@pytest.mark.workflow_e2e
def test_merged_report_has_every_section(merged_run):
    wd, p = merged_run
    ran = job_counts(p)
    for rule in ("sweep_run", "repeat_run", "optimum", "aggregate_table1"):
        assert rule not in ran, f"the merge reran Table 1's {rule}: {ran}"
    for rule in ("scaling_run", "dynamic_run", "render_report"):
        assert ran.get(rule), (rule, ran)
    md = (wd / "report/index.md").read_text()
    assert "Configuration **quick + scaling-quick + dynamic-quick**" in md, md[:600]
    at = [md.find(s) for s in SECTIONS_MD]
    assert all(i >= 0 for i in at), dict(zip(SECTIONS_MD, at))
    for fig in ("figures/ratios.png", "figures/scaling.png", "figures/dynamic.png"):
        assert f"]({fig})" in md and (wd / "report" / fig).is_file(), fig
    assert "| mono | 4,000 | standard |" in md and "| lognormal | 1,000 | generalized-dedup |" in md
    assert "| coagulation | dynamic | standard |" in md
    assert "up to N = 2,000,000" in md.split("## Rates against N", 1)[1]   # the paper's claim beside ours
    html = (wd / "report/index.html").read_text()
    for anchor in ('id="table1"', 'id="scaling"', 'id="table2"'):
        assert anchor in html, anchor
    for text in (md, html):  # every section, but a smoke test: the notes (on the full report) pointed to
        assert "A smoke test, not measurements." in text and "are in report/notes.md" in text
        assert "Notes by the team" not in text
    p = snakemake(wd, "-n", "--cores", "2", "--configfile", *MERGED_QUICK)
    assert p.returncode == 0 and "Nothing to be done" in p.stdout + p.stderr, (p.stdout + p.stderr)[-2000:]


def test_population_file_keeps_the_area_fraction():
    grow = script_module("population_file").grow

    row = ("name = lognormal\nbox = 220 220\ntemperature_K = 300\n\n"
           "[lognormal]\ncount = 10000\nmedian = 1\nsigma_g = 1.45\nsampling = stratified\n")
    text, total = grow(row, 40000, "lognormal-N40000")
    assert total == 40000
    assert "name = lognormal-N40000" in text
    assert "count = 40000" in text and "sigma_g = 1.45" in text
    box = [l for l in text.splitlines() if l.startswith("box")][0]
    sides = [float(v) for v in box.split("=")[1].split()]
    assert sides == pytest.approx([440.0, 440.0])  # area x 4 for N x 4


# ---- "Table 2" (workflows/dynamic.smk, configs/dynamic*.yaml) -------------------------------
def test_dynamic_dry_run(tmp_path):
    """configs/dynamic.yaml: every process x variant x seed a run with a series, the table,
    the figure and the report; `snakemake dynamic` is the target; each process's engine flags
    (mode dynamic) or none (mode static, energy checked), its checkpoint setting."""
    import yaml

    cfg = yaml.safe_load(open(ROOT / "configs" / "dynamic.yaml"))["dynamic"]
    p = snakemake(tmp_path, "dynamic", "-n", "--quiet", "rules", "--cores", "2",
                  "--configfile", ROOT / "configs" / "dynamic.yaml")
    assert p.returncode == 0, p.stdout + p.stderr
    counts = {}
    for line in (p.stdout + p.stderr).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    assert counts["dynamic_run"] == 2 * len(cfg["variants"]) * len(cfg["seeds"]) == 20
    for rule in ("aggregate_dynamic", "figure_dynamic", "render_report"):
        assert counts.get(rule) == 1, (rule, counts)
    assert counts["generate"] == len(cfg["seeds"])
    # the validation (issue 13 part 3): a growth run per jamming N x seed and two crystal runs,
    # one coagulation run, their start states, the table and the figure
    v = cfg["validation"]
    n_jam = len(v["jamming"]["n"]) * len(v["jamming"]["seeds"])
    assert counts["validation_grow"] == n_jam + 2, counts
    assert counts["validation_state"] == n_jam + 2, counts   # jamming states, the crystal's, the coagulation's
    for rule in ("validation_coagulate", "aggregate_validation", "figure_validation"):
        assert counts.get(rule) == 1, (rule, counts)
    off = tmp_path / "off.yaml"
    off.write_text("dynamic:\n  validation:\n    enabled: false\n")
    p = snakemake(tmp_path, "dynamic", "-n", "--quiet", "rules", "--cores", "2",
                  "--configfile", ROOT / "configs" / "dynamic.yaml", off)
    assert p.returncode == 0 and "validation_grow" not in p.stdout + p.stderr, p.stdout + p.stderr

    def command(target, override):
        """The dry run's shell command with configs/dynamic.yaml and a second config file on top."""
        extra = tmp_path / "override.yaml"
        extra.write_text(override)
        p = snakemake(tmp_path, target, "-n", "-p", "--cores", "1", "--configfile",
                      ROOT / "configs" / "dynamic.yaml", extra)
        assert p.returncode == 0, p.stdout + p.stderr
        return p.stdout + p.stderr

    out = command("results/dynamic/growth/standard/seed3.json",
                  "dynamic:\n  growth:\n    mode: dynamic\n    checkpoint_every: 0\n")
    for word in ("--grow 0.01", "--until-pressure 100", "--observe pressure,series", "--no-energy-check",
                 "--observe-every 50000", "--warmup-factor 0", '--setting \'{"mode": "dynamic"}\''):
        assert word in out, (word, out[-3000:])
    assert "--checkpoint " not in out
    out = command("results/dynamic/growth/standard/seed3.json", "dynamic:\n  growth:\n    mode: static\n")
    assert "--grow" not in out and "--no-energy-check" not in out and '"mode": "static"' in out
    assert "--checkpoint results/checkpoints/dynamic/growth/standard/seed3.ckpt --checkpoint-every" in out
    out = command("results/dynamic/coagulation/generalized-dedup/seed1.json",
                  "dynamic:\n  coagulation:\n    mode: dynamic\n")
    assert "--coagulate --until-disks 1000 --thermostat" in out and "--observe-every 100 " in out
    out = command("results/validation/grow/jam-n4000-seed2.json", "dynamic: {}\n")
    for word in ("bidisperse-n4000-phi0.5-seed2.xyz", "--grow 0.01 --until-pressure 1000", "--dump",
                 "--variant generalized-dedup", "--no-energy-check"):
        assert word in out, (word, out[-3000:])
    out = command("results/validation/coagulation.json", "dynamic: {}\n")
    assert "--coagulate --thermostat --until-disks 2000 --seed 1 --observe frames --observe-every 1800" in out


@pytest.mark.parametrize("override, msg", [
    ("dynamic:\n  validation:\n    jamming:\n      n: [1]\n", "dynamic.validation.jamming.n.0"),
    ("dynamic:\n  validation:\n    coagulation:\n      phi: 0.5\n", "dynamic.validation.coagulation.phi"),
    ("dynamic:\n  validation:\n    crystal:\n      rate: 0.1\n", "dynamic.validation.crystal.rate"),
])
def test_dynamic_validation_config_is_checked_first(override, msg, tmp_path):
    """A bad dynamic.validation key or value fails the dry run before any job, naming the key."""
    extra = tmp_path / "bad.yaml"
    extra.write_text(override)
    p = snakemake(tmp_path, "dynamic", "-n", "--cores", "1", "--configfile", ROOT / "configs" / "dynamic.yaml", extra)
    assert p.returncode != 0 and msg in p.stdout + p.stderr, (p.stdout + p.stderr)[-2000:]


@pytest.mark.workflow_e2e
def test_dynamic_quick_end_to_end(tmp_path):
    """configs/dynamic-quick.yaml for real, both processes checkpointed: growth (--grow 0.05,
    12000 collisions: the disks grow, the standard method rebuilds its grid) and coagulation
    (10^4 -> 9000 disks); runs, series, Table 2, the figure, the report section; a rerun does
    nothing."""
    import pandas as pd

    args = ["dynamic", "--cores", "2", "--configfile", ROOT / "configs" / "dynamic-quick.yaml",
            "--workflow-profile", ROOT / "profiles" / "local"]
    p = snakemake(tmp_path, *args, timeout=900)
    assert p.returncode == 0, "\n".join((p.stdout + p.stderr).splitlines()[-60:])
    runs = pd.read_csv(tmp_path / "results" / "dynamic.csv")
    assert len(runs) == 2 * 2 * 2 and set(runs["process"]) == {"growth", "coagulation"}
    grow, coag = runs[runs["process"] == "growth"], runs[runs["process"] == "coagulation"]
    assert (grow["mode"] == "dynamic").all() and (grow["collisions"] == 12000).all()
    assert (grow["series_rows"] == 12000 // 2000 + 1).all() and (grow["d_max_final"] > grow["d_max_initial"]).all()
    assert (grow[grow["variant"] == "standard"]["grid_rebuilds"] > 0).all()
    assert (coag["mode"] == "dynamic").all() and (coag["merges"] == 1000).all()
    assert (coag["n_disks_final"] == 9000).all() and (coag["d_max_final"] > coag["d_max_initial"]).all()
    # every method merges the same disks at the same collisions (the same run)
    assert coag.groupby("rep")["collisions"].nunique().eq(1).all()
    t2 = pd.read_csv(tmp_path / "results" / "table2.csv")
    assert len(t2) == 4 and (t2["runs"] == 2).all()
    assert (t2[t2["variant"] == "standard"]["cpu_ratio_to_standard"] == 1).all()
    series = pd.read_csv(tmp_path / "results" / "dynamic_series.csv")
    assert (series["rate_cpu"].dropna() > 0).all()
    md = (tmp_path / "report" / "index.md").read_text()
    assert "## Table 2" in md and "Static runs" not in md and "figures/dynamic.png" in md
    assert "| coagulation | dynamic | standard |" in md
    assert (tmp_path / "report" / "figures" / "dynamic.png").exists()
    # the validation, tiny (dynamic-quick's numbers are not the validation): every check has its
    # rows, computed from the runs; the report's subsection, its table and figure
    val = pd.read_csv(tmp_path / "results" / "validation.csv")
    assert {"jam_phi_200", "jam_psi6_200", "crystal_slow", "crystal_fast", "coag_dep_kT0", "coag_T_mono",
            "coag_dep_T", "coag_dep_Tk", "coag_sigma_g"} == set(val["key"])
    phi = val.set_index("key").loc["jam_phi_200", "value"]
    assert 0.8 < phi < 0.86, phi
    vs = pd.read_csv(tmp_path / "results" / "validation_series.csv")
    assert len(vs) >= 5 and vs["N"].iloc[-1] == 500 and (vs["dep_kT0"].iloc[-1] > 0)
    assert "### Validation" in md and "figures/validation.png" in md and "phi_J = 0.842" in md
    assert (tmp_path / "report" / "figures" / "validation.png").exists()
    assert not list((tmp_path / "results" / "checkpoints").rglob("*.ckpt"))   # removed when complete
    p = snakemake(tmp_path, *args, "-n")
    assert "Nothing to be done" in p.stdout + p.stderr


def test_methods_conclusion_is_computed_from_the_numbers():
    """hdmdpy.methods (issue 12): winner, margin and the work counters that explain it
    come from summary.csv's numbers; change a rate and the conclusion changes."""
    import pandas as pd

    from hdmdpy.methods import conclusion, side_by_side

    def row(pop, variant, rate, checks, events=3.0, crossings=2.0, value=1.0, knob="scale", r=None):
        return {"population": pop, "row": r, "variant": variant, "mean_per_min": rate,
                "mean_per_cpu_min": rate, "optimum": value, "knob": knob,
                "events_per_collision": events, "crossings_per_collision": crossings,
                "pair_checks_per_collision": checks, "area_fraction": 0.45}

    s = pd.DataFrame([
        row("mono", "standard", 50e6, 9.0, value=1, knob="cell_factor", r=1),
        row("mono", "generalized-dedup", 60e6, 6.5, r=1),
        row("mono", "generalized-auto", 57e6, 9.0, value=0.77, r=1),
        row("scene-x", "standard", 1e6, 900.0, knob="cell_factor"),
        row("scene-x", "generalized-dedup", 20e6, 30.0, value=0.5),
        row("scene-x", "generalized-auto", 10e6, 12.0, value=1.2),
        row("scene-x", "hgrid", 30e6, 15.0, knob=float("nan"), value=float("nan")),
    ])
    e = {x["population"]: x for x in side_by_side(s)}
    assert e["mono"]["winner"]["variant"] == "generalized-dedup"
    assert math.isclose(e["mono"]["margin"], 60 / 57)
    assert math.isclose(e["mono"]["auto_over_swept"], 57 / 60)
    assert e["scene-x"]["winner"]["variant"] == "hgrid" and math.isclose(e["scene-x"]["margin"], 1.5)
    text = "\n".join(conclusion(s))
    assert "hgrid wins, 1.50x the runner-up generalized (swept s)" in text
    assert "fewer pair checks (15 against 30 per collision)" in text
    assert "1 of 2 times within 10 %" in text and "scene-x at 0.50" in text
    s.loc[s["variant"] == "hgrid", "mean_per_cpu_min"] = 5e6
    assert "generalized (swept s) at scale = 0.5 wins" in "\n".join(conclusion(s))
    # a margin inside the repeats' spread is said to be one (mono: 60 against 57, x1.05)
    assert "not a clear winner" not in "\n".join(conclusion(s))
    s["rel_sd"] = 0.08
    text = "\n".join(conclusion(s))
    assert "1.05x the runner-up generalized (auto s) (a margin within the repeats' spread of 8 %" in text, text
    assert "scene-x (area fraction 0.45): generalized (swept s) at scale = 0.5 wins, 2.00x" in text


def test_report_quotes_the_notes_only_with_every_section(tmp_path):
    """report/notes.md is about the full report (Table 1 + N scaling + Table 2): another
    report gets one line that says where the notes are, not their numbers."""
    rr = script_module("render_report")
    (tmp_path / "report").mkdir()
    notes = tmp_path / "report" / "notes.md"
    notes.write_text("# Notes by the team\n\n* row 2's ratio is 57.3\n")
    assert "57.3" in rr.notes_markdown(str(notes), True, str(tmp_path))
    line = rr.notes_markdown(str(notes), False, str(tmp_path))
    assert "57.3" not in line and "are in report/notes.md" in line and "\n" not in line
    assert rr.notes_markdown(str(tmp_path / "none.md"), True, str(tmp_path)) == ""


def test_every_variant_table_names_hgrids_levels():
    """hgrid has no knob (knob and optimum NaN in summary.csv): the report's every-variant
    table shows its levels, as the methods side by side does, never 'nan'."""
    import pandas as pd

    rr = script_module("render_report")
    base = {"population": "mono", "row": 1, "in_table1": False, "repeats": 2,
            "collisions_per_run": 1000, "mean_per_min": 6e7, "sd_per_min": 1e6, "rel_sd": 0.01,
            "mean_per_sec": 1e6, "mean_per_cpu_min": 6e7, "ratio_to_standard_cpu": 1.0,
            "pair_checks_per_collision": 6.0, "events_per_collision": 3.0,
            "crossings_per_collision": 2.0, "peak_rss_bytes": 4e6, "cells_per_side": 100,
            "area_fraction": 0.159, "levels": float("nan")}
    s = pd.DataFrame([
        {**base, "variant": "standard", "method": "standard", "knob": "cell_factor", "optimum": 1.5},
        {**base, "variant": "hgrid", "method": "hgrid", "knob": float("nan"),
         "optimum": float("nan"), "levels": 3.0},
        {**base, "population": "scene-x", "row": float("nan"), "variant": "hgrid", "method": "hgrid", "knob": float("nan"), "optimum": float("nan")},
    ])
    _, variants, _ = rr.table1_context(s, None)
    shown = [f"{v['knob']} {v['optimum']}" for v in variants]
    assert shown == ["cell_factor 1.5", "levels 3", " –"], shown
    methods = {(m["population"], m["method"]): m["knob"] for m in rr.methods_context(s, "dedup")}
    assert methods[("mono", "hgrid")] == "levels 3"


def test_reproduce_ends_with_table1s_ratios(tmp_path):
    """make reproduce ends by printing Table 1's ratios from the report it rendered
    (`make table1-summary`): the paper's, ours and their quotient a row, from the report's
    own table; a report without Table 1 (another config, or none yet) prints nothing."""
    head = "| row | population | paper std | paper gen | paper ratio | ours std | ours gen | ours ratio | ratio / paper's | opt. s |"
    md = "\n".join(["# r", "", "## Table 1, side by side", "", "text", "", head,
                    "|---:|:---|---:|---:|---:|---:|---:|---:|---:|---:|",
                    "| 2 | mono+1x50 | 0.11 | 6.293 | 57 | 0.86 ± 0.09 | 51.4 ± 9 | **59.9 ± 13** | 1.05 | 0.5 |",
                    "", "### Rates normalised to row 1", "", "| 1 | mono | 1 | 1 | 1 | 1 | 1 | 1 | 1 | 1 |", ""])
    (tmp_path / "index.md").write_text(md)
    run = lambda d: subprocess.run(["make", "-s", "-C", str(ROOT), "table1-summary", f"REPORT_DIR={d}"],
                                   capture_output=True, text=True, check=True).stdout
    lines = [ln.split() for ln in run(tmp_path).splitlines() if ln.strip()]
    assert lines[1] == ["row", "population", "paper", "ratio", "ours", "ratio", "ratio", "/", "paper's"], lines
    assert lines[2] == ["2", "mono+1x50", "57", "59.9", "±", "13", "1.05"], lines
    assert len(lines) == 3, "the section ends at its first subsection"
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "index.md").write_text("# r\n\n## Rates against N\n\n| 1 | 2 |\n")
    assert run(tmp_path / "other") == "" and run(tmp_path / "missing") == ""


def test_reproduce_refuses_a_missing_or_broken_config_file(tmp_path):
    """make reproduce names a CONFIG file that is not there, or not YAML (with its line),
    in one line before Snakemake starts, and exits 2 with nothing written."""
    run = lambda c: subprocess.run(["make", "-s", "-C", str(ROOT), "reproduce", f"CONFIG={c}",
                                    f"REPORT_DIR={tmp_path / 'report'}"], capture_output=True, text=True)
    p = run(tmp_path / "none.yaml")
    assert p.returncode == 2, p.stdout + p.stderr
    assert f"CONFIG file '{tmp_path / 'none.yaml'}' does not exist" in p.stderr and "table1.yaml" in p.stderr
    assert "Traceback" not in p.stdout + p.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("table1:\n  sweep: [1, 2\n")
    p = run(bad)
    assert p.returncode == 2, p.stdout + p.stderr
    assert f"CONFIG file '{bad}' is not valid YAML" in p.stderr and "line 2" in p.stderr, p.stderr
    assert not (tmp_path / "report").exists()


def test_table1_carries_the_shared_cores_caveat(tmp_path):
    """When repeat runs were timed on shared cores, Table 1 says so beside it (both
    templates) and the findings say it once; with every run on its own core, neither."""
    import jinja2
    import pandas as pd

    rr = script_module("render_report")
    busy = pd.DataFrame({"cpu_fraction": [0.99, 0.6, 0.38, 0.95], "stopped_by_wall_limit": False,
                         "kT_kinetic": float("nan")})
    sh = rr.shared_cores(busy)
    assert sh == {"busy": 2, "total": 4, "lowest": "38%", "mostly": True}
    few = rr.shared_cores(pd.DataFrame({"cpu_fraction": [0.99] * 29 + [0.71]}))
    assert few == {"busy": 1, "total": 30, "lowest": "71%", "mostly": False}
    assert rr.shared_cores(busy.assign(cpu_fraction=0.95)) is None
    assert rr.shared_cores(busy.drop(columns="cpu_fraction")) is None
    tpl = ROOT / "report" / "templates"
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(tpl)), undefined=jinja2.Undefined)
    for name in ("report.md.j2", "report.html.j2"):
        src = (tpl / name).read_text()
        i = src.index("{% if shared and not shared.mostly %}")
        j = src.index("{% endif %}", i) + len("{% endif %}")
        piece = env.from_string(src[i:j])
        text = piece.render(shared=sh)
        assert "Timed on shared cores" in text and "2 of 4 repeat runs" in text and "lowest 38%" in text, text
        assert "TIMING=1" in text
        assert piece.render(shared=None).strip() == ""
        quiet = piece.render(shared=few)
        assert "Nearly every run on a core of its own" in quiet and "29 of 30" in quiet and "lowest 71%" in quiet
        assert "TIMING=1" not in quiet and "Timed on shared cores" not in quiet
        if name == "report.md.j2":
            caveat, quiet_md = text, quiet
    # and the console's summary at the end of make reproduce repeats it
    md = tmp_path / "index.md"
    md.write_text("# r\n\n## Table 1, side by side\n\n| 1 | mono | 1 | 1 | 1 | 1 | 1 | **1 ± 0** | 1 | 1 |\n\n"
                  + caveat + "\n### Rates normalised to row 1\n")
    out = subprocess.run(["make", "-s", "-C", str(ROOT), "table1-summary", f"REPORT_DIR={tmp_path}"],
                         capture_output=True, text=True, check=True).stdout
    assert "  Timed on shared cores. 2 of 4 repeat runs" in out and "**" not in out, out
    md.write_text(md.read_text().replace(caveat, quiet_md))
    out = subprocess.run(["make", "-s", "-C", str(ROOT), "table1-summary", f"REPORT_DIR={tmp_path}"],
                         capture_output=True, text=True, check=True).stdout
    assert "  Nearly every run on a core of its own. 29 of 30" in out, out
    # the findings repeat only a caveat that matters
    empty = pd.DataFrame({"population": ["mono"], "row": [1], "method": ["generalized"], "variant": ["generalized"],
                          "in_table1": [False], "rel_sd": [0.0], "area_fraction": [0.2]})
    said = lambda t1: [f for f in rr.findings(empty, None, t1) if "of a core" in f]
    assert len(said(busy)) == 1 and "TIMING=1" in said(busy)[0]
    quiet_t1 = pd.DataFrame({"cpu_fraction": [0.99] * 29 + [0.71], "stopped_by_wall_limit": False,
                             "kT_kinetic": float("nan")})
    assert said(quiet_t1) == []
    # and the spreads' advice: timing=1 where the runs shared cores, the host's tenants where not
    spread = empty.assign(rel_sd=0.1)
    tip = lambda t1: [f for f in rr.findings(spread, None, t1) if f.startswith("Spread")][0]
    assert "timing=1" in tip(busy) and "timing=1" in tip(None)
    assert "timing=1" not in tip(quiet_t1) and "other tenants" in tip(quiet_t1)


def test_findings_name_the_baselines_disagreement_with_the_paper():
    """The findings compare the standard method's rate / row 1 with the paper's too:
    a baseline off by more than x1.5 moves that row's ratio the other way."""
    import pandas as pd

    rr = script_module("render_report")

    def row(r, pop, method, norm, paper_norm):
        return {"population": pop, "row": r, "method": method, "variant": method, "in_table1": True,
                "normalised_to_row1": norm, "paper_normalised_to_row1": paper_norm,
                "ratio_over_paper_ratio": 1.0, "ratio_to_standard": 2.0, "paper_ratio": 2.0,
                "rel_sd": 0.0, "area_fraction": 0.2}

    s = pd.DataFrame([row(1, "mono", "standard", 1.0, 1.0), row(1, "mono", "generalized", 1.0, 1.0),
                      row(5, "lognormal", "standard", 0.321, 0.118), row(5, "lognormal", "generalized", 1.0, 0.65),
                      row(3, "mono+30lin", "standard", 0.060, 0.054), row(3, "mono+30lin", "generalized", 0.9, 0.92)])
    text = "\n".join(rr.findings(s, None, None))
    assert "Row 5 (lognormal), standard: rate / row 1 = 0.321 against the paper's 0.118 (2.7x)" in text, text
    assert "relatively faster" in text
    assert "mono+30lin), standard" not in text  # within x1.5 of the paper's
    # the spreads: counted, their median, the largest five named (not forty in a row)
    s["rel_sd"] = [0.02, 0.3, 0.05, 0.04, 0.2, 0.1]
    text = "\n".join(rr.findings(s, None, None))
    assert ("Spread above the paper's 1 % in 6 of 6 variants (median 7.5 %); the largest: mono generalized (30 %), "
            "mono+30lin standard (20 %), mono+30lin generalized (10 %), lognormal standard (5 %), "
            "lognormal generalized (4 %).") in text, text


def test_multiplicity_table_says_where_both_policies_did_the_same_work(tmp_path):
    """The multiplicity table gives the CPU-time ratio beside the wall-clock one, and names
    the populations whose two policies did the same pair checks (within 1 %), whose ratio is
    then the timing's spread; the initial states' table names a scene without its file's
    .pop suffix."""
    import pandas as pd

    rr = script_module("render_report")
    base = {"row": 1, "in_table1": False, "repeats": 5, "collisions_per_run": 1000, "sd_per_min": 1e6,
            "rel_sd": 0.05, "mean_per_sec": 1e6, "ratio_to_standard_cpu": 1.0,
            "events_per_collision": 3.0, "crossings_per_collision": 2.0, "peak_rss_bytes": 4e6,
            "cells_per_side": 100, "area_fraction": 0.2, "levels": float("nan"), "method": "generalized",
            "knob": "scale", "optimum": 1.0}
    s = pd.DataFrame([
        {**base, "population": "mono", "variant": "generalized-dedup", "mean_per_min": 60e6,
         "mean_per_cpu_min": 62e6, "pair_checks_per_collision": 15.0},
        {**base, "population": "mono", "variant": "generalized-recheck", "mean_per_min": 51e6,
         "mean_per_cpu_min": 61e6, "pair_checks_per_collision": 15.05},
        {**base, "population": "lognormal", "row": 5, "variant": "generalized-dedup", "mean_per_min": 50e6,
         "mean_per_cpu_min": 50e6, "pair_checks_per_collision": 22.1},
        {**base, "population": "lognormal", "row": 5, "variant": "generalized-recheck", "mean_per_min": 45e6,
         "mean_per_cpu_min": 40e6, "pair_checks_per_collision": 31.8},
    ])
    _, _, mult = rr.table1_context(s, None)
    by = {m["population"]: m for m in mult}
    assert by["mono"]["same_work"] and not by["lognormal"]["same_work"]
    assert by["mono"]["ratio"] == "0.85" and by["mono"]["ratio_cpu"] == "0.984", by["mono"]
    note = rr.same_work_note(mult)
    assert "in 1 of 2 populations: mono (0.85)" in note and "lognormal" not in note, note
    assert rr.same_work_note([m for m in mult if not m["same_work"]]) == ""
    # a scene's generation report names its .pop file
    gen = []
    for i, pop in enumerate(("scene-x.pop", "mono")):
        p = tmp_path / f"g{i}.json"
        p.write_text(json.dumps({"population": pop, "n": 10, "area_fraction": 0.2, "seconds": 0.1,
                                 "placement": "insertion", "seed": 1}))
        gen.append(str(p))
    names = [r["population"] for r in rr.generation_context(gen)]
    assert names == ["mono", "scene-x"], names
