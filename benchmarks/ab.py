#!/usr/bin/env python3
"""Interleaved A/B of engine builds on one scene: CPU-time rates
(`collisions_per_cpu_second`), best of --repeats rounds, every round running
each engine in turn, so that a change of machine load hits them alike.  A
benchmark, not a test: it prints the rates and their ratios to the first
engine, and judges nothing.  The states and runs are the speed table's (hdmdpy.bench: seed 1,
warmed up by N + 1 collisions, `--observe none`).

    .venv/bin/python benchmarks/ab.py OLD/hdmd engine/bin/hdmd                      # row 1, s = 1
    .venv/bin/python benchmarks/ab.py --population mono+200lin --repeats 7 OLD NEW
    .venv/bin/python benchmarks/ab.py --population mono --n 2000000 --collisions 2000000 OLD NEW
    .venv/bin/python benchmarks/ab.py --args "--method standard --cell-factor 1" --population mono+1x50 \\
        --collisions 3000 OLD NEW
"""
import argparse
import pathlib
import shlex
import sys

from hdmdpy.bench import ROOT, speed_run, speed_state


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("engines", nargs="+", help="hdmd binaries; ratios are to the first")
    ap.add_argument("--population", default="mono", help="a built-in population (hdmd generate --population)")
    ap.add_argument("--n", type=int, help="grow the population to n disks at the same density (N-scaling)")
    ap.add_argument("--args", default="--method generalized --scale 1", help="the `hdmd run` options")
    ap.add_argument("--collisions", type=int, default=2000000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--work", default=str(ROOT / "results" / "bench" / "states"))
    a = ap.parse_args()
    if len(a.engines) < 2:
        sys.exit("ab: give at least two engines")
    for e in a.engines:
        if not pathlib.Path(e).is_file():
            sys.exit(f"ab: engine {e!r}: no such file")
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    path = speed_state(a.engines[0], work, a.population, a.n)
    with open(path) as f:
        n = int(f.readline())
    args = shlex.split(a.args)
    best = {e: 0.0 for e in a.engines}
    for r in range(a.repeats):
        for e in a.engines:
            s = speed_run(e, path, args, a.collisions, n, [])
            best[e] = max(best[e], s["collisions_per_cpu_second"])
            print(f"[ab] round {r + 1}/{a.repeats} {e}: {s['collisions_per_cpu_second'] / 1e6:.3f} M coll/CPU-s",
                  file=sys.stderr)
    b0 = best[a.engines[0]]
    print(f"{a.population}{'' if a.n is None else f'-{a.n}'} {a.args}, {a.collisions} collisions, "
          f"best of {a.repeats}:")
    for e in a.engines:
        print(f"  {best[e] / 1e6:8.3f} M coll/CPU-s  x{best[e] / b0:5.2f}  {e}")


if __name__ == "__main__":
    main()
