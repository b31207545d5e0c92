"""benchmarks/samebits.py, the same-bits check of two engine builds (docs/ENGINE.md, "How to
measure"): the same engine twice is SAME on every scene it runs; an engine that skips most of
a crossing's scans (HDMD_MUTANT_SKIP_SCANS) is named as differing, with what differs, and the
check exits 1; an engine that fails is named with its error and exit 3, not taken for a
difference; bad input is refused by name."""
import subprocess
import sys

from conftest import ROOT

SAMEBITS = ROOT / "benchmarks" / "samebits.py"


def samebits(tmp_path, *args):
    return subprocess.run([sys.executable, str(SAMEBITS), "--work", str(tmp_path), *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_samebits_same_engine_is_same(tmp_path, hdmd):
    p = samebits(tmp_path, "--only", "row1,row4_s1", "--fraction", "0.05", hdmd, hdmd)
    assert p.returncode == 0, p.stderr
    assert p.stdout.count(" SAME") == 2, p.stdout
    assert "same bits on 2 scene(s)" in p.stdout


def test_samebits_names_a_build_that_differs(tmp_path, hdmd, engine_mutant):
    p = samebits(tmp_path, "--only", "row1", "--fraction", "0.1", hdmd, engine_mutant("HDMD_MUTANT_SKIP_SCANS"))
    assert p.returncode == 1, p.stdout + p.stderr
    assert "row1" in p.stdout and "DIFFER: event log; final state" in p.stdout, p.stdout


def test_samebits_names_a_run_that_fails(tmp_path, hdmd):
    failing = tmp_path / "failing-hdmd"
    failing.write_text("#!/bin/sh\necho 'hdmd: out of disk' >&2\nexit 4\n")
    failing.chmod(0o755)
    p = samebits(tmp_path, "--only", "row1", "--fraction", "0.05", hdmd, failing)
    assert p.returncode == 3, p.stdout + p.stderr
    assert "row1" in p.stdout and "ERROR: new:" in p.stdout and "failed (4):\nhdmd: out of disk" in p.stdout, p.stdout


def test_samebits_refuses_bad_input(tmp_path, hdmd):
    p = samebits(tmp_path, "--only", "row9", hdmd, hdmd)
    assert p.returncode == 2 and "no scene 'row9'" in p.stderr, p.stderr
    p = samebits(tmp_path, "--fraction", "0", hdmd, hdmd)
    assert p.returncode == 2 and "--fraction 0.0: must be in (0, 1]" in p.stderr, p.stderr
    p = samebits(tmp_path, hdmd, tmp_path / "nope")
    assert p.returncode == 2 and "new engine" in p.stderr and "no such file" in p.stderr, p.stderr
    (tmp_path / "plain").write_text("")
    p = samebits(tmp_path, tmp_path / "plain", hdmd)
    assert p.returncode == 2 and "old engine" in p.stderr and "not executable" in p.stderr, p.stderr
