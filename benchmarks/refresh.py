#!/usr/bin/env python3
"""Refresh benchmarks/baseline.json on purpose.

    benchmarks/refresh.py                 both profiles, 5 sessions each
    benchmarks/refresh.py --profiles ci   only the CI-budget profile

Use it when a change is meant to alter the work per collision (a new
candidate search, a different scene) or the speed (an optimisation to keep),
or when CI moves to other hardware; then commit the new baseline with the
change and say why in the commit message (docs/BENCHMARKS.md).

Measures the engine as built, which must be the default build (make -C
engine): a baseline from a slowed or instrumented build would pass slow
engines later.  Each profile is run in several independent sessions; the
work counters must agree exactly between them (they are deterministic), and
the score stored is the median of the sessions' scores.
"""
import argparse
import datetime
import json
import pathlib
import re
import statistics
import sys
import tempfile

from check import run_benchmarks  # noqa: E402

from hdmdpy import bench


def default_optflags():
    text = (bench.ROOT / "engine" / "Makefile").read_text()
    m = re.search(r"^OPTFLAGS\s*\?=\s*(.*)$", text, re.M)
    return m.group(1).strip() if m else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--profiles", default="ci,full", help="comma list (default ci,full)")
    ap.add_argument("--sessions", type=int, default=5, help="sessions per profile (default 5)")
    ap.add_argument("--out", default=str(bench.BASELINE))
    ap.add_argument("--allow-any-build", action="store_true",
                    help="accept an engine not built with the Makefile's default flags")
    args = ap.parse_args(argv)
    profiles = [p for p in args.profiles.split(",") if p]
    for p in profiles:
        if p not in bench.PROFILES:
            ap.error(f"unknown profile '{p}'")

    try:
        old = json.load(open(args.out))
    except (OSError, ValueError):
        old = {}
    new = {
        "about": "Baseline of the benchmark gate (benchmarks/check.py, docs/BENCHMARKS.md). "
                 "Written by benchmarks/refresh.py; do not edit by hand.",
        "created": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "gate": {"counter_margin": bench.COUNTER_MARGIN, "rate_margin": bench.RATE_MARGIN,
                 "overall_margin": bench.OVERALL_MARGIN},
        "machine": bench.machine_note(),
        "profiles": dict(old.get("profiles", {})),
    }
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="hdmd-refresh-"))
    for prof in profiles:
        sessions = []
        for k in range(args.sessions):
            out = tmp / f"{prof}-{k}.json"
            print(f"refresh: profile {prof}, session {k + 1} of {args.sessions}", flush=True)
            if run_benchmarks(prof, 0, out) != 0:
                print("refresh: the benchmarks failed; baseline unchanged")
                return 2
            sessions.append(bench.load_result(out)[0])
        first = sessions[0]
        build = next(iter(first.values()))["build"]
        want = default_optflags()
        if not args.allow_any_build and build["flags"].strip() != want:
            print(f"refresh: the engine was built with '{build['flags'].strip()}', not the "
                  f"default '{want}': rebuild with `make -C engine` (or --allow-any-build)")
            return 2
        scenes = {}
        for key, rec in first.items():
            for s in sessions[1:]:
                if s[key]["counts"] != rec["counts"]:
                    print(f"refresh: {key}: counters differ between sessions "
                          f"({rec['counts']} vs {s[key]['counts']}): not deterministic")
                    return 2
            scores = [s[key]["score"] for s in sessions]
            scenes[key] = {
                "population": rec["population"], "method": rec["method"],
                "table1_row": rec["table1_row"], "options": rec["options"],
                "seed": rec["seed"], "n": rec["n"], "warmup_collisions": rec["warmup_collisions"],
                "generated_sha256": rec["generated_sha256"],
                "warmed_sha256": rec["warmed_sha256"],
                "collisions": rec["collisions"], "counts": rec["counts"],
                "per_collision": rec["per_collision"],
                "score": statistics.median(scores),
                "session_scores": scores,
                "best_rate_median": statistics.median(s[key]["best_rate"] for s in sessions),
            }
            spread = max(scores) / min(scores) - 1
            print(f"  {key:<24} score {statistics.median(scores):.4g}  sessions "
                  f"{', '.join(f'{x:.4g}' for x in scores)}  (spread {100 * spread:.1f}%)")
        new["profiles"][prof] = {"rounds": bench.PROFILES[prof]["rounds"],
                                 "sessions": args.sessions, "scenes": scenes}
        new["engine_build"] = build
        new["kernel"] = next(iter(first.values()))["kernel"]
    with open(args.out + ".tmp", "w") as f:
        json.dump(new, f, indent=1, sort_keys=False)
        f.write("\n")
    pathlib.Path(args.out + ".tmp").replace(args.out)
    print(f"refresh: wrote {args.out}; review `git diff` and commit it with the reason")
    return 0


if __name__ == "__main__":
    sys.exit(main())
