#!/usr/bin/env python3
"""The engine's speed table (issue 9): every row measured in one run, as
CPU-time rates (collisions of the measurement phase per CPU second of it,
`collisions_per_cpu_second` in the summary), best of --repeats runs, runs of
the different rows interleaved so that a change of machine load hits them
all alike.  A benchmark, not a test: it prints and writes numbers, it judges
nothing (the CI gate is benchmarks/check.py).

    .venv/bin/python benchmarks/speed_table.py                # the full table (4.5 min on the AMD VM, 2026-12-22)
    .venv/bin/python benchmarks/speed_table.py --quick        # small N and short runs (about 2 min)
    .venv/bin/python benchmarks/speed_table.py --engine B     # another build (e.g. a kernel A/B)

Rows (the issue's table):
  row1        Table 1 row 1 (mono), generalized, best of s in {0.75, 1}
  nscale      mono at row 1's density, s = 1, N = 10^4 .. 2 x 10^6: rate(N) / rate(10^4)
  nscale_best the same at each N's best s of {0.75, 1} (not a row of the issue's table: where
              the run is memory-bound, fewer crossings a collision pay more than the pair
              checks they cost, so the best s moves with N)
  memory      peak RSS per disk at the largest N
  std_checks  row 2 (mono+1x50), standard, cell factor 1: pair checks per CPU second
  row4        row 4 (mono+200lin) over row 1, generalized, each at its best s
  rows235     rows 2, 3 and 5 over row 1, each at its best s
States are `hdmd generate --population ROW --seed 1` (N-scaling: the
population files of workflows/scripts/population_file.py), warmed up by
N + 1 collisions in the same run (--warmup), so every run starts alike.
Results: results/bench/speed_table.json (and the table on stdout).
"""
import argparse
import os
import pathlib
import sys
import time

from hdmdpy.bench import speed_run as run
from hdmdpy.bench import speed_state as state
from hdmdpy.common import atomic_write_json
from hdmdpy.machine import cpu_info, load_average

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCALES = {"mono": (0.75, 1), "mono+1x50": (0.75, 1), "mono+30lin": (0.75, 1),
          "mono+200lin": (0.5, 0.75, 1), "lognormal": (0.5, 0.75)}
BARS = {"row1": (2.0, 3.0), "nscale": (0.5, 0.8), "memory": (300, 150), "std_checks": (300e6, 600e6),
        "row4": (0.76, 0.85), "row2": (0.93, 0.97), "row3": (0.92, 0.97), "row5": (0.65, 0.80)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine", default=str(ROOT / "engine" / "bin" / "hdmd"),
                    help="the hdmd binary to measure (default: engine/bin/hdmd)")
    ap.add_argument("--extra", default="", help="more `hdmd run` options for every run (e.g. '--kernel scalar')")
    ap.add_argument("--repeats", type=int, default=3, help="rounds; each row's best is taken (default 3)")
    ap.add_argument("--quick", action="store_true", help="N up to 10^5 and shorter runs (a smoke test)")
    ap.add_argument("--work", default=str(ROOT / "results" / "bench" / "states"),
                    help="where the generated states and the runs' summaries go (default: results/bench/states)")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench" / "speed_table.json"),
                    help="the table as JSON (default: results/bench/speed_table.json)")
    a = ap.parse_args()
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    extra = a.extra.split()
    coll = 300000 if a.quick else 2000000
    ns = [10000, 100000] if a.quick else [10000, 100000, 500000, 2000000]

    # (key, state, run args, collisions, n)
    jobs = []
    for pop, scales in SCALES.items():
        p = state(a.engine, work, pop)
        n = int(p.read_text().split("\n", 1)[0])
        for s in scales:
            jobs.append(((pop, s), p, ["--method", "generalized", "--scale", s], coll, n))
    p2 = state(a.engine, work, "mono+1x50")
    jobs.append((("std", 1), p2, ["--method", "standard", "--cell-factor", 1], 300 if a.quick else 3000, 10001))
    for n in ns[1:]:
        for s in SCALES["mono"]:
            jobs.append((("N", n, s), state(a.engine, work, "mono", n), ["--method", "generalized", "--scale", s],
                         max(coll, n), n))
    best, summ = {}, {}
    t0, load0 = time.time(), load_average()
    for r in range(a.repeats):
        for key, p, args, c, n in jobs:
            s = run(a.engine, p, args, c, n, extra)
            rate = s["collisions_per_cpu_second"]
            if rate > best.get(key, 0):
                best[key], summ[key] = rate, s
            print(f"[speed] round {r + 1}/{a.repeats} {key}: {rate / 1e6:.3f} M coll/CPU-s", file=sys.stderr)

    def top(pop):
        return max((best[(pop, s)], s) for s in SCALES[pop])

    r1, s1 = top("mono")
    rows = {"row1": {"value": r1, "unit": "coll/s", "best_scale": s1}}
    rates_n = {10000: best[("mono", 1)], **{n: best[("N", n, 1)] for n in ns[1:]}}
    rows["nscale"] = {"value": rates_n[ns[-1]] / rates_n[10000], "n": ns[-1],
                      "rates": {str(k): v for k, v in rates_n.items()}}
    best_n = {10000: (r1, s1), **{n: max((best[("N", n, s)], s) for s in SCALES["mono"]) for n in ns[1:]}}
    rows["nscale_best"] = {"value": best_n[ns[-1]][0] / r1, "n": ns[-1],
                           "rates": {str(k): v[0] for k, v in best_n.items()},
                           "best_scales": {str(k): v[1] for k, v in best_n.items()}}
    big = summ[("N", ns[-1], 1)]
    rows["memory"] = {"value": big["peak_rss_bytes"] / big["n"], "unit": "bytes/disk", "n": big["n"]}
    st = summ[("std", 1)]
    rows["std_checks"] = {"value": st["pair_checks"] / st["cpu_seconds"], "unit": "pair checks/CPU-s",
                          "checks_per_collision": st["pair_checks"] / st["collisions"]}
    for row, pop in (("row2", "mono+1x50"), ("row3", "mono+30lin"), ("row4", "mono+200lin"), ("row5", "lognormal")):
        r, s = top(pop)
        rows[row] = {"value": r / r1, "rate": r, "best_scale": s}
    out = {"engine": a.engine, "extra": a.extra, "repeats": a.repeats, "quick": a.quick,
           "kernel": summ[("mono", 1)].get("kernel"), "cpu": cpu_info(), "load_before": load0,
           "load_after": load_average(), "seconds": time.time() - t0, "rows": rows,
           "bars": {k: {"bar": v[0], "aim": v[1]} for k, v in BARS.items()},
           "command": " ".join([os.path.relpath(sys.argv[0], ROOT), *sys.argv[1:]])}
    atomic_write_json(a.out, out)
    quick = " QUICK (N <= 10^5, short runs: a smoke test, not issue 9's table)" if a.quick else ""
    print(f"speed table{quick} "
          f"({a.engine} {a.extra}; kernel {out['kernel']}; best of {a.repeats}; "
          f"load {load0:.2f} -> {out['load_after']:.2f}):")
    for k, v in rows.items():
        bar = None if a.quick else BARS.get(k)  # the bars are for the full table (N to 2 x 10^6)
        extra_txt = f"  (s = {v['best_scale']})" if "best_scale" in v else ""
        print(f"  {k:11s} {v['value']:12.4g} {v.get('unit', 'ratio'):18s}"
              f"{'' if not bar else f' bar {bar[0]:.3g}, aim {bar[1]:.3g}'}{extra_txt}")
    print("  N-scaling rates (M coll/CPU-s): "
          + ", ".join(f"{k}: {v / 1e6:.3f}" for k, v in rates_n.items()))
    print("  at each N's best s: "
          + ", ".join(f"{k}: {v[0] / 1e6:.3f} (s = {v[1]})" for k, v in best_n.items()))
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
