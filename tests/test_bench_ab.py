"""benchmarks/ab.py, the A/B of engine builds (docs/BENCHMARKS.md), on a small scene with the
same engine twice: in turn (best of the rounds) and side by side (--side-by-side: both at once,
one a core, the median and geometric mean of the rounds' ratios), and its refusal of a side-by-side run of three;
and benchmarks/phases.py, the phase clocks of a -DHDMD_PHASE_TICKS build, and its refusal of a build without them.
Nothing here judges a time: they are benchmarks, and these tests only keep them from rotting."""
import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT

AB = ROOT / "benchmarks" / "ab.py"


def ab(tmp_path, *args):
    return subprocess.run([sys.executable, str(AB), "--work", str(tmp_path), "--n", "2000",
                           "--collisions", "5000", "--repeats", "2", *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_ab_in_turn_prints_each_engine_against_the_first(tmp_path, hdmd):
    p = ab(tmp_path, hdmd, hdmd)
    assert p.returncode == 0, p.stderr
    assert "best of 2" in p.stdout
    assert len(re.findall(r"M coll/CPU-s\s+x\s*\d\.\d\d", p.stdout)) == 2
    assert len(re.findall(r"median of the rounds' ratios x\d\.\d{3}, \d of 2 above 1", p.stdout)) == 1, p.stdout
    assert p.stderr.count("[ab] round") == 4


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="side by side needs two cores")
def test_ab_side_by_side_prints_the_rounds_and_their_median(tmp_path, hdmd):
    p = ab(tmp_path, "--side-by-side", hdmd, hdmd)
    assert p.returncode == 0, p.stderr
    assert "2 rounds side by side" in p.stdout
    rounds = re.search(r"rounds (x\d\.\d{3}(?: x\d\.\d{3})*)", p.stdout)
    assert rounds and len(rounds.group(1).split()) == 2, p.stdout
    assert re.search(r"median x\d\.\d{3}, geometric mean x\d\.\d{3}", p.stdout)
    assert p.stderr.count("side by side:") == 2


def test_ab_side_by_side_refuses_three_engines(tmp_path, hdmd):
    p = ab(tmp_path, "--side-by-side", hdmd, hdmd, hdmd)
    assert p.returncode != 0
    assert "exactly two engines (got 3)" in p.stderr


PHASES = ROOT / "benchmarks" / "phases.py"


def test_phases_prints_each_phase_of_a_timed_build(tmp_path, engine_mutant):
    timed = engine_mutant("HDMD_PHASE_TICKS")
    p = subprocess.run([sys.executable, str(PHASES), "--work", str(tmp_path), "--n", "2000", "--collisions", "5000",
                        "--repeats", "2", timed], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    for phase in ("top", "crossing", "rescan_first", "rescan_second", "rescan_other"):
        assert re.search(rf"^\s+{phase}\s+\d+\.\d\s+\d+\.\d{{3}}\s+\d+\.\d$", p.stdout, re.M), p.stdout
    assert re.search(r"all phases\s+\d+\.\d$", p.stdout, re.M), p.stdout
    assert p.stderr.count("[phases] round") == 2


def test_phases_refuses_an_engine_without_clocks(tmp_path, hdmd):
    p = subprocess.run([sys.executable, str(PHASES), "--work", str(tmp_path), "--n", "2000", "--collisions", "2000",
                        "--repeats", "1", hdmd], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode != 0 and "has no phase clocks" in p.stderr, p.stderr
