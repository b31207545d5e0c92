"""The workflow's failure paths (issue 14): what happens when a timed run goes wrong.

Policy (README, "The workflow"): an engine error or a failed physics check (an overlap
above 1e-9 or a relative energy drift above 1e-6 in the engine's summary) is the same
thing to the workflow.  In the sweep (`run_engine.py --allow-failure`) the point is
recorded as failed, named in the sweep table and the report, and left out of the optimum
choice; a repeat or a scaling run that fails stops the workflow (the job fails, no summary
is left behind).

run_engine.py is tested against a stand-in engine that writes whatever summary the test
asks for; the workflow itself against a wrapper around the real engine that refuses
chosen runs.
"""
import json
import os
import pathlib
import stat
import subprocess
import sys

import pytest

from conftest import ROOT, script_module

RUN_ENGINE = ROOT / "workflows" / "scripts" / "run_engine.py"

FAKE_ENGINE = """#!{python}
# Stand-in for `hdmd run`: exit status and summary keys from the environment.
import json, os, sys
a = sys.argv[1:]
status = int(os.environ.get("FAKE_STATUS", "0"))
if status:
    print("hdmd run: deliberate failure for the test", file=sys.stderr)
    sys.exit(status)
s = {{"n": 4, "collisions": 100, "collisions_per_minute": 6000.0, "collisions_per_second": 100.0,
     "wall_seconds": 1.0, "cpu_seconds": 1.0, "max_overlap": 0.0, "energy_drift_rel": 1e-14}}
s.update(json.loads(os.environ.get("FAKE_SUMMARY", "{{}}")))
with open(a[a.index("--summary") + 1], "w") as f:
    json.dump(s, f)
"""

STATE = """4
Lattice="10 0 0 0 10 0 0 0 1" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=0
0 1 1 0 1 0 0 0.5 1
1 3 3 0 0 1 0 0.5 1
2 5 5 0 -1 0 0 0.5 1
3 7 7 0 0 -1 0 0.5 1
"""


@pytest.fixture
def fake(tmp_path):
    exe = tmp_path / "fake-hdmd"
    exe.write_text(FAKE_ENGINE.format(python=sys.executable))
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    state = tmp_path / "s.xyz"
    state.write_text(STATE)
    return exe, state


def run_engine(tmp_path, fake, *extra, status=0, summary=None):
    exe, state = fake
    env = dict(os.environ, FAKE_STATUS=str(status), FAKE_SUMMARY=json.dumps(summary or {}))
    out = tmp_path / "run.json"
    p = subprocess.run([sys.executable, str(RUN_ENGINE), "--engine", str(exe), "--state", str(state),
                        "--variant", "generalized-dedup", "--value", "1", "--collisions", "100",
                        "--phase", "repeat", "--population", "mono", "--rep", "1",
                        "--summary", str(out), "--log", str(tmp_path / "run.log"), *extra],
                       capture_output=True, text=True, env=env, timeout=60)
    return p, out


def test_sound_run_is_recorded(tmp_path, fake):
    p, out = run_engine(tmp_path, fake)
    assert p.returncode == 0, p.stderr
    s = json.loads(out.read_text())
    assert not s.get("failed") and s["workflow"]["problems"] == []
    assert "coll/s" in p.stdout


@pytest.mark.parametrize("summary, needle", [
    ({"max_overlap": 1e-6}, "max_overlap"),
    ({"energy_drift_rel": -3e-5}, "energy_drift_rel"),
    ({"collisions_per_minute": 0}, "collisions_per_minute"),
])
def test_failed_physics_check_fails_the_job(tmp_path, fake, summary, needle):
    """A repeat (no --allow-failure) whose summary shows an overlap or a drift fails, names
    the check, and leaves no summary for the tables to pick up."""
    p, out = run_engine(tmp_path, fake, summary=summary)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "physics check failed" in p.stderr and needle in p.stderr
    assert not out.exists()
    assert not list(tmp_path.glob("run.json*")), list(tmp_path.iterdir())


@pytest.mark.parametrize("summary, needle", [
    ({"max_overlap": 1e-6}, "max_overlap"),
    ({"energy_drift_rel": 2e-6}, "energy_drift_rel"),
])
def test_failed_physics_check_marks_a_sweep_point(tmp_path, fake, summary, needle):
    p, out = run_engine(tmp_path, fake, "--allow-failure", summary=summary)
    assert p.returncode == 0, p.stderr
    s = json.loads(out.read_text())
    assert s["failed"] is True
    assert needle in s["workflow"]["error"] and s["workflow"]["problems"]
    assert "FAILED" in p.stdout


def test_engine_error_fails_a_repeat(tmp_path, fake):
    p, out = run_engine(tmp_path, fake, status=3)
    assert p.returncode == 3
    assert "deliberate failure" in p.stderr  # the log's tail is shown
    assert not out.exists()


def test_engine_error_is_recorded_with_allow_failure(tmp_path, fake):
    p, out = run_engine(tmp_path, fake, "--allow-failure", status=3)
    assert p.returncode == 0
    s = json.loads(out.read_text())
    assert s["failed"] is True and s["workflow"]["exit_status"] == 3
    assert "deliberate failure" in s["workflow"]["error"]


def test_checks_themselves():
    problems = script_module("run_engine").physics_problems
    ok = {"collisions_per_minute": 1.0, "max_overlap": 1e-12, "energy_drift_rel": -1e-9}
    assert problems(ok) == []
    assert len(problems(dict(ok, max_overlap=2e-9, energy_drift_rel=1e-3))) == 2


# ---- the workflow around them ----------------------------------------------------------
WRAPPER = """#!/bin/sh
# the real engine, except that it refuses the runs the test names
case " $* " in
  *"{refuse}"*) echo "hdmd run: refused by the test wrapper" >&2; exit 2 ;;
esac
exec {engine} "$@"
"""

CONFIG = """name: failures
warmup_factor: 0.1
engine: {{binary: {binary}}}
table1:
  populations: [mono]
  multiplicity: [dedup]
  primary_multiplicity: dedup
  sweep:
    seed: 1
    repeats: 1
    scales: [0.5, 1]
    cell_factors: [1]
    collisions: {{generalized: 20000, standard: 20000}}
    max_wall_seconds: 5
  repeats:
    seeds: [1, 2]
    target_seconds: 0.1
    min_collisions: 5000
    max_collisions: 20000
    max_wall_seconds: 5
"""


def workflow(tmp_path, hdmd, refuse, target):
    exe = tmp_path / "wrapped-hdmd"
    exe.write_text(WRAPPER.format(refuse=refuse, engine=hdmd))
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    cfg = tmp_path / "failures.yaml"
    cfg.write_text(CONFIG.format(binary=exe))
    snakemake = pathlib.Path(sys.executable).parent / "snakemake"
    if not snakemake.exists():
        pytest.skip("snakemake is not installed in this interpreter's environment")
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / ".cache"))
    return subprocess.run([str(snakemake), "--snakefile", str(ROOT / "Snakefile"), "--directory",
                           str(tmp_path), "--cores", "2", "--configfile", str(cfg), "--", target],
                          capture_output=True, text=True, timeout=600, env=env)


def test_workflow_failed_sweep_point_is_left_out(tmp_path, hdmd):
    p = workflow(tmp_path, hdmd, "--scale 0.5 ", "results/optimum/mono/generalized-dedup.json")
    assert p.returncode == 0, p.stdout + p.stderr
    point = json.loads((tmp_path / "results/sweep/mono/generalized-dedup/x0.5_r1.json").read_text())
    assert point["failed"] is True and "refused by the test wrapper" in point["workflow"]["error"]
    opt = json.loads((tmp_path / "results/optimum/mono/generalized-dedup.json").read_text())
    assert opt["value"] == 1 and opt["failed_values"] == [0.5]


def test_workflow_failing_repeat_stops_it(tmp_path, hdmd):
    p = workflow(tmp_path, hdmd, "seed2.xyz", "results/repeats/mono/generalized-dedup/seed2.json")
    assert p.returncode != 0
    assert "refused by the test wrapper" in p.stdout + p.stderr
    assert not (tmp_path / "results/repeats/mono/generalized-dedup/seed2.json").exists()
