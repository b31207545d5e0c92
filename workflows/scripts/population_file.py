#!/usr/bin/env python3
"""Write a population file for `hdmd generate --population FILE` (docs/POPULATIONS.md):
a Table 1 row's size distribution at N disks, in a square box grown so that the
area fraction stays that of the row (box side 220 * sqrt(N / N_row))."""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import atomic_write_text, die  # noqa: E402

ROW_N = {"mono": 10000, "lognormal": 10000}


def population_text(like, n, name):
    side = 220.0 * math.sqrt(n / ROW_N[like])
    head = [f"# {name}: Table 1 row '{like}' grown to N = {n} at the same area fraction",
            f"name = {name}", f"box = {side!r} {side!r}", ""]
    if like == "mono":
        body = ["[fixed]", f"count = {n}", "diameter = 0.99"]
    elif like == "lognormal":
        body = ["[lognormal]", f"count = {n}", "median = 1", "sigma_g = 1.45"]
    else:
        raise ValueError(like)
    return "\n".join(head + body) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--engine", help="unused; the engine the file is written for")
    ap.add_argument("--like", required=True)
    ap.add_argument("--n", type=int, required=True)
    ap.add_argument("--name", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.like not in ROW_N:
        die(f"--like: '{a.like}' is not one of {', '.join(ROW_N)}")
    if a.n < 2:
        die(f"--n: '{a.n}' must be at least 2")
    atomic_write_text(a.out, population_text(a.like, a.n, a.name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
