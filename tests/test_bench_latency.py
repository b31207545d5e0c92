"""benchmarks/latency.py, the memory-latency benchmark behind docs/ENGINE.md's
floor argument, on tiny working sets: it compiles its C chase, writes the
JSON it documents (one row per size with huge pages, the largest again with
4 KB pages) and refuses a bad size by name.  Nothing here judges a latency:
it is a benchmark, and these tests only keep it from rotting."""
import json
import subprocess
import sys

from conftest import ROOT

LATENCY = ROOT / "benchmarks" / "latency.py"


def latency(*args):
    return subprocess.run([sys.executable, str(LATENCY), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_latency_writes_a_row_per_size(tmp_path):
    out = tmp_path / "latency.json"
    p = latency("--sizes", "64K,1M", "--repeats", "1", "--steps", "100000", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert [(r["bytes"], r["pages"]) for r in d["rows"]] == [(65536, "huge"), (1 << 20, "huge"),
                                                              (1 << 20, "small")]
    assert all(r["ns_per_load"] > 0 for r in d["rows"])
    assert d["command"].startswith("benchmarks/latency.py")


def test_latency_refuses_a_bad_size(tmp_path):
    out = tmp_path / "latency.json"
    p = latency("--sizes", "64K,lots", "--out", out)
    assert p.returncode != 0
    assert "--sizes" in p.stderr and "'lots'" in p.stderr
    assert not out.exists()


def test_latency_chains_side_by_side(tmp_path):
    """--chains adds, at the largest size with huge pages, a row per count of
    chases run side by side, each with its misses in flight (one chain's ns
    per load over the row's); all the chains' loads are counted as steps."""
    out = tmp_path / "latency.json"
    p = latency("--sizes", "1M", "--repeats", "1", "--steps", "100000", "--chains", "4,2", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert [(r["bytes"], r["pages"], r["chains"]) for r in d["rows"]] == [
        (1 << 20, "huge", 1), (1 << 20, "small", 1), (1 << 20, "huge", 2), (1 << 20, "huge", 4)]
    one = d["rows"][0]["ns_per_load"]
    for r in d["rows"][2:]:
        assert abs(r["in_flight"] - one / r["ns_per_load"]) < 1e-9 * r["in_flight"]
    assert "in flight" in p.stdout


def test_latency_refuses_a_bad_chain_count(tmp_path):
    out = tmp_path / "latency.json"
    p = latency("--sizes", "1M", "--chains", "2,65", "--out", out)
    assert p.returncode != 0
    assert "--chains" in p.stderr and "'2,65'" in p.stderr
    assert not out.exists()
