"""The debug build (`make -C engine debug`, bin/hdmd-debug) checks sim.h's
invariants at every event (engine/dynamics/invariants.c, issue 11).

Two halves: the debug engine runs every method on polydisperse scenes and
finishes (no invariant breaks in a correct run); and the checker itself, in
tests/c/test_invariants.c, passes untouched simulations and aborts on each of
deliberately broken ones (a wrong centre cell, a clock ahead of the
simulation, an event not filed in the calendar, a stale 1/v; since session 15
a clock of -inf, a flight of more than half the box since the clock, an event
time NaN, a position outside the box), so a checker that checks nothing fails here.  A checkpoint's
restore asks the same checker of every disk (tests/test_fuzz.py)."""
import json
import os
import subprocess

import pytest

from hdmdpy import states

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENGINE = os.path.join(ROOT, "engine")


@pytest.fixture(scope="module")
def debug_engine():
    subprocess.run(["make", "-C", ENGINE, "-j2", "debug"], check=True, capture_output=True)
    return os.path.join(ENGINE, "bin", "hdmd-debug")


RUNS = [("lognormal", "generalized", "--scale", 0.5), ("lognormal", "generalized", "--scale", 2, "--queue", "heap4"),
        ("huge", "generalized", "--scale", 1.5, "--multiplicity", "recheck"), ("huge", "standard"),
        ("touching", "generalized", "--scale", 3, "--crossing-scan", "forward"), ("lognormal", "allpairs"),
        ("lognormal", "hgrid"), ("huge", "hgrid", "--crossing-scan", "full"),
        ("touching", "hgrid", "--levels", 5, "--level-ratio", 1.6),
        # growth (issue 13): rebuilt grids and geometries keep the invariants too
        ("lognormal", "generalized", "--grow", 0.05), ("lognormal", "standard", "--grow", 0.05),
        ("huge", "generalized", "--scale", 1.5, "--grow", 0.05),
        # merges, and time-origin resets (session 15: a restore checks these invariants too)
        ("lognormal", "generalized", "--coagulate"), ("lognormal", "standard", "--coagulate"),
        ("huge", "allpairs", "--reset-every", 500)]


@pytest.mark.parametrize("run", RUNS, ids=["-".join(map(str, r)) for r in RUNS])
def test_debug_engine_keeps_every_invariant(run, debug_engine, tmp_path):
    scene, method, *opts = run
    st = {"lognormal": lambda: states.lognormal(1500, seed=301, eta=0.3),
          "huge": lambda: states.huge(seed=302), "touching": lambda: states.touching(seed=303)}[scene]()
    path = states.write(tmp_path / "s.xyz", st)
    p = subprocess.run([debug_engine, "run", "--state", str(path), "--method", method, *map(str, opts),
                        "--collisions", "3000", "--quiet"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr


def test_debug_engine_keeps_the_deep_tiers_calendar(debug_engine, tmp_path):
    """From 2^15 disks the calendar holds list links back (engine/queue/queue.h, "pending"):
    a run long enough for several of the debug build's full checks (every n + 1 events) with
    links held at each."""
    path = states.write(tmp_path / "s.xyz", states.mono_lattice(200, 200, 0.35, seed=9))
    summ = tmp_path / "s.json"
    p = subprocess.run([debug_engine, "run", "--state", str(path), "--method", "generalized", "--scale", "1",
                        "--collisions", "100000", "--summary", str(summ), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert json.loads(summ.read_text())["events"] > 4 * 40001   # four full checks or more


@pytest.fixture(scope="module")
def checker_lines(debug_engine, tmp_path_factory):
    exe = tmp_path_factory.mktemp("inv") / "test_invariants"
    subprocess.run(["gcc", "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-O1", "-DHDMD_DEBUG",
                    f"-I{ENGINE}/include", f"-I{ENGINE}", os.path.join(ROOT, "tests", "c", "test_invariants.c"),
                    os.path.join(ENGINE, "build", "debug", "libhdmd.a"), "-lm", "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    p = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    return {ln.split()[1]: ln for ln in p.stdout.splitlines() if ln.startswith("check ")}, p.stdout + p.stderr


@pytest.mark.parametrize("name", ["clean_generalized", "clean_standard", "clean_allpairs", "wrong_cell",
                                  "clock_ahead", "unfiled_event", "stale_inverse", "clock_minus_inf", "flown_far",
                                  "nan_event", "outside_box", "clean_hgrid",
                                  "wrong_cell_hgrid"])
def test_checker(name, checker_lines):
    lines, out = checker_lines
    assert lines.get(name, "").endswith(" ok"), out
