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
    .venv/bin/python benchmarks/latency.py --sizes 512M --chains 1,2,4,8,12,16,24,32

Every size runs with transparent huge pages asked for (as the engine's big
arrays are); the largest also with 4 KB pages.  --chains runs, at the
largest size with huge pages, that many independent chases side by side:
ns per load falls until the misses in flight reach the machine's limit, and
"in flight" = (one chain's ns per load) / (ns per load with k chains) says
how many overlap -- the memory parallelism the floor argument divides by.
Results: results/bench/latency.json (and a table on stdout).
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
    ap.add_argument("--chains", default="1",
                    help="independent chases side by side at the largest size, comma-separated (1 to 64)")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench" / "latency.json"))
    a = ap.parse_args()
    if a.repeats < 1:
        die(f"latency: --repeats = {a.repeats}: give at least 1")
    if a.steps < 1:
        die(f"latency: --steps = {a.steps}: give at least 1")
    sizes = [parse_size(s) for s in a.sizes.split(",") if s.strip()]
    if not sizes or min(sizes) < 128:
        die(f"latency: --sizes = {a.sizes!r}: give sizes of at least 128 bytes")
    try:
        chains = sorted({int(c) for c in a.chains.split(",") if c.strip()} | {1})
    except ValueError:
        die(f"latency: --chains = {a.chains!r}: give counts from 1 to 64, comma-separated")
    if chains[0] < 1 or chains[-1] > 64:
        die(f"latency: --chains = {a.chains!r}: give counts from 1 to 64, comma-separated")
    exe = compile_reference(SRC, ROOT / "results" / "bench", "hdmd-bench-latency")
    runs = [(s, "huge", 1) for s in sizes] + [(max(sizes), "small", 1)]
    runs += [(max(sizes), "huge", c) for c in chains if c > 1]
    load0, t0 = load_average(), time.time()
    best = {}
    for r in range(a.repeats):
        for size, pages, k in runs:
            ns = run_reference(exe, size, pages, a.steps, k, what="latency")["ns_per_load"]
            best[(size, pages, k)] = min(best.get((size, pages, k), ns), ns)
            print(f"[latency] round {r + 1}/{a.repeats} {size} B {pages} x{k}: {ns:.1f} ns", file=sys.stderr)
    one = best[(max(sizes), "huge", 1)]
    rows = [{"bytes": s, "pages": p, "chains": k, "ns_per_load": best[(s, p, k)],
             "in_flight": one / best[(s, p, k)] if k > 1 else 1.0} for s, p, k in runs]
    out = {"cpu": cpu_info(), "load_before": load0, "load_after": load_average(), "repeats": a.repeats,
           "steps": a.steps, "seconds": time.time() - t0, "rows": rows,
           "command": " ".join([os.path.relpath(sys.argv[0], ROOT), *sys.argv[1:]])}
    atomic_write_json(a.out, out)
    print(f"memory latency, ns per dependent load (best of {a.repeats}; load {load0} -> {out['load_after']}):")
    for row in rows:
        side = f"  {row['chains']:2d} chains side by side: {row['in_flight']:5.1f} in flight" if row["chains"] > 1 else ""
        print(f"  {row['bytes'] / 2**20:10.3f} MB  {row['pages']:5s}  {row['ns_per_load']:7.1f} ns{side}")
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
