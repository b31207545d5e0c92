#!/usr/bin/env python3
"""Where an event's time goes: the phase clocks of a measurement build (-DHDMD_PHASE_TICKS).

Builds this tree's engine with the phase clocks in a copy of engine/ (results/bench/phase-engine;
engine/bin/hdmd is not touched), or takes such builds given as arguments, and runs the speed
table's state (hdmdpy.bench: seed 1, warmed up by N + 1 collisions, `--observe none`).  For each
phase (the calendar's top with its look-ahead, a crossing, a collision's two rescans, a stale
collision's or a refresh's rescan) it prints the mean time a run, the runs a collision and their
product, the time a collision, in the clock's unit (x86's time-stamp counter, else ns); the
median over --repeats runs.  A benchmark, not a test: it judges nothing.  Issue 9's eighteenth
pass measured this way with throwaway builds because `perf` with `cpu-clock` in a VM puts its
samples where the guest was interrupted (docs/ENGINE.md, "Where the time goes").

    .venv/bin/python benchmarks/phases.py                                  # mono, N = 2e6, s = 1
    .venv/bin/python benchmarks/phases.py --n 10000 --collisions 2000000   # row 1's N
    .venv/bin/python benchmarks/phases.py --n 2000000 OLD/hdmd NEW/hdmd    # two timed builds
"""
import argparse
import pathlib
import shlex
import statistics
import sys

from hdmdpy.bench import ROOT, add_scene_options, build_variant, speed_run, speed_state

PHASES = ("top", "crossing", "rescan_first", "rescan_second", "rescan_other")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("engines", nargs="*",
                    help="hdmd binaries built with -DHDMD_PHASE_TICKS (default: this tree's, built here)")
    add_scene_options(ap, n=2000000, collisions=1000000, repeats=3, repeats_help="runs of each engine, in turn")
    a = ap.parse_args()
    if a.repeats < 1:
        sys.exit(f"phases: --repeats must be at least 1 (got {a.repeats})")
    engines = [pathlib.Path(e) for e in a.engines]
    for e in engines:
        if not e.is_file():
            sys.exit(f"phases: engine {str(e)!r}: no such file")
    if not engines:
        dest = ROOT / "results" / "bench" / "phase-engine"
        print(f"[phases] building the engine with -DHDMD_PHASE_TICKS in {dest}", file=sys.stderr)
        engines = [build_variant("HDMD_PHASE_TICKS", dest)]
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    path = speed_state(engines[0], work, a.population, a.n)
    with open(path) as f:
        n = int(f.readline())
    runs = {e: [] for e in engines}
    for r in range(a.repeats):
        for e in engines:
            s = speed_run(e, path, shlex.split(a.args), a.collisions, n, [], tag=".phases")
            if s.get("phase_ticks") is None:
                sys.exit(f"phases: {e} has no phase clocks (phase_ticks is null): build it with "
                         f"make -C COPY_OF_ENGINE EXTRA_CFLAGS=-DHDMD_PHASE_TICKS, or give no engine")
            runs[e].append(s)
            print(f"[phases] round {r + 1}/{a.repeats} {e}: {s['collisions_per_cpu_second'] / 1e6:.3f} "
                  f"M coll/CPU-s", file=sys.stderr)
    print(f"{a.population}-{n} {a.args}, {a.collisions} collisions, median of {a.repeats} runs "
          f"(unit: {runs[engines[0]][0]['phase_unit']}):")
    for e in engines:
        print(f"  {e}: {statistics.median(s['collisions_per_cpu_second'] for s in runs[e]) / 1e6:.3f} M coll/CPU-s")
        print(f"    {'phase':<14} {'a run':>9} {'runs/coll':>10} {'a collision':>12}")
        total = 0.0
        for p in PHASES:
            mean = statistics.median(s["phase_ticks"][p] or 0.0 for s in runs[e])
            per = statistics.median(s["phase_runs"][p] / s["collisions"] for s in runs[e])
            total += mean * per
            print(f"    {p:<14} {mean:9.1f} {per:10.3f} {mean * per:12.1f}")
        print(f"    {'all phases':<14} {'':>9} {'':>10} {total:12.1f}")


if __name__ == "__main__":
    main()
