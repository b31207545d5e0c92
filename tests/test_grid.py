"""The independent overlap grid (engine/check/grid.c) against brute force.

The grid validates every state `hdmd run` reads (the deepest overlap beyond
1e-9 of the sum of radii is refused, naming the pair) and computes the
summary's `max_overlap` and `max_overlap_pair`.  Here both are compared with
an O(N^2) check over all pairs (minimum image) on random polydisperse states:
positions anywhere (also outside the box, so that the grid's wrap is used),
pairs overlapping across the periodic boundary, and disks far larger than the
grid's cells (its cell is about one mean diameter).
"""
import re

import numpy as np
import pytest

from hdmdpy import formats, states


def brute_force(st):
    """(deepest overlap, (id_i, id_j)) over all pairs, minimum image."""
    lx, ly = st["lx"], st["ly"]
    x, y, r = (np.asarray(st[k], dtype=np.float64) for k in ("x", "y", "radius"))
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    dx -= lx * np.round(dx / lx)
    dy -= ly * np.round(dy / ly)
    ov = r[:, None] + r[None, :] - np.hypot(dx, dy)
    ov[np.tril_indices(len(r))] = -np.inf
    k = int(np.argmax(ov))
    i, j = divmod(k, len(r))
    ids = st["id"]
    return float(ov[i, j]), tuple(sorted((int(ids[i]), int(ids[j])))), float(r[i] + r[j])


def polydisperse(seed, n, L, big):
    """n disks, log-normal radii (median 0.5, sigma_g 1.6) plus `big` disks of
    radius 0.1 .. 0.24 L (up to ~25 grid cells across), at uniform positions
    shifted by whole boxes (so many lie outside [0, L))."""
    rng = np.random.default_rng(seed)
    r = 0.5 * np.exp(np.log(1.6) * rng.standard_normal(n))
    r = np.minimum(r, 0.05 * L)
    r[:big] = rng.uniform(0.1, 0.24, big) * L
    x = rng.uniform(0, L, n) + L * rng.integers(-3, 4, n)
    y = rng.uniform(0, L, n) + L * rng.integers(-3, 4, n)
    return states.make_state(L, L * rng.uniform(0.8, 1.25), x, y, r, seed=seed,
                             ids=rng.permutation(10 * n)[:n])


def run0(hdmd, tmp_path, st, tag):
    p = states.write(tmp_path / f"{tag}.xyz", st)
    out = tmp_path / f"{tag}.json"
    return hdmd_run(hdmd, p, out), out


def hdmd_run(hdmd, p, out):
    import subprocess
    return subprocess.run([hdmd, "run", "--state", str(p), "--method", "generalized", "--collisions", "0",
                           "--summary", str(out), "--quiet"], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("seed,n,big", [(1, 200, 0), (2, 300, 3), (3, 120, 8), (4, 60, 2), (5, 400, 1)])
def test_refused_overlap_is_the_deepest_pair(hdmd, tmp_path, seed, n, big):
    """Random positions overlap heavily: the run is refused, and the pair and
    depth it names are brute force's deepest."""
    st = polydisperse(seed, n, L=40.0, big=big)
    depth, pair, s = brute_force(st)
    assert depth > 1e-9 * s
    proc, out = run0(hdmd, tmp_path, st, "s")
    assert proc.returncode == 2 and not out.exists(), proc.stderr
    m = re.search(r"disks id (-?\d+) and id (-?\d+) overlap by ([-+.e\d]+)", proc.stderr)
    assert m, proc.stderr
    got = tuple(sorted((int(m.group(1)), int(m.group(2)))))
    assert got == pair, (got, pair, depth, proc.stderr)
    assert float(m.group(3)) == pytest.approx(depth, rel=1e-5)   # printed with 6 digits


@pytest.mark.parametrize("seed,big,where", [(11, 0, "inside"), (12, 2, "x-boundary"), (13, 3, "corner"),
                                            (14, 1, "big-pair"), (15, 0, "outside")])
def test_max_overlap_matches_brute_force(hdmd, tmp_path, seed, big, where):
    """A valid packing (random insertion) with one planted pair overlapping by
    3e-10 of the sum of radii (accepted: below the 1e-9 gate), placed across
    the periodic boundary, in a corner, between two large disks or with
    coordinates outside the box: the summary's max_overlap and pair are brute
    force's, and without the planted pair the grid reports what brute force does."""
    rng = np.random.default_rng(seed)
    L = 60.0
    radii = np.concatenate([rng.uniform(4.0, 12.0, big), 0.5 * np.exp(np.log(1.5) * rng.standard_normal(150))])
    radii = np.concatenate([radii, [2.0, 3.0] if where == "big-pair" else [0.7, 1.1]])
    # insert everything but the planted pair, then put the pair where wanted
    x, y, rin = states.insert(L, L, radii[:-2], seed)
    ra, rb = radii[-2], radii[-1]
    s = ra + rb
    if where == "inside":
        ax, ay = L / 2, L / 2
    elif where in ("x-boundary", "big-pair"):
        ax, ay = L - 0.3 * ra, L / 3
    elif where == "corner":
        ax, ay = 0.2 * ra, L - 0.2 * ra
    else:
        ax, ay = L / 2 + 3 * L, L / 2 - 2 * L
    ang = rng.uniform(0, 2 * np.pi)
    d = s * (1 - 3e-10)
    bx, by = ax + d * np.cos(ang), ay + d * np.sin(ang)
    # clear the pair's neighbourhood of the inserted disks
    keep = []
    for k in range(len(x)):
        ok = True
        for px, py, pr in ((ax, ay, ra), (bx, by, rb)):
            dx = (x[k] - px) - L * np.round((x[k] - px) / L)
            dy = (y[k] - py) - L * np.round((y[k] - py) / L)
            if np.hypot(dx, dy) < rin[k] + pr + 1e-6:
                ok = False
        keep.append(ok)
    keep = np.array(keep)
    xs = np.concatenate([x[keep], [ax, bx]])
    ys = np.concatenate([y[keep], [ay, by]])
    rs = np.concatenate([rin[keep], [ra, rb]])
    st = states.make_state(L, L, xs, ys, rs, seed=seed, ids=np.arange(len(rs)) * 7 + 3)
    depth, pair, s_ = brute_force(st)
    assert 2e-10 * s_ < depth < 1e-9 * s_, depth / s_
    proc, out = run0(hdmd, tmp_path, st, "s")
    assert proc.returncode == 0, proc.stderr
    summ = formats.read_summary(out)
    assert tuple(sorted(summ["max_overlap_pair"])) == pair
    assert summ["max_overlap"] == pytest.approx(depth, rel=1e-3)
    # the packing alone: no overlap, as brute force says
    st0 = states.make_state(L, L, x[keep], y[keep], rin[keep], seed=seed)
    depth0 = brute_force(st0)[0]
    proc, out = run0(hdmd, tmp_path, st0, "s0")
    assert proc.returncode == 0, proc.stderr
    assert depth0 <= 0 and formats.read_summary(out)["max_overlap"] == 0
