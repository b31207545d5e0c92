"""Every candidate kernel gives the same bits (issue 9).

`--kernel scalar|avx2|avx512` is a speed-only knob (engine/dynamics/kernel.h):
the vector kernels compute the scalar hdmd_predict four or eight pairs at a
time with the same operations in the same order.  On the same state every
kernel the machine can run must write the same event log byte for byte and
the same work counters, for every method, in both the small-disk path, the
large-disk annulus scans, the standard method's crowded cells (rows of
hundreds of disks per cell) and allpairs.  A kernel the CPU cannot run is
refused with exit 2 naming it (so the test skips it, and says so).

What would fail here: an FMA or a reassociation in a vector kernel (times
differ in the last bit, the logs part after a few hundred collisions), a lane
mask applied in the wrong order (INFINITY where the scalar code has t_ref),
a wrong read-ahead pad (a neighbour's body predicted as a candidate).
"""
import math
import subprocess

import pytest

from hdmdpy import enginerun, states

KERNELS = ("scalar", "avx2", "avx512")
NCOLL = 4000

SCENES = {
    "mono": (lambda: states.mono(2000, 0.35, seed=201), [("generalized", "--scale", 1)]),
    "huge": (lambda: states.huge(seed=202),
             [("generalized", "--scale", 1), ("generalized", "--scale", 2, "--multiplicity", "recheck"),
              ("standard",), ("hgrid",)]),  # standard: 2 x 2 cells of ~1000 disks, the crowded registry
    "lognormal": (lambda: states.lognormal(2000, seed=203, eta=0.3),
                  [("generalized", "--scale", 0.5), ("standard", "--cell-factor", 1.5),
                   ("allpairs",)]),
    "touching": (lambda: states.touching(seed=204), [("generalized", "--scale", 3), ("hgrid",)]),
}
CASES = [(sc, m) for sc, (_, ms) in SCENES.items() for m in ms]


@pytest.fixture(scope="module")
def available(hdmd, tmp_path_factory):
    """The kernels this CPU runs (the engine refuses the others with exit 2)."""
    d = tmp_path_factory.mktemp("kernels")
    path = states.write(d / "tiny.xyz", states.mono(50, 0.2, seed=1))
    out = []
    for k in KERNELS:
        p = subprocess.run([hdmd, "run", "--state", str(path), "--method", "generalized",
                            "--collisions", "10", "--kernel", k, "--quiet"], capture_output=True, text=True)
        if p.returncode == 0:
            out.append(k)
        else:
            assert p.returncode == 2 and "kernel = " + k in p.stderr, p.stderr
    assert "scalar" in out
    return out


@pytest.mark.parametrize("scene,method", CASES, ids=[f"{s}-{'-'.join(map(str, m))}" for s, m in CASES])
def test_kernels_give_the_same_bits(scene, method, available, hdmd, tmp_path):
    if len(available) < 2:
        pytest.skip(f"only {available} on this CPU: nothing to compare")
    path = states.write(tmp_path / "state.xyz", SCENES[scene][0]())
    jobs = {k: (hdmd, path, tmp_path, k, method[0], NCOLL, *method[1:], "--kernel", k) for k in available}
    runs = enginerun.run_many(jobs)
    ref = enginerun.result(runs, "scalar")
    ref_log = ref.log.read_bytes()
    assert ref_log.count(b"\n") == NCOLL + 1
    for k in available[1:]:
        got = enginerun.result(runs, k)
        assert got.summary["kernel"] == k
        assert got.log.read_bytes() == ref_log, f"{k} parts from scalar on {scene} {method}"
        for key in ("events", "pair_checks", "cell_crossings", "time_final"):
            assert got.summary[key] == ref.summary[key], key


SMALL_SCENES = {
    # crowded blocks (auto: batch) with large disks' hosts in them, dilute ones (auto: direct),
    # the standard method's uncrowded cells, and a growing run (its own kernel)
    "lognormal-dense": (lambda: states.lognormal(2000, seed=205, eta=0.6), ("generalized", "--scale", 0.5)),
    "mono": (lambda: states.mono(2000, 0.35, seed=201), ("generalized", "--scale", 1)),
    "lognormal-standard": (lambda: states.lognormal(2000, seed=203, eta=0.3), ("standard", "--cell-factor", 1)),
    "mono-grow": (lambda: states.mono(2000, 0.35, seed=206), ("generalized", "--scale", 1, "--grow", 0.02)),
}


@pytest.mark.parametrize("scene", sorted(SMALL_SCENES))
def test_small_scans_give_the_same_bits(scene, hdmd, tmp_path):
    """--small-scan direct and batch (events.c scan_block_batch) on the same state: the same
    event log and counters; fails if the batch loses or repeats a candidate, or selects
    differently on a tie."""
    make, method = SMALL_SCENES[scene]
    path = states.write(tmp_path / "state.xyz", make())
    jobs = {m: (hdmd, path, tmp_path, m, method[0], NCOLL, *method[1:], "--small-scan", m)
            for m in ("direct", "batch")}
    runs = enginerun.run_many(jobs)
    ref, got = enginerun.result(runs, "direct"), enginerun.result(runs, "batch")
    assert (ref.summary["small_scan"], got.summary["small_scan"]) == ("direct", "batch")
    ref_log = ref.log.read_bytes()
    assert ref_log.count(b"\n") == NCOLL + 1
    assert got.log.read_bytes() == ref_log, f"batch parts from direct on {scene}"
    for key in ("events", "pair_checks", "cell_crossings", "time_final"):
        assert got.summary[key] == ref.summary[key], key


def narrow(lx, ly, eta, seed, radius=0.49):
    """Disks of diameter 0.98 at area fraction eta in a box lx wide: a grid a few cells
    across, so that most centre cells are at its edge (or it has fewer than 3 columns,
    and the block and forward cells come from the tables).  Not diameter 1: with cells
    exactly 1 wide every disk is large (small means 2r < the cell side, sim.c), and the
    small disks' scans would not run at all (the review of session 16)."""
    n = int(round(eta * lx * ly / (math.pi * radius ** 2)))
    x, y, r = states.insert(lx, ly, [radius] * n, seed)
    return states.make_state(lx, ly, x, y, r, seed=seed)


# lx, ly, s: floor(lx s) cells across.  3 columns and 4 rows: the gathered block (form 9)
# and forward projection (form 3), the centre cell mostly at an edge; 2 columns and 1: the
# tables (form 0), every cell at an edge
NARROW = {"3-columns": (3.4, 260.0, 1), "2-columns": (2.6, 300.0, 1), "1-column": (2.2, 400.0, 0.5),
          "4-rows": (220.0, 4.2, 1)}


@pytest.mark.parametrize("shape", sorted(NARROW))
def test_narrow_grids_scan_what_allpairs_sees(shape, hdmd, tmp_path):
    """A small disk's block and forward cells are offsets of its centre cell's index
    away from the grid's edges and wrapped columns and rows at them, and the direct
    scan gathers the cells' disks without a branch (events.c block_cells, scan_forward,
    scan_cells; docs/PERFORMANCE-LOG.md, tenth pass).  On grids 1 to 4 cells across, where
    nearly every cell is at an edge, direct and batch give allpairs' event log; fails
    when a block or forward cell is wrong or a gathered disk is lost or repeated (a
    gather that finds nothing fails 3-columns and 4-rows; one that counts the disk itself
    in a 3-cell block fails 1-column on its pair checks)."""
    lx, ly, scale = NARROW[shape]
    path = states.write(tmp_path / "state.xyz", narrow(lx, ly, 0.3, seed=211))
    jobs = {m: (hdmd, path, tmp_path, m, "generalized", NCOLL, "--scale", scale, "--small-scan", m)
            for m in ("direct", "batch")}
    jobs["allpairs"] = (hdmd, path, tmp_path, "allpairs", "allpairs", NCOLL)
    runs = enginerun.run_many(jobs)
    ref = enginerun.result(runs, "allpairs")
    ref_log = ref.log.read_bytes()
    assert ref_log.count(b"\n") == NCOLL + 1
    for m in ("direct", "batch"):
        got = enginerun.result(runs, m)
        assert got.log.read_bytes() == ref_log, f"{m} parts from allpairs on {shape}"
    assert (enginerun.result(runs, "direct").summary["pair_checks"]
            == enginerun.result(runs, "batch").summary["pair_checks"])


def test_auto_small_scan_batches_crowded_blocks(hdmd, tmp_path):
    """auto: batch where a block holds many others (dense lognormal at s = 0.5), direct in a
    dilute monodisperse gas (about 1.3 others a block)."""
    for make, method, want in ((lambda: states.lognormal(2000, seed=205, eta=0.6), ("--scale", 0.5), "batch"),
                               (lambda: states.mono(2000, 0.15, seed=207), ("--scale", 1), "direct")):
        path = states.write(tmp_path / f"{want}.xyz", make())
        r = enginerun.run(hdmd, path, tmp_path, want, "generalized", 100, *method, log=False)
        assert r.summary["small_scan"] == want
    for method in ("allpairs", "hgrid"):  # no cell blocks: nothing to choose
        r = enginerun.run(hdmd, path, tmp_path, method, method, 100, "--small-scan", "batch", log=False)
        assert r.summary["small_scan"] is None


def test_auto_names_the_kernel_that_ran(available, hdmd, tmp_path):
    path = states.write(tmp_path / "state.xyz", states.mono(200, 0.3, seed=5))
    r = enginerun.run(hdmd, path, tmp_path, "auto", "generalized", 100, log=False)
    assert r.summary["kernel"] == available[-1]   # the widest this CPU runs


def test_unknown_kernel_is_refused(run_hdmd, tmp_path):
    path = states.write(tmp_path / "state.xyz", states.mono(50, 0.2, seed=1))
    p = run_hdmd("run", "--state", path, "--method", "generalized", "--collisions", 10,
                 "--kernel", "avx9", "--summary", tmp_path / "s.json", check=False)
    assert p.returncode == 2
    assert "--kernel" in p.stderr and "avx9" in p.stderr
    assert not (tmp_path / "s.json").exists()


def test_kernel_unit_checks(c_unit):
    """tests/c/test_kernels.c: every kernel's times are hdmd_predict's bits, and the
    filtered kernel (hdmd_kernel_below) never drops the pair a scan would select, on
    random bodies with many exact ties.  A kernel that rounds one lane differently, or a
    filter with < where <= is needed, fails here before any event log parts."""
    rc, lines, out = c_unit("test_kernels")
    assert any(ln.startswith("check below_scalar ok") for ln in lines), out
    assert rc == 0 and not any(" FAIL" in ln for ln in lines), out
