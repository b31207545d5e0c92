"""The hierarchical grid, `hdmd run --method hgrid` (issue 12, part 1).

engine/hgrid/hgrid.c: levels of cells sized for the disks (Ogarko & Luding
2012), each disk registered once in its centre cell of the finest level whose
cells hold its diameter, and a search over every level with a symmetric
reach, so that the same prediction arithmetic gives the same event log as the
other methods.  Here: the levels the recipe picks for the Table 1 states
(and that they are what the summary says), the same collisions as the
generalized method there, --levels / --level-ratio and their bad values,
boxes so small that the reach wraps around onto itself, and a mutant engine
(the DEM HGrid's bottom-up search, where a pair is looked for only by its
smaller disk) that the comparison with allpairs must catch.  The sequence,
oracle, extremes, kernel and checkpoint tests run hgrid beside the others;
resizes under hgrid are in tests/c/test_resize.c (test_extremes.py).
"""
import json
import math
import subprocess

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

TABLE1 = ("mono", "mono+1x50", "mono+30lin", "mono+200lin", "lognormal")
# what the recipe picks for the seed-1 states (a regression pin: a change of
# the cost model or of the generator shows up here first)
RECIPE_LEVELS = {"mono": 1, "mono+1x50": 6, "mono+30lin": 3, "mono+200lin": 3, "lognormal": 1}


@pytest.fixture(scope="module")
def table1(hdmd, tmp_path_factory):
    d = tmp_path_factory.mktemp("hgrid_states")
    out = {}
    for pop in TABLE1:
        p = d / f"{pop}.xyz"
        subprocess.run([hdmd, "generate", "--population", pop, "--seed", "1", "--out", p, "--quiet"],
                       check=True, timeout=300)
        out[pop] = p
    return out


def finest_level(cells, r):
    """The level of a disk of radius r: the finest whose cells hold 2r."""
    for k, c in enumerate(cells):
        if 2 * r <= c:
            return k
    raise AssertionError(f"no level holds radius {r}")


def check_levels(summary, st, ratio=None, levels=None):
    """The summary's levels are a geometric ladder topped by the largest
    diameter, each disk counted in the finest level that holds it, and each
    level's grid the box cut into cells no narrower than its side."""
    K, rho, lv = summary["levels"], summary["level_ratio"], summary["hgrid_cells"]
    assert len(lv) == K >= 1
    if levels is not None:
        assert K == levels
    if ratio is not None:
        assert rho == pytest.approx(ratio, rel=1e-12)
    cells = [v["cell"] for v in lv]
    assert cells[-1] == 2 * st["radius"].max()
    for k in range(K - 1):
        assert cells[k + 1] / cells[k] == pytest.approx(rho, rel=1e-9)
    counts = np.bincount([finest_level(cells, r) for r in st["radius"]], minlength=K)
    assert [v["disks"] for v in lv] == counts.tolist()
    for v in lv:
        assert v["cells"] == v["cells_x"] * v["cells_y"]
        assert v["cells_x"] == max(1, math.floor(st["lx"] / (v["cell"] * (1 + 1e-6))))
        assert v["cells_y"] == max(1, math.floor(st["ly"] / (v["cell"] * (1 + 1e-6))))
    return cells


@pytest.mark.parametrize("pop", TABLE1)
def test_recipe_levels_and_same_log_as_generalized(pop, table1, hdmd, tmp_path):
    st = formats.read_xyz(table1[pop])
    h = enginerun.run(hdmd, table1[pop], tmp_path, "h", "hgrid", 6000)
    g = enginerun.run(hdmd, table1[pop], tmp_path, "g", "generalized", 6000)
    s = h.summary
    assert s["method"] == "hgrid" and s["crossing_scan"] == "forward"
    check_levels(s, st, levels=RECIPE_LEVELS[pop])
    spread = st["radius"].max() / st["radius"].min()
    K = s["levels"]
    # one of the recipe's two ladders: finest side 2 r_min rho, or both ends on the extreme diameters
    ladders = [spread ** (1 / K)] + ([spread ** (1 / (K - 1))] if K > 1 else []) if K > 1 else [1.0]
    assert any(s["level_ratio"] == pytest.approx(r, rel=1e-12) for r in ladders), (s["level_ratio"], ladders)
    enginerun.compare_logs(g.log, h.log)
    enginerun.check_log_consistency(h, 6000)
    assert s["late_collisions"] == 0 and s["max_overlap"] <= 1e-9
    assert g.summary["levels"] is None and g.summary["hgrid_cells"] is None


@pytest.mark.parametrize("opts,levels,ratio", [
    (("--levels", 3), 3, None),
    (("--level-ratio", 2), None, 2.0),
    (("--levels", 4, "--level-ratio", 1.7), 4, 1.7),
    (("--levels", 1), 1, 1.0),
], ids=["levels", "ratio", "both", "one-level"])
def test_overrides(opts, levels, ratio, table1, hdmd, tmp_path):
    """--levels K: ratio (r_max / r_min)^(1/K); --level-ratio R: the fewest
    levels whose finest cells reach the smallest diameter; both: as given,
    topped by the largest diameter.  The collisions stay those of the recipe."""
    st = formats.read_xyz(table1["mono+30lin"])
    spread = st["radius"].max() / st["radius"].min()
    r = enginerun.run(hdmd, table1["mono+30lin"], tmp_path, "o", "hgrid", 3000, *opts)
    ref = enginerun.run(hdmd, table1["mono+30lin"], tmp_path, "ref", "hgrid", 3000)
    if ratio is None:
        ratio = spread ** (1 / levels)
    if levels is None:
        levels = math.ceil(math.log(spread) / math.log(ratio) - 1e-9)
    check_levels(r.summary, st, ratio=ratio, levels=levels)
    enginerun.compare_logs(ref.log, r.log)


@pytest.mark.parametrize("args,flag,value", [
    (("--levels", "0"), "--levels", "0"),
    (("--levels", "33"), "--levels", "33"),
    (("--levels", "2.5"), "--levels", "2.5"),
    (("--levels", "many"), "--levels", "many"),
    (("--level-ratio", "1"), "--level-ratio", "1"),
    (("--level-ratio", "0.5"), "--level-ratio", "0.5"),
    (("--level-ratio", "nan"), "--level-ratio", "nan"),
    (("--level-ratio", "two"), "--level-ratio", "two"),
    (("--levels", "32", "--level-ratio", "3"), "--levels", "32"),  # 3^31 times finer: > 1e9 cells
    (("--level-ratio", "1.0001"), "--level-ratio", "1.0001"),      # more than 32 levels
], ids=lambda v: str(v))
def test_bad_levels_and_ratios_are_refused(args, flag, value, table1, hdmd, tmp_path):
    summ = tmp_path / "x.json"
    p = subprocess.run([hdmd, "run", "--state", table1["mono+1x50"], "--method", "hgrid", "--collisions", "10",
                        "--summary", summ, *args], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, p.stderr
    assert flag in p.stderr and value in p.stderr, p.stderr
    assert not summ.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("flag,value", [("--levels", "3"), ("--level-ratio", "2")])
def test_levels_need_the_hgrid_method(flag, value, table1, hdmd, tmp_path):
    p = subprocess.run([hdmd, "run", "--state", table1["mono"], "--method", "generalized", "--collisions", "10",
                        flag, value], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and flag in p.stderr and "--method hgrid" in p.stderr and "generalized" in p.stderr, \
        p.stderr


def _small_box(L, big, n_small, small=0.5, seed=5):
    """One disk of diameter `big` among small ones in an L x L box."""
    grid = states.Grid(L, L, 2 * small)
    grid.add(L / 2, L / 2, big / 2)
    x, y, r = states.insert(L, L, np.full(n_small, small / 2), seed=seed, grid=grid, order=None)
    return states.make_state(L, L, x, y, r, seed=seed + 1)  # the big disk first


@pytest.mark.parametrize("L,big,n,opts", [
    (6.0, 2.9, 40, ()),                              # top level 2 x 2 cells: its reach covers the box twice
    (6.0, 2.9, 40, ("--levels", 2, "--level-ratio", 5.8)),
    (3.2, 1.5, 12, ("--levels", 3)),                 # one cell per side on the top level
    (4.0, 1.0, 30, ("--crossing-scan", "full")),
], ids=["2x2-top", "2x2-two-levels", "1x1-top", "full-scans"])
def test_tiny_boxes(L, big, n, opts, hdmd, tmp_path):
    """Boxes of one to three top-level cells per side, where a level's reach
    wraps around the box onto itself: each cell is visited once (the gaps take
    the nearest image), so a full search lists no disk twice, and the
    collisions are allpairs'.  Pair checks per event stay below what listing
    every other disk in each of an event's (at most two) searches costs."""
    st = _small_box(L, big, n)
    path = states.write(tmp_path / "t.xyz", st)
    a = enginerun.run(hdmd, path, tmp_path, "a", "allpairs", 4000)
    h = enginerun.run(hdmd, path, tmp_path, "h", "hgrid", 4000, *opts)
    enginerun.compare_logs(a.log, h.log)
    enginerun.check_log_consistency(h, 4000)
    s = h.summary
    assert min(v["cells_x"] for v in s["hgrid_cells"]) <= 3
    assert s["pair_checks"] <= 2 * (st["n"] - 1) * s["events"]


@pytest.fixture(scope="module")
def bottom_up(engine_mutant):
    """The engine built with -DHDMD_MUTANT_HGRID_BOTTOM_UP, in a copy of engine/."""
    return engine_mutant("HDMD_MUTANT_HGRID_BOTTOM_UP")


def test_bottom_up_search_is_caught(bottom_up, hdmd, tmp_path):
    """The DEM HGrid looks for a pair from its smaller disk only.  In
    event-driven MD a large disk that collides must find its small partners
    itself (its prediction is a lower bound of its next event): the mutant
    misses collisions, and the comparison with allpairs (and the late-
    collision counter) says so, while the real engine agrees."""
    st = states.huge(seed=9)
    path = states.write(tmp_path / "h.xyz", st)
    ref = enginerun.run(hdmd, path, tmp_path, "ref", "allpairs", 3000)
    good = enginerun.run(hdmd, path, tmp_path, "good", "hgrid", 3000)
    enginerun.compare_logs(ref.log, good.log)
    bad = enginerun.run(bottom_up, path, tmp_path, "bad", "hgrid", 3000)
    with pytest.raises(AssertionError):
        enginerun.compare_logs(ref.log, bad.log)
    assert bad.summary["late_collisions"] > 0 or bad.summary["max_overlap"] > 1e-9


@pytest.mark.parametrize("opts", [(), ("--levels", "4", "--level-ratio", "2")], ids=["recipe", "forced"])
def test_geometry_prints_the_levels_of_a_run(opts, table1, hdmd, tmp_path):
    """`hdmd geometry --hgrid STATE` prints the levels `hdmd run --method hgrid`
    builds for that state (the same recipe, the same overrides)."""
    out = tmp_path / "g.json"
    subprocess.run([hdmd, "geometry", "--hgrid", table1["mono+200lin"], *opts, "--out", out], check=True,
                   timeout=120)
    g = json.loads(out.read_text())
    r = enginerun.run(hdmd, table1["mono+200lin"], tmp_path, "r", "hgrid", 10, *opts).summary
    assert (g["levels"], g["level_ratio"], g["hgrid_cells"]) == (r["levels"], r["level_ratio"], r["hgrid_cells"])
    p = subprocess.run([hdmd, "geometry", "--diameter", "3", "--levels", "2"], capture_output=True, text=True)
    assert p.returncode == 2 and "--hgrid" in p.stderr, p.stderr
