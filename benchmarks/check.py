#!/usr/bin/env python3
"""The benchmark gate: benchmark the engine as built, compare with the baseline.

    benchmarks/check.py                    the full benchmark (make bench-check)
    benchmarks/check.py --profile ci       the CI-budget form (tests/test_bench_gate.py)
    benchmarks/check.py --result R.json    compare an existing pytest-benchmark result only
    benchmarks/check.py --sessions 3       up to 3 sessions, each scene judged by its best one

Runs benchmarks/bench_rates.py under pytest-benchmark against engine/bin/hdmd
as it is currently built (it never builds or rebuilds the engine), then
compares every scene with benchmarks/baseline.json and prints a table.
Fails (exit status 1) when a work counter per collision rises by more than
the counter margin, or the collision rate relative to the reference kernel
measured in the same run falls by more than the rate margin.  Exit status 2:
the benchmark itself could not run.  With --sessions K it runs up to K
sessions, stopping at the first pass of the scenes' best sessions so far: on a
shared VM a neighbour can slow one scene by 20-35 % for a whole session, while
a slower engine is slower in every session.  Details: docs/BENCHMARKS.md.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from hdmdpy import bench
from hdmdpy.common import atomic_write_json, atomic_write_text


def run_benchmarks(profile, rounds, out_json, python=None):
    """Run the pytest-benchmark session; returns pytest's exit status (its
    output is shown only when it fails)."""
    cmd = [python or sys.executable, "-m", "pytest", str(bench.BENCH / "bench_rates.py"),
           "-p", "no:cacheprovider", "-q", "--benchmark-quiet",
           f"--benchmark-json={out_json}", f"--bench-profile={profile}"]
    if rounds:
        cmd.append(f"--bench-rounds={rounds}")
    proc = subprocess.run(cmd, cwd=bench.ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stdout.write(proc.stdout[-6000:])
        sys.stderr.write(proc.stderr[-6000:])
    return proc.returncode


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--profile", choices=sorted(bench.PROFILES),
                    default=os.environ.get("HDMD_BENCH_PROFILE", "full"))
    ap.add_argument("--rounds", type=int, default=0, help="rounds per scene (default: profile's)")
    ap.add_argument("--baseline", default=str(bench.BASELINE))
    ap.add_argument("--result", nargs="+", metavar="R.json",
                    help="compare these pytest-benchmark JSON files (sessions), do not run")
    ap.add_argument("--save", help="keep the pytest-benchmark JSON of this run here (with several "
                    "sessions: each scene's best session's entry)")
    ap.add_argument("--sessions", type=int, default=1,
                    help="run up to this many sessions, stopping at the first pass (default 1)")
    ap.add_argument("--counter-margin", type=float, help="override the baseline's (fraction)")
    ap.add_argument("--rate-margin", type=float, help="per scene; override the baseline's")
    ap.add_argument("--overall-margin", type=float, help="all scenes; override the baseline's")
    args = ap.parse_args(argv)

    try:
        with open(args.baseline) as f:
            baseline = json.load(f)
    except (OSError, ValueError) as e:
        print(f"bench-check: cannot read the baseline {args.baseline}: {e}")
        return 2

    if args.sessions < 1:
        print(f"bench-check: --sessions must be at least 1, not {args.sessions}")
        return 2
    margins = (args.counter_margin, args.rate_margin, args.overall_margin)
    if args.result:
        return judge(args.result, baseline, margins, args.save)
    try:
        exe = bench.engine_path()
    except RuntimeError as e:
        print(f"bench-check: {e}")
        return 2
    tmp = tempfile.mkdtemp(prefix="hdmd-bench-")
    print(f"bench-check: profile {args.profile}, engine {exe} (as built), "
          f"baseline {os.path.relpath(args.baseline)}", flush=True)
    paths = []
    for k in range(1, args.sessions + 1):
        paths.append(os.path.join(tmp, f"session{k}.json"))
        rc = run_benchmarks(args.profile, args.rounds, paths[-1])
        if rc != 0:
            print(f"bench-check: the benchmarks failed to run (pytest exit {rc})")
            return 2
        last = k == args.sessions
        verdict = judge(paths, baseline, margins, args.save, quiet=not last)
        if verdict != 1 or last:
            return verdict
        print(f"bench-check: session {k} of {args.sessions}: not yet a pass, "
              "running another session", flush=True)
    return 1


def judge(paths, baseline, margins, save=None, quiet=False):
    """Compare the scenes' best sessions of these result files with the baseline; print the
    table (unless quiet and failing) and the verdict; 0 pass, 1 fail, 2 unreadable."""
    try:
        data, session_problems = bench.best_of_sessions(paths)
        if save:
            if len(paths) == 1:  # pytest-benchmark's own file, as it wrote it
                with open(paths[0]) as f:
                    atomic_write_text(save, f.read())
            else:
                atomic_write_json(save, data)
        result, profile = bench.records(data, paths[0])
    except (OSError, ValueError) as e:
        print(f"bench-check: cannot read the result {' '.join(map(str, paths))}: {e}")
        return 2
    if profile is None:
        print(f"bench-check: {' '.join(map(str, paths))} holds no hdmd benchmark")
        return 2
    rows, overall, problems = bench.compare(result, baseline, profile, *margins)
    problems = session_problems + problems
    failed = [r for r in rows if r["problems"]]
    if quiet and (failed or problems):
        return 1
    print()
    for line in bench.table(rows, overall, result, baseline, profile, *margins):
        print(line)
    if len(paths) > 1:
        used = sorted({r.get("session") for r in result.values()})
        print(f"(each scene judged by its best of {len(paths)} sessions; sessions used: "
              f"{', '.join(map(str, used))})")
    print()
    for p in problems:
        print(f"bench-check: {p}")
    if failed or problems:
        print(f"bench-check: FAIL ({len(failed)} of {len(rows)} scenes, profile {profile}). "
              "If the change is intended, refresh the baseline on purpose: "
              "benchmarks/refresh.py (docs/BENCHMARKS.md)")
        return 1
    print(f"bench-check: PASS ({len(rows)} scenes, profile {profile})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
