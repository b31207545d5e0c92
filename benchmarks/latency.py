#!/usr/bin/env python3
"""This machine's memory latency by level: a pointer chase over working sets
from the L2's size to far beyond the L3 (benchmarks/reference/latency.c),
nanoseconds per dependent load, best of --repeats.  The input of the floor
argument in docs/ENGINE.md ("Where the floors are"): an event that must wait
for k misses it could not ask for in advance takes at least k times the
latency of the level its data lives in.  A benchmark, not a test: it prints
and writes numbers, it judges nothing.

    .venv/bin/python benchmarks/latency.py                      # 256 KB .. 512 MB (about 1 min)
    .venv/bin/python benchmarks/latency.py --sizes 64K,2M --repeats 1

Every size runs with transparent huge pages asked for (as the engine's big
arrays are); the largest also with 4 KB pages.  Results:
results/bench/latency.json (and a table on stdout).
"""
import argparse
import os
import sys
import time

from hdmdpy.bench import BENCH, ROOT, compile_reference, run_reference
from hdmdpy.common import atomic_write_json, die
from hdmdpy.machine import cpu_info, load_average

SRC = BENCH / "reference" / "latency.c"
UNITS = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}


def parse_size(text):
    """'256K', '2M', '1G' or a number of bytes."""
    t = text.strip().upper()
    try:
        if t and t[-1] in UNITS:
            return int(float(t[:-1]) * UNITS[t[-1]])
        return int(t)
    except ValueError:
        die(f"latency: --sizes: {text!r} is not a size (e.g. 256K, 2M, 1G)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="256K,2M,8M,32M,512M", help="working sets, comma-separated")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=10000000, help="dependent loads timed per run")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench" / "latency.json"))
    a = ap.parse_args()
    if a.repeats < 1:
        die(f"latency: --repeats = {a.repeats}: give at least 1")
    if a.steps < 1:
        die(f"latency: --steps = {a.steps}: give at least 1")
    sizes = [parse_size(s) for s in a.sizes.split(",") if s.strip()]
    if not sizes or min(sizes) < 128:
        die(f"latency: --sizes = {a.sizes!r}: give sizes of at least 128 bytes")
    exe = compile_reference(SRC, ROOT / "results" / "bench", "hdmd-bench-latency")
    runs = [(s, "huge") for s in sizes] + [(max(sizes), "small")]
    load0, t0 = load_average(), time.time()
    best = {}
    for r in range(a.repeats):
        for size, pages in runs:
            ns = run_reference(exe, size, pages, a.steps, what="latency")["ns_per_load"]
            best[(size, pages)] = min(best.get((size, pages), ns), ns)
            print(f"[latency] round {r + 1}/{a.repeats} {size} B {pages}: {ns:.1f} ns", file=sys.stderr)
    rows = [{"bytes": s, "pages": p, "ns_per_load": best[(s, p)]} for s, p in runs]
    out = {"cpu": cpu_info(), "load_before": load0, "load_after": load_average(), "repeats": a.repeats,
           "steps": a.steps, "seconds": time.time() - t0, "rows": rows,
           "command": " ".join([os.path.relpath(sys.argv[0], ROOT), *sys.argv[1:]])}
    atomic_write_json(a.out, out)
    print(f"memory latency, ns per dependent load (best of {a.repeats}; load {load0} -> {out['load_after']}):")
    for row in rows:
        print(f"  {row['bytes'] / 2**20:10.3f} MB  {row['pages']:5s}  {row['ns_per_load']:7.1f} ns")
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
