"""The speed-against-accuracy study (the root Snakefile's `tradeoff` section, rules in
workflows/tradeoff.smk, docs/TRADEOFF.md): dry runs of both configs and of a config with
Table 1 and the study together, the schema naming a bad key, the event-log comparison on
made-up logs, and the quick config end to end in a temporary folder (under a minute)."""
import csv
import os
import pathlib
import subprocess
import sys

import pytest

from conftest import script_module

ROOT = pathlib.Path(__file__).resolve().parent.parent
SNAKEFILE = ROOT / "Snakefile"

tradeoff_compare = script_module("tradeoff_compare")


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


def job_counts(out):
    counts = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts


@pytest.mark.parametrize("config", ["tradeoff.yaml", "tradeoff-quick.yaml"])
def test_dry_run(config, tmp_path):
    import yaml

    cfg = yaml.safe_load(open(ROOT / "configs" / config))["tradeoff"]
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2", "--configfile", ROOT / "configs" / config)
    assert p.returncode == 0, p.stdout + p.stderr
    c = job_counts(p.stdout + p.stderr)
    g = cfg["grid"]
    nscene = len(cfg["scenes"])
    settings = len(g["precision"]) * len(g["root"]) * len(g["reset_every"]) + len(cfg["variations"])
    assert c["tradeoff_long"] == nscene * settings
    assert c["tradeoff_sequence"] == nscene * settings
    assert c["tradeoff_compare"] == nscene * settings
    assert c["tradeoff_speed"] == nscene * settings * cfg.get("speed", {}).get("repeats", 3)
    assert c["tradeoff_allpairs"] == nscene
    assert c["tradeoff_observe"] == 8 * cfg["observe_cost"]["repeats"]
    # one engine build (all precisions) and the workflow's own `generate` for the start states
    for rule in ("build_engine", "tradeoff_aggregate", "tradeoff_report"):
        assert c[rule] == 1, rule
    assert c["generate"] == nscene
    for rule in ("sweep_run", "render_report", "tradeoff_build", "tradeoff_generate"):
        assert rule not in c, rule


def test_study_beside_table1(tmp_path):
    """One config may hold Table 1 and the study: one engine build serves both, and a scene
    of a Table 1 population shares its start state with Table 1."""
    cfg = tmp_path / "both.yaml"
    cfg.write_text((ROOT / "configs" / "quick.yaml").read_text() + "\ntradeoff:\n"
                   "  scenes: {mono: {population: mono, seed: 1}}\n")
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2", "--configfile", cfg)
    assert p.returncode == 0, p.stdout + p.stderr
    c = job_counts(p.stdout + p.stderr)
    assert c["build_engine"] == 1 and c["render_report"] == 1 and c["tradeoff_report"] == 1
    plain = job_counts(snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2", "--configfile",
                                 ROOT / "configs" / "quick.yaml").stdout)
    assert c["generate"] == plain["generate"]  # mono seed 1 is made once


def test_make_tradeoff_target():
    text = (ROOT / "Makefile").read_text()
    assert "tradeoff:" in text and "configs/tradeoff.yaml" in text


def test_bad_key_is_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "configs" / "tradeoff-quick.yaml").read_text().replace("  grid:", "  gird:\n    x: 1\n  grid:"))
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", bad)
    assert p.returncode != 0
    assert "gird" in p.stdout + p.stderr


# ---- the comparison on made-up logs --------------------------------------------------
def logs(events):
    t = [e[0] for e in events]
    return t, [e[1] for e in events], [e[2] for e in events]


def test_compare_identical():
    ev = [(0.1 * k, k % 7, k % 7 + 1) for k in range(1, 500)]
    out = tradeoff_compare.compare(logs(ev), logs(ev), tol=1e-3, window=20)
    assert out["identical_prefix"] == out["agree_collisions"] == 499
    assert out["agree_censored"] and out["out_of_order"] == 0 and out["missed"] == 0 and out["extra"] == 0


def test_compare_swap_and_miss():
    ref = [(0.1 * k, k, k + 1000) for k in range(1, 500)]
    test = list(ref)
    test[10], test[11] = (ref[11][0] + 1e-9, *ref[11][1:]), (ref[10][0], *ref[10][1:])  # swapped
    del test[200]  # a collision the test run missed
    out = tradeoff_compare.compare(logs(ref), logs(test), tol=1e-6, window=20)
    assert out["identical_prefix"] == 10
    assert out["out_of_order"] == 1
    assert out["agree_collisions"] == 200
    assert out["missed"] == 1 and out["extra"] == 0 and out["diverged_censored"]


def test_compare_divergence():
    ref = [(0.1 * k, k, k + 1000) for k in range(1, 500)]
    test = ref[:300] + [(0.1 * k, k, k + 2000) for k in range(300, 500)]
    out = tradeoff_compare.compare(logs(ref), logs(test), tol=1e-6, window=20)
    assert out["agree_collisions"] == 300 and out["diverged_at"] == 300 and not out["diverged_censored"]


# ---- end to end --------------------------------------------------------------------
def test_quick_study_end_to_end(tmp_path):
    p = snakemake(tmp_path, "--cores", "2", "--quiet", "rules", "--configfile",
                  ROOT / "configs" / "tradeoff-quick.yaml", timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    for f in ("report/tradeoff.md", "report/tradeoff.html", "report/tradeoff/tradeoff.png",
              "report/tradeoff/observe_cost.png", "results/tradeoff/tradeoff.csv",
              "results/tradeoff/observe_cost.csv", "results/tradeoff/scenes.csv"):
        assert (tmp_path / f).stat().st_size > 0, f
    rows = {r["setting"]: r for r in csv.DictReader(open(tmp_path / "results/tradeoff/tradeoff.csv"))}
    assert len(rows) == 14
    ref = rows["longdouble-stable-r0"]
    assert ref["agree_censored"] == "True" and ref["failed"] == "False"
    for name, r in rows.items():
        assert r["failed"] == "False", (name, r["error"])
        assert float(r["rate_cpu"]) > 0
    # float is measurably worse than double; double no worse than 1e-9 anywhere
    assert float(rows["float-stable-r0"]["worst_error"]) > 100 * float(rows["double-stable-r0"]["worst_error"])
    assert float(rows["double-stable-r0"]["worst_error"]) < 1e-9
    scenes = list(csv.DictReader(open(tmp_path / "results/tradeoff/scenes.csv")))
    assert scenes[0]["allpairs_identical"] == "True"
    obs = {r["observable"]: r for r in csv.DictReader(open(tmp_path / "results/tradeoff/observe_cost.csv"))}
    assert set(obs) == {"none", "pressure", "velocity", "gr", "overlap", "frames-xyz", "frames-gsd", "events"}
    md = (tmp_path / "report/tradeoff.md").read_text()
    assert "## What to do" in md and "Pareto" not in md.split("## What to do")[0]
    assert "![accuracy against speed](tradeoff/tradeoff.png)" in md
    html = (tmp_path / "report/tradeoff.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html
    # the observable runs deleted their (large) files
    assert not list((tmp_path / "results/tradeoff/observe").glob("*_files*"))
