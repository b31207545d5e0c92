"""The benchmark gate (benchmarks/check.py, docs/BENCHMARKS.md) in CI's budget,
and proof that the checker can fail.

* test_gate_passes_ci_form runs the gate's CI profile (6 scenes, 3 rounds,
  about 15-30 s) on the engine as built and requires it to pass; it also
  checks that the gate did not rebuild the engine.
* The other tests feed the checker doctored results and baselines (no engine
  runs) and require it to fail, with the offending scene and quantity named in
  its table, and to pass just inside the margins.
"""
import copy
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from hdmdpy import bench

CHECK = ROOT / "benchmarks" / "check.py"


def check(*args, timeout=900, env=None):
    return subprocess.run([sys.executable, str(CHECK), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture(scope="module")
def baseline():
    with open(bench.BASELINE) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def gate_run(hdmd, tmp_path_factory):
    """The CI-budget gate; (process, result path, engine mtime before).  Up to three
    sessions, each scene judged by its best (check.py --sessions): the work counters are
    deterministic, so a counter rise fails every session, and so does a really slower
    engine (-O0 is several times slower), but on these shared 2-core VMs one rate out of
    six has dropped 20-35 % for a whole session at load ~1 with identical counters (two
    sessions in a row on 2026-12-23), and a noisy session must not fail CI."""
    out = tmp_path_factory.mktemp("gate") / "ci.json"
    before = os.stat(hdmd).st_mtime_ns
    env = dict(os.environ, HDMD_BENCH_ENGINE=hdmd)
    proc = check("--profile", "ci", "--sessions", 3, "--save", out, env=env)
    return proc, out, before


def write_result(path, records):
    """A pytest-benchmark-shaped JSON file holding these extra_info records."""
    with open(path, "w") as f:
        json.dump({"benchmarks": [{"name": r["scene"], "extra_info": r} for r in records]}, f)
    return path


def synthetic(baseline, profile="ci"):
    """Records that match the baseline exactly (what a perfect run would give)."""
    recs = []
    for key, b in baseline["profiles"][profile]["scenes"].items():
        recs.append({
            "scene": key, "profile": profile, "rounds": 3, "collisions": b["collisions"],
            "generated_sha256": b["generated_sha256"], "warmed_sha256": b["warmed_sha256"],
            "per_collision": dict(b["per_collision"]), "score": b["score"],
            "cpu_rates": [1e6] * 3, "best_cpu_rate": 1e6, "best_rate": 1e6,
            "best_kernel_rate": 1e6 / b["score"],
            "build": {"flags": "synthetic"}, "method": b["method"], "population": b["population"],
        })
    return recs


def test_gate_passes_ci_form(gate_run, hdmd):
    proc, out, before = gate_run
    assert proc.returncode == 0, f"the gate failed on the engine as built:\n{proc.stdout}\n{proc.stderr}"
    assert "bench-check: PASS" in proc.stdout
    assert os.stat(hdmd).st_mtime_ns == before, "the gate must not rebuild the engine"


def test_gate_result_records_rates_and_counters(gate_run):
    proc, out, _ = gate_run
    assert out.exists(), proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    recs = {b["extra_info"]["scene"]: b["extra_info"] for b in data["benchmarks"]}
    assert set(recs) == {f"{p}/{m}" for p in ("mono", "mono+1x50", "lognormal")
                         for m in ("generalized", "standard")}
    for key, r in recs.items():
        assert r["table1_row"] in (1, 2, 5)
        assert len(r["rates"]) == r["rounds"] >= 3 and min(r["rates"]) > 0
        assert set(r["per_collision"]) == {"events", "cell_crossings", "pair_checks"}
        assert r["per_collision"]["events"] >= 1
        # pytest-benchmark's own timing of the runs is there too
        b = next(b for b in data["benchmarks"] if b["extra_info"]["scene"] == key)
        assert b["stats"]["rounds"] == r["rounds"]


def test_checker_passes_matching_result(baseline, tmp_path):
    res = write_result(tmp_path / "same.json", synthetic(baseline))
    proc = check("--result", res)
    assert proc.returncode == 0, proc.stdout
    assert "bench-check: PASS" in proc.stdout


@pytest.mark.parametrize("counter", bench.COUNTERS)
def test_checker_fails_when_work_per_collision_rises(baseline, tmp_path, counter):
    recs = synthetic(baseline)
    recs[2]["per_collision"][counter] *= 1.01          # +1 %: above the 0.5 % margin
    proc = check("--result", write_result(tmp_path / "more.json", recs))
    assert proc.returncode == 1, proc.stdout
    line = next(ln for ln in proc.stdout.splitlines()
                if ln.strip().startswith(recs[2]["scene"]) and "FAIL" in ln)
    assert f"{counter}/collision +1.00%" in line
    assert "bench-check: FAIL (1 of 6 scenes" in proc.stdout


def test_checker_tolerates_counter_change_within_margin(baseline, tmp_path):
    recs = synthetic(baseline)
    recs[0]["per_collision"]["pair_checks"] *= 1.004
    assert check("--result", write_result(tmp_path / "a.json", recs)).returncode == 0


def test_checker_fails_when_one_scene_is_slower(baseline, tmp_path):
    recs = synthetic(baseline)
    recs[1]["score"] *= 0.75                            # -25 % in one scene
    proc = check("--result", write_result(tmp_path / "slow1.json", recs))
    assert proc.returncode == 1, proc.stdout
    assert "rate/kernel -25.0%" in proc.stdout
    assert "bench-check: FAIL (1 of 6 scenes" in proc.stdout


def test_checker_tolerates_rate_change_within_margins(baseline, tmp_path):
    recs = synthetic(baseline)
    recs[1]["score"] *= 0.88                            # -12 % in one scene: noise
    recs[4]["score"] *= 0.95
    assert check("--result", write_result(tmp_path / "noisy.json", recs)).returncode == 0


def test_checker_fails_when_all_scenes_are_somewhat_slower(baseline, tmp_path):
    recs = synthetic(baseline)
    for r in recs:
        r["score"] *= 0.88                              # -12 % everywhere: each scene ok,
    proc = check("--result", write_result(tmp_path / "slow.json", recs))  # the whole not
    assert proc.returncode == 1, proc.stdout
    assert "overall rate/kernel" in proc.stdout
    assert "bench-check: FAIL (0 of 6 scenes" in proc.stdout


def test_checker_fails_on_doctored_baseline(baseline, gate_run, tmp_path):
    """The real CI result against a baseline that claims less work and twice
    the speed: the checker must fail on both counts."""
    proc, out, _ = gate_run
    doctored = copy.deepcopy(baseline)
    sc = doctored["profiles"]["ci"]["scenes"]["mono/generalized"]
    sc["per_collision"]["cell_crossings"] *= 0.98
    for s in doctored["profiles"]["ci"]["scenes"].values():
        s["score"] *= 2
    bpath = tmp_path / "baseline.json"
    bpath.write_text(json.dumps(doctored))
    p = check("--result", out, "--baseline", bpath)
    assert p.returncode == 1, p.stdout
    assert "cell_crossings/collision +2." in p.stdout
    assert "overall rate/kernel" in p.stdout


def test_checker_judges_each_scene_by_its_best_session(baseline, tmp_path):
    """--result with several sessions: a scene slowed in one session (by the machine) passes
    on another; a scene slow in every session fails, named, with the session it used."""
    recs = synthetic(baseline)
    slow1 = copy.deepcopy(recs)
    slow1[0]["score"] *= 0.7
    slow2 = copy.deepcopy(recs)
    slow2[1]["score"] *= 0.7
    a = write_result(tmp_path / "s1.json", slow1)
    b = write_result(tmp_path / "s2.json", slow2)
    assert check("--result", a).returncode == 1
    proc = check("--result", a, b, "--save", tmp_path / "best.json")
    assert proc.returncode == 0, proc.stdout
    assert "best of 2 sessions" in proc.stdout
    saved = json.loads((tmp_path / "best.json").read_text())
    used = {b["extra_info"]["scene"]: b["extra_info"]["session"] for b in saved["benchmarks"]}
    assert used[recs[0]["scene"]] == 2 and used[recs[1]["scene"]] == 1
    both = copy.deepcopy(slow1)
    both[0]["score"] *= 0.99
    proc = check("--result", a, write_result(tmp_path / "s3.json", both))
    assert proc.returncode == 1, proc.stdout
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip().startswith(recs[0]["scene"] + " ")]
    assert any("FAIL: rate/kernel -30.0%" in ln for ln in lines), proc.stdout


def test_checker_fails_when_sessions_disagree_on_work(baseline, tmp_path):
    """The counters are deterministic: sessions that count differently are a failure, even
    when each matches the baseline within the counter margin."""
    recs = synthetic(baseline)
    other = copy.deepcopy(recs)
    other[2]["per_collision"]["events"] *= 1.001
    proc = check("--result", write_result(tmp_path / "a.json", recs),
                 write_result(tmp_path / "b.json", other))
    assert proc.returncode == 1, proc.stdout
    assert f"scene {recs[2]['scene']}: work counters differ between sessions" in proc.stdout


def test_checker_refuses_mismatched_scene(baseline, tmp_path):
    recs = synthetic(baseline)
    recs[0]["generated_sha256"] = "0" * 64
    proc = check("--result", write_result(tmp_path / "other.json", recs))
    assert proc.returncode == 1
    assert "initial state differs" in proc.stdout
