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


def scene_counts(cfg, sc):
    """(settings, speed repeats, sequence runs?, allpairs run?) of one scene, its overrides
    applied; the baseline and reference lie inside every grid of these configs."""
    s = cfg["scenes"][sc]
    g = s.get("grid")
    if g:  # a scene's own grid: the knobs it leaves out take the baseline's single value
        n = len(g.get("precision", [0])) * len(g.get("root", [0])) * len(g.get("reset_every", [0]))
    else:
        g = cfg["grid"]
        n = len(g["precision"]) * len(g["root"]) * len(g["reset_every"])
    n += len(s.get("variations", cfg["variations"]))
    col = s.get("collisions", {})
    reps = s.get("speed", {}).get("repeats", cfg.get("speed", {}).get("repeats", 3))
    return n, reps, col.get("sequence", 1) > 0, col.get("allpairs", 1) > 0


def dry_run_counts(tmp_path, config):
    p = snakemake(tmp_path, "-n", "--quiet", "rules", "--cores", "2", "--configfile", config)
    assert p.returncode == 0, p.stdout + p.stderr
    return job_counts(p.stdout + p.stderr)


def check_counts(c, cfg):
    per = [scene_counts(cfg, sc) for sc in cfg["scenes"]]
    assert c["tradeoff_long"] == sum(n for n, _, _, _ in per)
    # every setting's sequence run for the comparison; for the all-pairs check alone, the reference's
    assert c.get("tradeoff_sequence", 0) == sum(n if seq else int(ap) for n, _, seq, ap in per)
    assert c.get("tradeoff_compare", 0) == sum(n for n, _, seq, _ in per if seq)
    assert c["tradeoff_speed"] == sum(n * r for n, r, _, _ in per)
    assert c.get("tradeoff_allpairs", 0) == sum(1 for *_, ap in per if ap)
    assert c["tradeoff_observe"] == 8 * cfg["observe_cost"]["repeats"]


@pytest.mark.parametrize("config", ["tradeoff.yaml", "tradeoff-quick.yaml"])
def test_dry_run(config, tmp_path):
    import yaml

    cfg = yaml.safe_load(open(ROOT / "configs" / config))["tradeoff"]
    c = dry_run_counts(tmp_path, ROOT / "configs" / config)
    check_counts(c, cfg)
    # one engine build (all precisions) and the workflow's own `generate` for the start states
    for rule in ("build_engine", "tradeoff_aggregate", "tradeoff_report"):
        assert c[rule] == 1, rule
    assert c["generate"] == len(cfg["scenes"])
    for rule in ("sweep_run", "render_report", "tradeoff_build", "tradeoff_generate"):
        assert rule not in c, rule


def test_scene_overrides_restrict_the_runs(tmp_path):
    """A scene's grid / variations / speed / collisions overrides (the 2 x 10^6 scene of
    tradeoff.yaml): only its settings run, allpairs 0 and sequence 0 run nothing."""
    import yaml

    full = yaml.safe_load(open(ROOT / "configs" / "tradeoff.yaml"))["tradeoff"]
    big = full["scenes"]["mono2m"]
    assert big["grid"] == {"precision": ["double", "float", "longdouble"]} and big["variations"] == []
    assert big["collisions"]["allpairs"] == 0
    cfg = yaml.safe_load(open(ROOT / "configs" / "tradeoff-quick.yaml"))
    t = cfg["tradeoff"]
    t["scenes"]["tiny-mono"].update(speed={"repeats": 2}, grid={"precision": ["double", "longdouble"]},
                                    collisions={"long": 1000, "sequence": 0, "allpairs": 0})
    f = tmp_path / "over.yaml"
    f.write_text(yaml.safe_dump(cfg))
    c = dry_run_counts(tmp_path, f)
    assert scene_counts(t, "tiny-mono") == (2, 2, False, False)
    check_counts(c, t)
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", f, "-p")
    out = p.stdout + p.stderr
    assert "runs/tiny-mono/double-textbook-r0" not in out and "runs/tiny-mono/allpairs" not in out
    assert "runs/tiny-mono/float-stable-r0" not in out and "runs/tiny-mono/double-stable-r0/compare" not in out
    assert "runs/small/double-textbook-r0/long.json" in out  # the other scene keeps the study's grid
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


def test_merged_configs_name_every_file(tmp_path):
    """With several --configfile, the study's report names every merged file (as the main
    report does, common.smk CONFIG_NAME), not only the last file's `name`."""
    extra = tmp_path / "study.yaml"
    extra.write_text("name: study\ntradeoff:\n  scenes: {mono: {population: mono, seed: 1}}\n")
    p = snakemake(tmp_path, "-n", "-p", "--cores", "1", "--configfile", ROOT / "configs" / "quick.yaml", extra)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    cmd = [ln for ln in out.splitlines() if "render_report.py tradeoff" in ln]
    assert cmd and "--config-name 'quick + study'" in cmd[0], cmd


def test_make_tradeoff_target():
    text = (ROOT / "Makefile").read_text()
    assert "tradeoff:" in text and "configs/tradeoff.yaml" in text


def test_bad_key_is_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "configs" / "tradeoff-quick.yaml").read_text().replace("\n  grid:", "\n  gird:\n    x: 1\n  grid:"))
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", bad)
    assert p.returncode != 0
    assert "gird" in p.stdout + p.stderr


@pytest.mark.parametrize("key, value, named", [
    ("grid", {"precisoin": ["float"]}, "precisoin"),          # a misspelt knob in a scene's grid
    ("grid", {"precision": ["half"]}, "half"),                 # an unknown precision
    ("alpairs", 0, "alpairs"),                                 # a misspelt scene key
    ("speed", {"repeat": 2}, "repeat"),
    ("variations", [{"queue": "fibonacci"}], "fibonacci"),
    ("collisions", {"long": 0}, "minimum of 1"),               # only sequence and allpairs may be 0
    ("collisions", {"allpairs": -1}, "minimum of 0"),
])
def test_bad_scene_override_is_named(tmp_path, key, value, named):
    import yaml

    cfg = yaml.safe_load(open(ROOT / "configs" / "tradeoff-quick.yaml"))
    cfg["tradeoff"]["scenes"]["tiny-mono"][key] = value
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    p = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", bad)
    out = p.stdout + p.stderr
    assert p.returncode != 0, out[-2000:]
    assert named in out, out[-2000:]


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
    table = list(csv.DictReader(open(tmp_path / "results/tradeoff/tradeoff.csv")))
    rows = {r["setting"]: r for r in table if r["scene"] == "small"}
    assert len(rows) == 14
    ref = rows["longdouble-stable-r0"]
    assert ref["agree_censored"] == "True" and ref["failed"] == "False"
    for name, r in rows.items():
        assert r["failed"] == "False", (name, r["error"])
        assert float(r["rate_cpu"]) > 0
    # float is measurably worse than double; double no worse than 1e-9 anywhere
    assert float(rows["float-stable-r0"]["worst_error"]) > 100 * float(rows["double-stable-r0"]["worst_error"])
    assert float(rows["double-stable-r0"]["worst_error"]) < 1e-9
    scenes = {r["scene"]: r for r in csv.DictReader(open(tmp_path / "results/tradeoff/scenes.csv"))}
    assert scenes["small"]["allpairs_identical"] == "True" and scenes["small"]["allpairs_run"] == "True"
    # the overridden scene (tradeoff.yaml's 2 x 10^6 scene in small): three precisions, no
    # all-pairs check (not run, not failed), the sequence comparison kept
    tiny = {r["setting"]: r for r in table if r["scene"] == "tiny-mono"}
    assert set(tiny) == {"double-stable-r0", "float-stable-r0", "longdouble-stable-r0"}
    assert scenes["tiny-mono"]["allpairs_run"] == "False" and scenes["tiny-mono"]["allpairs_identical"] == ""
    assert not (tmp_path / "results/tradeoff/runs/tiny-mono/allpairs").exists()
    for name, r in tiny.items():
        assert r["failed"] == "False" and r["sequence_run"] == "True", (name, r["error"])
        assert float(r["rate_cpu"]) > 0 and 100 < float(r["bytes_per_disk"]) < 1e6, name
        assert r["agree_collisions"] != "" and float(r["speed_repeats"]) == 1
    assert tiny["longdouble-stable-r0"]["agree_censored"] == "True"
    assert float(tiny["float-stable-r0"]["worst_error"]) > 100 * float(tiny["double-stable-r0"]["worst_error"])
    obs = {r["observable"]: r for r in csv.DictReader(open(tmp_path / "results/tradeoff/observe_cost.csv"))}
    assert set(obs) == {"none", "pressure", "velocity", "gr", "overlap", "frames-xyz", "frames-gsd", "events"}
    md = (tmp_path / "report/tradeoff.md").read_text()
    assert "## What to do" in md and "Pareto" not in md.split("## What to do")[0]
    assert "![accuracy against speed](tradeoff/tradeoff.png)" in md
    sec = md.split("### tiny-mono")[1].split("###")[0].split("## What each")[0]
    assert "all-pairs check: not run (collisions.allpairs = 0" in sec and "DIFFERENT" not in sec
    assert sum(line.startswith("| float-stable-r0 |") for line in sec.splitlines()) == 1
    assert "bytes/disk" in sec
    assert "Not checked against `allpairs`" in md and "all-pairs check failed" not in md
    html = (tmp_path / "report/tradeoff.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html
    # the observable runs deleted their (large) files
    assert not list((tmp_path / "results/tradeoff/observe").glob("*_files*"))
