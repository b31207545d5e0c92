#!/usr/bin/env python3
"""The benchmark gate: benchmark the engine as built, compare with the baseline.

    benchmarks/check.py                    the full benchmark (make bench-check)
    benchmarks/check.py --profile ci       the CI-budget form (tests/test_bench_gate.py)
    benchmarks/check.py --result R.json    compare an existing pytest-benchmark result only

Runs benchmarks/bench_rates.py under pytest-benchmark against engine/bin/hdmd
as it is currently built (it never builds or rebuilds the engine), then
compares every scene with benchmarks/baseline.json and prints a table.
Fails (exit status 1) when a work counter per collision rises by more than
the counter margin, or the collision rate relative to the reference kernel
measured in the same run falls by more than the rate margin.  Exit status 2:
the benchmark itself could not run.  Details: docs/BENCHMARKS.md.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from hdmdpy import bench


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
    ap.add_argument("--result", help="compare this pytest-benchmark JSON, do not run")
    ap.add_argument("--save", help="keep the pytest-benchmark JSON of this run here")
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

    if args.result:
        result_path = args.result
    else:
        try:
            exe = bench.engine_path()
        except RuntimeError as e:
            print(f"bench-check: {e}")
            return 2
        tmp = tempfile.mkdtemp(prefix="hdmd-bench-")
        result_path = args.save or os.path.join(tmp, "result.json")
        print(f"bench-check: profile {args.profile}, engine {exe} (as built), "
              f"baseline {os.path.relpath(args.baseline)}", flush=True)
        rc = run_benchmarks(args.profile, args.rounds, result_path)
        if rc != 0:
            print(f"bench-check: the benchmarks failed to run (pytest exit {rc})")
            return 2
    try:
        result, profile = bench.load_result(result_path)
    except (OSError, ValueError) as e:
        print(f"bench-check: cannot read the result {result_path}: {e}")
        return 2
    if profile is None:
        print(f"bench-check: {result_path} holds no hdmd benchmark")
        return 2
    margins = (args.counter_margin, args.rate_margin, args.overall_margin)
    rows, overall, problems = bench.compare(result, baseline, profile, *margins)
    print()
    for line in bench.table(rows, overall, result, baseline, profile, *margins):
        print(line)
    failed = [r for r in rows if r["problems"]]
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
