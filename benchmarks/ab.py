#!/usr/bin/env python3
"""Interleaved A/B of engine builds on one scene: CPU-time rates
(`collisions_per_cpu_second`), best of --repeats rounds, every round running
each engine in turn, so that a change of machine load hits them alike.  A
benchmark, not a test: it prints the rates and their ratios to the first
engine (for each engine after the first, the median of the rounds' ratios too), and judges
nothing.  The states and runs are the speed table's (hdmdpy.bench: seed 1,
warmed up by N + 1 collisions, `--observe none`).

    .venv/bin/python benchmarks/ab.py OLD/hdmd engine/bin/hdmd                      # row 1, s = 1
    .venv/bin/python benchmarks/ab.py --population mono+200lin --repeats 7 OLD NEW
    .venv/bin/python benchmarks/ab.py --population mono --n 2000000 --collisions 2000000 OLD NEW
    .venv/bin/python benchmarks/ab.py --args "--method standard --cell-factor 1" --population mono+1x50 \\
        --collisions 3000 OLD NEW
    .venv/bin/python benchmarks/ab.py --side-by-side --population mono --n 2000000 --repeats 4 OLD NEW

--side-by-side runs two engines at the same time, one a core (the cores swapped every round), and
prints each round's ratio, their median and their geometric mean: a neighbour's spell on a shared
host then slows both alike, where in turn it slows whichever runs during it (docs/PERFORMANCE-LOG.md, eighth
pass: interleaved rounds at 2e6 spread by a third here).  Over an even number of rounds the
geometric mean also cancels a difference between the two cores (each engine has had each core
equally often; in one series here the rounds with the new build on the second core averaged
x1.04, those with it on the first x1.00).  The two runs share the L3 and the memory bus, so
their absolute rates are lower than alone; the ratio is the measurement of a step under a
shared cache.  A step that changes the footprint gains more there than alone (ninth pass: the
8-byte cells x1.05 side by side, x0.99 best of 12 in turn): measure such a step both ways.
"""
import argparse
import os
import pathlib
import shlex
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor

from hdmdpy.bench import add_scene_options, speed_run, speed_state


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("engines", nargs="+", help="hdmd binaries; ratios are to the first")
    add_scene_options(ap, repeats_help="rounds; each engine's best is taken")
    ap.add_argument("--side-by-side", action="store_true",
                    help="run the two engines at the same time, one a core; the rounds' ratios, their median and geometric mean")
    a = ap.parse_args()
    if len(a.engines) < 2:
        sys.exit("ab: give at least two engines")
    cpus = sorted(os.sched_getaffinity(0))
    if a.side_by_side and (len(a.engines) != 2 or len(cpus) < 2):
        sys.exit(f"ab: --side-by-side takes exactly two engines (got {len(a.engines)}) "
                 f"and two cores (this process may use {len(cpus)})")
    for e in a.engines:
        if not pathlib.Path(e).is_file():
            sys.exit(f"ab: engine {e!r}: no such file")
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    path = speed_state(a.engines[0], work, a.population, a.n)
    with open(path) as f:
        n = int(f.readline())
    args = shlex.split(a.args)
    if a.side_by_side:
        side_by_side(a, path, n, args, cpus[:2])
        return
    rates = [[] for _ in a.engines]  # by position: the same binary may be given twice
    for r in range(a.repeats):
        for k, e in enumerate(a.engines):
            s = speed_run(e, path, args, a.collisions, n, [])
            rates[k].append(s["collisions_per_cpu_second"])
            print(f"[ab] round {r + 1}/{a.repeats} {e}: {s['collisions_per_cpu_second'] / 1e6:.3f} M coll/CPU-s",
                  file=sys.stderr)
    b0 = max(rates[0])
    print(f"{scene(a)}, best of {a.repeats}:")
    for k, e in enumerate(a.engines):
        print(f"  {max(rates[k]) / 1e6:8.3f} M coll/CPU-s  x{max(rates[k]) / b0:5.2f}  {e}"
              f"{paired(rates[k], rates[0]) if k else ''}")


def paired(mine, first):
    """Each round's ratio of an engine to the first, run next to it: their median and how many are
    above 1.  On a host whose rates swing by a third within minutes the best of the rounds can come
    from one quiet minute; the rounds' ratios pair each run with its neighbour in time
    (docs/ENGINE.md, "How to measure")."""
    q = [x / y for x, y in zip(mine, first)]
    return f"  (median of the rounds' ratios x{statistics.median(q):.3f}, {sum(v > 1 for v in q)} of {len(q)} above 1)"


def scene(a):
    """The measured scene as the headings name it."""
    return f"{a.population}{'' if a.n is None else f'-{a.n}'} {a.args}, {a.collisions} collisions"


def side_by_side(a, path, n, args, cpus):
    """Rounds of the two engines at once, engine k on cpus[(k + round) % 2]; per-round ratios."""
    def one(k, r):
        os.sched_setaffinity(0, {cpus[(k + r) % 2]})  # this thread; the engine it starts inherits it
        return speed_run(a.engines[k], path, args, a.collisions, n, [], tag=f".ab{k}")

    ratios = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        for r in range(a.repeats):
            s0, s1 = pool.map(one, (0, 1), (r, r))
            r0, r1 = s0["collisions_per_cpu_second"], s1["collisions_per_cpu_second"]
            ratios.append(r1 / r0)
            print(f"[ab] round {r + 1}/{a.repeats} side by side: {r0 / 1e6:.3f} and {r1 / 1e6:.3f} "
                  f"M coll/CPU-s, x{r1 / r0:.3f}", file=sys.stderr)
    print(f"{scene(a)}, {a.repeats} rounds side by side:")
    print(f"  rounds x{' x'.join(f'{q:.3f}' for q in ratios)}")
    print(f"  median x{statistics.median(ratios):5.3f}, geometric mean x{statistics.geometric_mean(ratios):5.3f}"
          f"  {a.engines[1]} over {a.engines[0]}")


if __name__ == "__main__":
    main()
