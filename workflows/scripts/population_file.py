#!/usr/bin/env python3
"""Write a population file for `hdmd generate --population FILE` (docs/POPULATIONS.md):
a Table 1 row's size distribution grown to N disks at the row's own area fraction.

The row's text comes from the engine (`hdmd generate --population ROW
--print-population`); every `count` is multiplied by k = N / N_row and the box
sides by sqrt(k), so the area fraction and the size distribution stay the row's."""
import argparse
import math
import os
import re
import subprocess
import sys

from hdmdpy.common import InputError, atomic_write_text, die


def builtin_text(engine, like):
    p = subprocess.run([engine, "generate", "--population", like, "--seed", "0",
                        "--out", os.devnull, "--print-population"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise InputError(f"--like: the engine does not know population '{like}': "
                         f"{p.stderr.strip()}")
    return p.stdout


def grow(text, n, name):
    """The row's population text with N disks in all: counts x k, box x sqrt(k)."""
    counts = [int(m) for m in re.findall(r"^\s*count\s*=\s*(\d+)", text, flags=re.M)]
    if not counts:
        raise InputError("the population text has no 'count' line")
    n_row = sum(counts)
    k = n / n_row
    out, total = [], 0
    for line in text.splitlines():
        key, eq, val = line.partition("=")
        key = key.strip()
        if eq and key == "name":
            line = f"name = {name}"
        elif eq and key == "box":
            sides = [float(v) * math.sqrt(k) for v in val.split()]
            line = "box = " + " ".join(repr(v) for v in sides)
        elif eq and key == "count":
            c = int(round(int(val) * k))
            total += c
            line = f"count = {c}"
        out.append(line)
    head = [f"# {name}: {n_row} -> {total} disks (k = {k:.6g}), same area fraction and sizes"]
    return "\n".join(head + out) + "\n", total


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine", required=True)
    ap.add_argument("--like", required=True, help="a built-in population (Table 1 row)")
    ap.add_argument("--n", type=int, required=True, help="number of disks wanted")
    ap.add_argument("--name", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.n < 2:
        die(f"--n: '{a.n}' must be at least 2")
    try:
        text, total = grow(builtin_text(a.engine, a.like), a.n, a.name)
    except InputError as e:
        die(str(e))
    atomic_write_text(a.out, text)
    print(f"[population] {a.name}: {total} disks like {a.like} -> {a.out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
