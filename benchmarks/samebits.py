#!/usr/bin/env python3
"""Do two engine builds give the same bits?  Runs OLD and NEW on the same scenes (both at
once, one a core where there are two) and compares, byte for byte, each scene's event log
(`--event-log`) and final state (`--dump`), and the summary's counters.  The companion of
benchmarks/ab.py for a speed-only step of the engine (docs/ENGINE.md, "How to measure"): a
step is kept only if this prints SAME for every scene.  Exits 1 on the first scene that
differs, naming what differs; 2 on bad input; 3 when a run fails (its command and error).

    .venv/bin/python benchmarks/samebits.py /tmp/hdmd.old engine/bin/hdmd
    .venv/bin/python benchmarks/samebits.py --only row1,row4 --fraction 0.1 OLD NEW

The scenes are Table 1's five populations (the speed table's seed-1 states) at their best
cell scales and beside them, the large disks' other rules (dense hosts with full crossing
scans, the recheck multiplicity), the hierarchical grid, the standard method, and mono at
10^5 disks (the deep look-ahead's tier from 2^15 disks).  The states are made once in --work.
"""
import argparse
import filecmp
import os
import pathlib
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

from hdmdpy import enginerun
from hdmdpy.bench import ROOT, speed_state

G = "generalized"
# name: (population, n or None, method, other `hdmd run` options, collisions, warm-up)
SCENES = {
    "row1": ("mono", None, G, ["--scale", "1"], 200000, 10001),
    "row1_s0.5": ("mono", None, G, ["--scale", "0.5"], 100000, 10001),
    "row2": ("mono+1x50", None, G, ["--scale", "1"], 100000, 10001),
    "row3": ("mono+30lin", None, G, ["--scale", "0.75"], 100000, 10001),
    "row4": ("mono+200lin", None, G, ["--scale", "0.5"], 100000, 10001),
    "row4_s1": ("mono+200lin", None, G, ["--scale", "1"], 100000, 10001),
    "row4_dense_full": ("mono+200lin", None, G, ["--scale", "1", "--hosts", "dense", "--crossing-scan", "full"],
                        50000, 5001),
    "row4_recheck": ("mono+200lin", None, G, ["--multiplicity", "recheck"], 50000, 5001),
    "row5": ("lognormal", None, G, ["--scale", "0.5"], 150000, 10001),
    "row5_s1": ("lognormal", None, G, ["--scale", "1"], 100000, 10001),
    "row5_hgrid": ("lognormal", None, "hgrid", [], 100000, 10001),
    "row4_hgrid": ("mono+200lin", None, "hgrid", [], 50000, 5001),
    "row2_standard": ("mono+1x50", None, "standard", [], 30000, 1001),
    "mono_1e5": ("mono", 100000, G, ["--scale", "1"], 300000, 100001),
}
# what a speed-only change must leave alone besides the two files (times and memory may move)
COUNTERS = ("collisions", "events", "cell_crossings", "pair_checks", "refreshes", "resets", "late_collisions",
            "late_collision_max", "max_overlap", "kinetic_energy_final", "time_final", "grid_rebuilds")


def run(engine, state, method, opts, collisions, warmup, out, core):
    """One run into directory out (hdmdpy.enginerun's, with an event log and a dump); the Run,
    or the failure's message (a str)."""
    if core is not None:
        os.sched_setaffinity(0, {core})  # this thread; the engine it starts inherits it
    try:
        return enginerun.run(engine, state, out, "run", method, collisions, *opts, "--observe", "none",
                             log=True, dump=True, warmup=warmup, timeout=3600)
    except AssertionError as e:
        return str(e).strip()


def differences(ra, rb):
    """What differs between two Runs (a counter missing from a summary is a difference: a
    renamed key must not pass unseen)."""
    what = [f for f, x, y in (("event log", ra.log, rb.log), ("final state", ra.dump, rb.dump))
            if not filecmp.cmp(x, y, shallow=False)]
    sa, sb = ra.summary, rb.summary
    what += [f"{k} {sa.get(k, 'missing')!r} != {sb.get(k, 'missing')!r}" for k in COUNTERS
             if k not in sa or k not in sb or sa[k] != sb[k]]
    return what


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--only", help=f"comma list of scenes (default all: {', '.join(SCENES)})")
    ap.add_argument("--fraction", type=float, default=1.0,
                    help="run this fraction of each scene's collisions and warm-up (0 < F <= 1; default 1)")
    ap.add_argument("--work", default=str(ROOT / "results" / "bench" / "states"), help="where the states are kept")
    a = ap.parse_args()
    for what, e in (("old", a.old), ("new", a.new)):
        if not pathlib.Path(e).is_file():
            ap.error(f"{what} engine {e!r}: no such file")
        if not os.access(e, os.X_OK):
            ap.error(f"{what} engine {e!r}: not executable")
    if not 0 < a.fraction <= 1:
        ap.error(f"--fraction {a.fraction}: must be in (0, 1]")
    names = a.only.split(",") if a.only else list(SCENES)
    unknown = [n for n in names if n not in SCENES]
    if unknown:
        ap.error(f"--only: no scene {', '.join(map(repr, unknown))} (scenes: {', '.join(SCENES)})")
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    cpus = sorted(os.sched_getaffinity(0))
    cores = cpus[:2] if len(cpus) >= 2 else [None, None]
    with tempfile.TemporaryDirectory(prefix="hdmd-samebits-") as tmp, ThreadPoolExecutor(max_workers=2) as pool:
        for name in names:
            pop, n, method, opts, coll, warm = SCENES[name]
            state = speed_state(a.old, work, pop, n)
            coll, warm = max(1, round(coll * a.fraction)), max(1, round(warm * a.fraction))
            dirs = [pathlib.Path(tmp) / name / k for k in ("old", "new")]
            for d in dirs:
                d.mkdir(parents=True)
            so, sn = pool.map(run, (a.old, a.new), (state, state), (method, method), (opts, opts), (coll, coll),
                              (warm, warm), dirs, cores)
            failed = [f"{what}: {r}" for what, r in (("old", so), ("new", sn)) if isinstance(r, str)]
            if failed:
                print(f"{name:16s} ERROR: {'; '.join(failed)}", flush=True)
                sys.exit(3)
            diff = differences(so, sn)
            print(f"{name:16s} {coll:7d} collisions  {'SAME' if not diff else 'DIFFER: ' + '; '.join(diff)}",
                  flush=True)
            if diff:
                sys.exit(1)
    print(f"same bits on {len(names)} scene(s): {a.new} against {a.old}")


if __name__ == "__main__":
    main()
