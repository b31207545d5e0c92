"""Reading and writing the engine's file formats from Python, independently
of the engine (docs/INTERFACE.md).  Used by tests and by the workflow."""
import json
import shlex

import numpy as np


def _parse_header(line):
    out = {}
    for tok in shlex.split(line):
        if "=" in tok:
            k, v = tok.split("=", 1)
            out[k] = v
    return out


def read_xyz(path):
    """Return dict with keys: n, lx, ly, time, header (dict), id, x, y, vx, vy,
    radius, mass (numpy arrays, float64 parsed from the 17-digit text)."""
    with open(path) as f:
        n = int(f.readline())
        header = _parse_header(f.readline())
        lat = [float(v) for v in header["Lattice"].split()]
        props = header["Properties"].split(":")
        cols = []
        for k in range(0, len(props), 3):
            name, _typ, cnt = props[k], props[k + 1], int(props[k + 2])
            cols.append((name, cnt))
        data = np.loadtxt(f, ndmin=2, dtype=np.float64) if n else np.zeros((0, 1))
    if data.shape[0] != n:
        raise ValueError(f"{path}: expected {n} rows, got {data.shape[0]}")
    out = {"n": n, "lx": lat[0], "ly": lat[4], "time": float(header.get("Time", 0)),
           "header": header}
    c = 0
    for name, cnt in cols:
        block = data[:, c:c + cnt]
        c += cnt
        if name == "id":
            out["id"] = block[:, 0].astype(np.int64)
        elif name == "pos":
            out["x"], out["y"] = block[:, 0].copy(), block[:, 1].copy()
        elif name == "velo":
            out["vx"], out["vy"] = block[:, 0].copy(), block[:, 1].copy()
        else:
            out[name] = block[:, 0].copy()
    return out


def write_xyz(path, lx, ly, x, y, vx, vy, radius, mass, ids=None, time=0.0, **meta):
    """Write a state file the engine reads (3-component pos/velo, z = 0)."""
    n = len(x)
    ids = np.arange(n) if ids is None else ids
    extra = " ".join(f"{k}={v}" for k, v in meta.items())
    with open(path, "w") as f:
        f.write(f"{n}\n")
        f.write(f'Lattice="{float(lx)!r} 0 0 0 {float(ly)!r} 0 0 0 1" '
                "Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 "
                f'Time={float(time)!r} pbc="T T F" {extra}\n')
        for k in range(n):
            f.write(f"{int(ids[k])} {float(x[k])!r} {float(y[k])!r} 0 "
                    f"{float(vx[k])!r} {float(vy[k])!r} 0 "
                    f"{float(radius[k])!r} {float(mass[k])!r}\n")


def read_events(path):
    """Event log -> (times float64 array, pairs int64 array of shape (n, 2))."""
    arr = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if arr.size == 0:
        return np.zeros(0), np.zeros((0, 2), dtype=np.int64)
    return arr[:, 0], arr[:, 1:3].astype(np.int64)


def read_summary(path):
    with open(path) as f:
        return json.load(f)


def max_overlap(state):
    """Largest (r_i + r_j - distance) over all pairs, periodic; 0 if none.
    Independent of the engine: scipy's periodic KD-tree."""
    from scipy.spatial import cKDTree
    lx, ly = state["lx"], state["ly"]
    pts = np.column_stack([np.mod(state["x"], lx), np.mod(state["y"], ly)])
    pts[:, 0] = np.where(pts[:, 0] >= lx, 0.0, pts[:, 0])
    pts[:, 1] = np.where(pts[:, 1] >= ly, 0.0, pts[:, 1])
    r = state["radius"]
    tree = cKDTree(pts, boxsize=[lx, ly])
    pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
    if len(pairs) == 0:
        return 0.0
    d = pts[pairs[:, 0]] - pts[pairs[:, 1]]
    d[:, 0] -= lx * np.round(d[:, 0] / lx)
    d[:, 1] -= ly * np.round(d[:, 1] / ly)
    dist = np.hypot(d[:, 0], d[:, 1])
    ov = r[pairs[:, 0]] + r[pairs[:, 1]] - dist
    return max(0.0, float(ov.max()))


def henderson_Z(eta):
    """Henderson (1975) hard-disk equation of state."""
    return (1.0 + eta * eta / 8.0) / (1.0 - eta) ** 2
