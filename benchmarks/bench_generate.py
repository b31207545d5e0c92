#!/usr/bin/env python3
"""Time `hdmd generate` against issue 3's speed goals.

    python3 benchmarks/bench_generate.py [--hdmd engine/bin/hdmd] [--seeds 1 2 3]
                                         [--skip-large] [--json OUT.json]

Goals: Table 1 rows 1, 2, 3, 5 under 1 s each; row 4 (compression) under
1 min; 2,000,000 disks at row 1's density (box 220 sqrt(200)) under 30 s.
Times are wall-clock seconds of the whole command (parsing, placement,
velocities, the final checks and writing the file), one run per seed.
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
GOALS = {"mono": 1.0, "mono+1x50": 1.0, "mono+30lin": 1.0, "lognormal": 1.0,
         "mono+200lin": 60.0, "mono-2M": 30.0}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hdmd", default=str(ROOT / "engine" / "bin" / "hdmd"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--skip-large", action="store_true", help="leave out the 2,000,000-disk case")
    ap.add_argument("--json", help="write the measurements here")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        side = 220 * math.sqrt(200)
        big = tmp / "mono-2M.pop"
        big.write_text(f"name = mono-2M\nbox = {side!r} {side!r}\n[fixed]\ncount = 2000000\ndiameter = 0.99\n")
        cases = [(n, n) for n in ["mono", "mono+1x50", "mono+30lin", "lognormal", "mono+200lin"]]
        if not a.skip_large:
            cases.append(("mono-2M", str(big)))
        for name, pop in cases:
            for seed in a.seeds:
                out, rep = tmp / "s.xyz", tmp / "s.json"
                t0 = time.monotonic()
                subprocess.run([a.hdmd, "generate", "--population", pop, "--seed", str(seed),
                                "--out", str(out), "--report", str(rep), "--quiet"], check=True)
                wall = time.monotonic() - t0
                r = json.loads(rep.read_text())
                comp = r.get("compression") or {}
                rows.append({"population": name, "seed": seed, "n": r["n"], "wall_seconds": wall,
                             "area_fraction": r["area_fraction"], "placement": r["placement"],
                             "compression_collisions": comp.get("collisions"),
                             "compression_seconds": comp.get("seconds"),
                             "goal_seconds": GOALS[name], "ok": wall < GOALS[name]})
                print(f"{name:12s} seed {seed:3d}  n {r['n']:8d}  phi {r['area_fraction']:.4f}  "
                      f"{r['placement']:11s}  {wall:7.2f} s  (goal < {GOALS[name]:g} s)"
                      + (f"  compression {comp['collisions']} collisions" if comp else ""),
                      flush=True)
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0 if all(r["ok"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
