"""benchmarks/floor.py, the skeleton of the engine's event behind docs/ENGINE.md's
floor argument ("Where the floors are"; the seventh pass of docs/PERFORMANCE-LOG.md), on
tiny systems: it compiles its C loop, writes
the JSON it documents (a row per size and mode, rates relative to the smallest
size) and refuses a bad size by name.  Nothing here judges a time: it is a
benchmark, and these tests only keep it from rotting."""
import json
import subprocess
import sys

from conftest import ROOT

FLOOR = ROOT / "benchmarks" / "floor.py"


def floor(*args):
    return subprocess.run([sys.executable, str(FLOOR), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_floor_writes_a_row_per_size_and_mode(tmp_path):
    out = tmp_path / "floor.json"
    p = floor("--sizes", "1000,4000", "--repeats", "1", "--events", "20000", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert [(r["n"], r["mode"]) for r in d["rows"]] == [(1000, "chain"), (1000, "pipeline"),
                                                        (4000, "chain"), (4000, "pipeline")]
    assert all(r["ns_per_event"] > 0 for r in d["rows"])
    assert [r["rate_over_smallest"] for r in d["rows"][:2]] == [1.0, 1.0]
    assert d["command"].startswith("benchmarks/floor.py")


def test_floor_refuses_a_bad_size(tmp_path):
    out = tmp_path / "floor.json"
    p = floor("--sizes", "1000,many", "--out", out)
    assert p.returncode != 0
    assert "--sizes" in p.stderr and "'many'" in p.stderr
    assert not out.exists()


def test_floor_runs_the_pipeline_at_each_depth_and_refuses_a_bad_one(tmp_path):
    out = tmp_path / "floor.json"
    p = floor("--sizes", "1000", "--repeats", "1", "--events", "20000", "--depths", "4:2:1,8:4:2", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert [(r["mode"], r["depths"]) for r in d["rows"]] == [("chain", None), ("pipeline", [4, 2, 1]),
                                                             ("pipeline", [8, 4, 2])]
    for bad in ("4:4:1", "8:4", "x:2:1", "90:4:2"):
        p = floor("--sizes", "1000", "--depths", bad, "--out", tmp_path / "bad.json")
        assert p.returncode != 0 and "--depths" in p.stderr and repr(bad) in p.stderr, (bad, p.stderr)
    assert not (tmp_path / "bad.json").exists()
