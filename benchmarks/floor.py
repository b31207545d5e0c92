#!/usr/bin/env python3
"""The memory touches of the engine's event alone, at each N: what an event
loop that takes events in time order pays for memory on this machine, with
no look-ahead (chain) and with an ideal one fed by the known stream of
events (pipeline).  benchmarks/reference/eventloop.c says what it touches.
The input of docs/ENGINE.md's floor argument ("Where the floors are"; the
seventh pass of docs/PERFORMANCE-LOG.md), beside benchmarks/latency.py.  A
benchmark, not a test: it prints and writes numbers, it judges nothing.

    .venv/bin/python benchmarks/floor.py                       # N = 10^4, 10^5, 2 x 10^6 (about 1 min)
    .venv/bin/python benchmarks/floor.py --sizes 10000,500000 --repeats 5
    .venv/bin/python benchmarks/floor.py --depths 4:2:1,8:4:2,16:8:4   # the pipeline's stages deeper

--depths R:C:B gives the pipeline's stages in events ahead: the records of
the event R ahead, the cells of the event C ahead, the bodies of the event B
ahead (4:2:1, the depth the engine's look-ahead can count on, by default).

Results: results/bench/floor.json (and a table on stdout): ns an event per
N and mode, best of --repeats, and each mode's rate at N over its rate at
the smallest N (the N-scaling of issue 9's table, for the skeleton).
"""
import argparse
import os
import sys
import time

from hdmdpy.bench import BENCH, ROOT, compile_reference, run_reference
from hdmdpy.common import atomic_write_json, die
from hdmdpy.machine import cpu_info, load_average

SRC = BENCH / "reference" / "eventloop.c"


def parse_depths(text):
    """'4:2:1,8:4:2' -> [(4, 2, 1), (8, 4, 2)], each R > C > B >= 1 (the program checks too)."""
    out = []
    for part in (p.strip() for p in text.split(",")):
        try:
            d = tuple(int(v) for v in part.split(":"))
        except ValueError:
            d = ()
        if len(d) != 3 or not (d[0] > d[1] > d[2] >= 1) or d[0] > 60:
            die(f"floor: --depths: {part!r}: give R:C:B with 60 >= R > C > B >= 1 (e.g. 4:2:1)")
        out.append(d)
    if not out:
        die(f"floor: --depths = {text!r}: give at least one R:C:B")
    return out


def parse_n(text):
    try:
        n = int(float(text))
    except ValueError:
        die(f"floor: --sizes: {text!r} is not a number of disks (e.g. 10000, 2e6)")
    if n < 16:
        die(f"floor: --sizes: {text!r}: give at least 16 disks")
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="10000,100000,2000000", help="numbers of disks, comma-separated")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--events", type=int, default=10000000, help="events timed per run")
    ap.add_argument("--depths", default="4:2:1", help="the pipeline's stages R:C:B, comma-separated")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench" / "floor.json"))
    a = ap.parse_args()
    if a.repeats < 1:
        die(f"floor: --repeats = {a.repeats}: give at least 1")
    if a.events < 1:
        die(f"floor: --events = {a.events}: give at least 1")
    sizes = [parse_n(s) for s in a.sizes.split(",") if s.strip()]
    if not sizes:
        die(f"floor: --sizes = {a.sizes!r}: give at least one size")
    modes = [("chain", ())] + [("pipeline", d) for d in parse_depths(a.depths)]
    exe = compile_reference(SRC, ROOT / "results" / "bench", "hdmd-bench-eventloop")
    load0, t0 = load_average(), time.time()
    best = {}
    for r in range(a.repeats):
        for n in sizes:
            for mode, dep in modes:
                ns = run_reference(exe, n, mode, a.events, *dep, what="floor")["ns_per_event"]
                best[(n, mode, dep)] = min(best.get((n, mode, dep), ns), ns)
                name = mode + (" " + ":".join(map(str, dep)) if dep else "")
                print(f"[floor] round {r + 1}/{a.repeats} N = {n} {name}: {ns:.1f} ns", file=sys.stderr)
    n0 = min(sizes)
    rows = [{"n": n, "mode": m, "depths": list(dep) or None, "ns_per_event": best[(n, m, dep)],
             "rate_over_smallest": best[(n0, m, dep)] / best[(n, m, dep)]}
            for n in sizes for m, dep in modes]
    out = {"cpu": cpu_info(), "load_before": load0, "load_after": load_average(), "repeats": a.repeats,
           "events": a.events, "seconds": time.time() - t0, "rows": rows,
           "command": " ".join([os.path.relpath(sys.argv[0], ROOT), *sys.argv[1:]])}
    atomic_write_json(a.out, out)
    print(f"the event's memory touches alone, ns an event (best of {a.repeats}; load {load0} -> {out['load_after']}):")
    for row in rows:
        name = row["mode"] + (" " + ":".join(map(str, row["depths"])) if row["depths"] else "")
        print(f"  N = {row['n']:>9}  {name:14s}  {row['ns_per_event']:7.1f} ns"
              f"  rate / rate(N = {n0}) {row['rate_over_smallest']:.3f}")
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
