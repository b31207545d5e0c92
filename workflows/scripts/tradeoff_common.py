"""Helpers of the trade-off study's scripts (workflows/tradeoff.smk): atomic writes,
reading the engine's files.  Kept apart from common.py so the two workflows can
change independently; only the atomic writer is shared."""
import json
import math
import os


# one atomic writer for both workflows (common.py is stdlib-only)
from common import atomic_write_text  # noqa: E402,F401


def _clean(o):
    """NaN and inf become None (JSON has neither)."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if hasattr(o, "item") and callable(o.item):  # numpy scalars
        return _clean(o.item())
    return o


def atomic_write_json(path, obj):
    atomic_write_text(path, json.dumps(_clean(obj), indent=2) + "\n")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_state(path):
    """(n, lx, ly, columns dict of lists) of an extended XYZ state (docs/INTERFACE.md)."""
    with open(path) as f:
        n = int(f.readline())
        header = f.readline()
        lat = header.split('Lattice="', 1)[1].split('"', 1)[0].split()
        lx, ly = float(lat[0]), float(lat[4])
        cols = {"id": [], "x": [], "y": [], "vx": [], "vy": [], "radius": [], "mass": []}
        for _ in range(n):
            p = f.readline().split()
            cols["id"].append(int(p[0]))
            cols["x"].append(float(p[1]))
            cols["y"].append(float(p[2]))
            cols["vx"].append(float(p[4]))
            cols["vy"].append(float(p[5]))
            cols["radius"].append(float(p[7]))
            cols["mass"].append(float(p[8]))
    return n, lx, ly, cols


def henderson_z(eta):
    """Henderson's equation of state of hard disks: Z = (1 + eta^2 / 8) / (1 - eta)^2."""
    return (1.0 + eta * eta / 8.0) / (1.0 - eta) ** 2


def read_events(path):
    """The event log as lists (t, i, j) (docs/INTERFACE.md: header time,i,j)."""
    t, a, b = [], [], []
    with open(path) as f:
        head = f.readline().strip()
        if head and head != "time,i,j":
            raise ValueError(f"{path}: header '{head}' is not 'time,i,j'")
        for line in f:
            x, y, z = line.split(",")
            t.append(float(x))
            a.append(int(y))
            b.append(int(z))
    return t, a, b
