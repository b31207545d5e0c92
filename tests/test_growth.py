"""Continuous growth, `hdmd run --grow G` (issue 13, parts 1 and 3).

Every radius follows r_i(t) = r_i(0) (1 + G t); collisions obey the
Lubachevsky-Stillinger rule (the pair parts faster than its gap grows); the
kinetic energy is restored at every growth step (dynamics/growth.c).

Validation against references no one here wrote:

* A 50:50 bidisperse mixture with diameter ratio 1.4, grown fast, jams near
  area fraction phi_J = 0.842 (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306,
  2003: 2D bidisperse 1:1.4, phi_J -> 0.842 for fast quenches, N -> inf).
  Tolerance |phi - 0.842| <= 0.015, because: (a) the run stops at a finite
  reduced pressure Z = 1000, where the free-volume law Z ~ 2 / (1 - phi /
  phi_J) puts phi about 0.2 % below phi_J; (b) at N = 1000 the jamming
  densities of independent packings spread by ~0.005 (O'Hern et al.'s
  finite-size width); (c) LS packings depend on the growth rate: at G = 0.01
  (this test) and 0.001 they jam at 0.844 and 0.847, at G = 0.1 at 0.822,
  which the tolerance must reject (test_jamming_rejects_too_fast_growth).
* Slow growth of monodisperse disks crystallises: the hexagonal
  bond-orientational order psi_6 (six nearest neighbours, scipy's periodic
  KD-tree; global |<psi_6>| and the mean local |psi_6|) is near 1 (0.89 /
  0.90 at N = 400, G = 0.003), while fast growth (G = 0.1) leaves a
  polycrystal with global |<psi_6>| ~ 0.3.

Each criterion is shown to reject a wrong input (fast growth), and a build
with the plain elastic rule (-DHDMD_MUTANT_GROWTH_ELASTIC) fails the growing
run outright.  The same collision sequence in every method under growth is
in tests/test_engine_sequence.py.
"""
import math
import subprocess

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

PHI_J, PHI_TOL = 0.842, 0.015


bidisperse, psi6, crystalline = states.bidisperse, states.psi6, states.crystalline


def jams_near_phi_j(phi):
    return abs(phi - PHI_J) <= PHI_TOL




def grow(hdmd, tmp_path, st, tag, G, pressure, method="generalized", *opts, collisions=10 ** 9):
    path = states.write(tmp_path / f"{tag}.xyz", st)
    return enginerun.run(hdmd, path, tmp_path, tag, method, collisions, "--grow", G, "--until-pressure", pressure,
                         "--observe", "none", *opts, log=False, dump=True, timeout=600)


def check_physics(r, st):
    s = r.summary
    assert s["max_overlap"] <= 1e-9 * 2 * st["radius"].min(), s["max_overlap_pair"]
    assert s["late_collisions"] == 0
    assert s["energy_drift_rel"] == pytest.approx(0, abs=1e-12), "kinetic energy restored"
    p0, p1 = np.array(s["momentum_initial"]), np.array(s["momentum_final"])
    scale = math.sqrt(2 * s["kinetic_energy_initial"] * np.sum(st["mass"]))
    assert np.all(np.abs(p1 - p0) <= 1e-11 * scale), (p0, p1)


# ---------------------------------------------------------------- the law ---
@pytest.mark.parametrize("method", ["allpairs", "standard", "generalized"])
def test_radii_follow_the_growth_law(method, hdmd, tmp_path):
    st = states.lognormal(300, seed=201, eta=0.3)
    G = 0.02
    path = states.write(tmp_path / "s.xyz", st)
    r = enginerun.run(hdmd, path, tmp_path, method, method, 20000, "--grow", G, dump=True)
    d = formats.read_xyz(r.dump)
    t = d["time"] - st["time"]
    assert t > 0 and r.summary["rescales"] > 3
    np.testing.assert_allclose(d["radius"], st["radius"] * (1 + G * t), rtol=1e-12)
    phi = float(np.pi * np.sum(d["radius"] ** 2) / (d["lx"] * d["ly"]))
    assert r.summary["area_fraction_final"] == pytest.approx(phi, rel=1e-12)
    assert r.summary["growth_rate"] == G
    check_physics(r, st)
    enginerun.check_log_consistency(r, 20000)


def test_standard_method_rebuilds_its_grid(hdmd, tmp_path):
    """The standard method's cells must hold the largest disk: as it grows the
    grid is rebuilt with fewer, larger cells, and each rebuild is counted."""
    st = bidisperse(400, 0.4, seed=202)
    path = states.write(tmp_path / "s.xyz", st)
    static = enginerun.run(hdmd, path, tmp_path, "static", "standard", 10)
    r = enginerun.run(hdmd, path, tmp_path, "grow", "standard", 10 ** 9, "--grow", 0.05, "--until-pressure", 20)
    assert r.summary["grid_rebuilds"] >= 2
    assert r.summary["cells_x"] < static.summary["cells_x"]
    assert static.summary["grid_rebuilds"] == 0 and static.summary["rescales"] == 0
    assert static.summary["growth_rate"] == 0 and static.summary["pressure_final"] is None
    check_physics(r, st)


def test_until_pressure_stops_the_run(hdmd, tmp_path):
    st = bidisperse(300, 0.5, seed=203)
    r = grow(hdmd, tmp_path, st, "p", 0.05, 50)
    s = r.summary
    assert s["stopped_by_pressure"] is True and s["pressure_final"] > 50
    assert s["area_fraction_final"] > 0.7
    check_physics(r, st)


# ---------------------------------------------------------------- jamming ---
@pytest.mark.parametrize("back", [0, 200, 1000])
def test_a_checkpoint_at_the_jam_resumes_to_the_same_stop(back, hdmd, tmp_path):
    """The collision that finds the jam leaves its stop pending (grow_at = -inf,
    growth.c); a checkpoint written right after it (--stop-after that collision,
    back = 0) must resume to the same stop.  It did not (review, session 14): the
    flag was not in the checkpoint, and the resumed run took a growth step to
    t = -inf.  A checkpoint written within the final jam (back = 200 and 1000 of its
    8 n + 1000 = 1480 collisions at one clock value) must too: the count is in the
    checkpoint (block HDMDGRW2, session 15); before, the resumed run counted anew
    and stopped 1480 - back collisions later."""
    st = bidisperse(60, 0.5, seed=11)
    path = states.write(tmp_path / "s.xyz", st)
    common = ["--state", path, "--method", "generalized", "--collisions", 10 ** 9, "--warmup", 0,
              "--grow", 0.05, "--observe", "none", "--quiet"]
    def run(*args):
        return subprocess.run([hdmd, "run", *map(str, common + list(args))], capture_output=True, text=True,
                              timeout=300)
    a = run("--summary", tmp_path / "a.json", "--event-log", tmp_path / "a.csv")
    assert a.returncode == 0, a.stderr
    sa = formats.read_summary(tmp_path / "a.json")
    assert sa["stopped_by_jamming"] is True
    b = run("--summary", tmp_path / "b.json", "--event-log", tmp_path / "b.csv", "--checkpoint", tmp_path / "c.bin",
            "--stop-after", sa["collisions"] - back)
    assert b.returncode == 3, b.stderr  # stopped, checkpoint written
    r = subprocess.run([hdmd, "run", "--resume", tmp_path / "c.bin", "--summary", tmp_path / "r.json", "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    sr = formats.read_summary(tmp_path / "r.json")
    for k in ("collisions", "stopped_by_jamming", "area_fraction_final", "kinetic_energy_final", "max_overlap",
              "pressure_final", "rescales"):
        assert sr[k] == sa[k], (k, sa[k], sr[k])
    assert (tmp_path / "b.csv").read_bytes() == (tmp_path / "a.csv").read_bytes()


@pytest.mark.parametrize("method", ["allpairs", "standard", "generalized"])
def test_growth_without_a_target_stops_at_the_jam(method, hdmd, tmp_path):
    """Growth with no --until-pressure ends where the packing jams: the collisions
    come closer together than the clock resolves (8 n + 1000 collisions without it
    moving).  Was exit 1, "endless loop ... without time advancing", and no output
    (found by make fuzz).  The stop must be the jam, not earlier: denser than the
    same run stopped at Z = 1000, a last window's Z beyond 1e6, the physics intact,
    and the same collisions in every method."""
    st = bidisperse(300, 0.5, seed=203)
    path = states.write(tmp_path / "s.xyz", st)
    r = enginerun.run(hdmd, path, tmp_path, method, method, 10 ** 9, "--grow", 0.05, "--observe", "none",
                      dump=True, timeout=600)
    s = r.summary
    assert s["stopped_by_jamming"] is True and s["stopped_by_pressure"] is False, s
    assert s["pressure_final"] > 1e6, s["pressure_final"]
    assert "the packing jammed" not in r.stderr  # --quiet
    check_physics(r, st)
    p = grow(hdmd, tmp_path, st, "z1000", 0.05, 1000, method)
    assert p.summary["stopped_by_jamming"] is False
    phi, phi_1000 = s["area_fraction_final"], p.summary["area_fraction_final"]
    assert phi_1000 < phi < phi_1000 + 0.01, (phi_1000, phi)
    if method != "allpairs":
        ref = enginerun.run(hdmd, path, tmp_path, "ref", "allpairs", 10 ** 9, "--grow", 0.05, "--observe", "none")
        assert r.log.read_bytes() == ref.log.read_bytes(), "the same collisions as allpairs"

def jam(hdmd, tmp_path, n, G, seed=3):
    st = bidisperse(n, 0.5, seed)
    r = grow(hdmd, tmp_path, st, f"jam{n}-{G}", G, 1000)
    check_physics(r, st)
    assert r.summary["stopped_by_pressure"] is True
    return r.summary["area_fraction_final"], r


def test_bidisperse_jams_near_ohern_phi_j(hdmd, tmp_path):
    phi, r = jam(hdmd, tmp_path, 1000, 0.01)
    print(f"N = 1000, G = 0.01: phi = {phi:.4f} at Z = {r.summary['pressure_final']:.0f}")
    assert jams_near_phi_j(phi), phi
    local, _glob = psi6(formats.read_xyz(r.dump))
    assert local < 0.7, "a bidisperse 1:1.4 jammed packing is amorphous"


def test_jamming_rejects_too_fast_growth(hdmd, tmp_path):
    """The criterion can fail: growth ten times faster jams measurably lower."""
    phi, _ = jam(hdmd, tmp_path, 1000, 0.1)
    assert not jams_near_phi_j(phi), phi


@pytest.mark.slow
@pytest.mark.parametrize("n", [4000, 10000])
def test_bidisperse_jams_near_ohern_phi_j_large(n, hdmd, tmp_path):
    phi, r = jam(hdmd, tmp_path, n, 0.01, seed=5)
    print(f"N = {n}, G = 0.01: phi = {phi:.4f} at Z = {r.summary['pressure_final']:.0f}")
    assert jams_near_phi_j(phi), phi


# --------------------------------------------------------- crystallisation ---
def crystallise(hdmd, tmp_path, n, G):
    st = states.mono(n, 0.5, seed=7)
    r = grow(hdmd, tmp_path, st, f"mono{n}-{G}", G, 300)
    check_physics(r, st)
    return psi6(formats.read_xyz(r.dump)), r.summary["area_fraction_final"]


def test_slow_growth_of_monodisperse_disks_crystallises(hdmd, tmp_path):
    (local, glob), phi = crystallise(hdmd, tmp_path, 400, 0.003)
    print(f"N = 400, G = 0.003: psi6 local {local:.3f}, global {glob:.3f}, phi = {phi:.4f}")
    assert crystalline(local, glob), (local, glob)
    assert phi > 0.86


def test_crystal_criterion_rejects_fast_growth(hdmd, tmp_path):
    (local, glob), _ = crystallise(hdmd, tmp_path, 400, 0.1)
    assert not crystalline(local, glob), (local, glob)


@pytest.mark.slow
def test_slow_growth_crystallises_large(hdmd, tmp_path):
    (local, glob), phi = crystallise(hdmd, tmp_path, 1000, 0.001)
    print(f"N = 1000, G = 0.001: psi6 local {local:.3f}, global {glob:.3f}, phi = {phi:.4f}")
    assert crystalline(local, glob) and phi > 0.88


# ------------------------------------------------ a broken collision rule ---
@pytest.fixture(scope="module")
def elastic_mutant(engine_mutant):
    """The engine with the static elastic rule under growth."""
    return engine_mutant("HDMD_MUTANT_GROWTH_ELASTIC")


def test_elastic_rule_under_growth_is_caught(elastic_mutant, tmp_path):
    st = bidisperse(1000, 0.5, seed=3)
    # caught by the engine (an endless loop, overlaps) or by where it "jams": the
    # elastic rule stops far below phi_J (0.52 measured)
    with pytest.raises(AssertionError, match="endless loop|overlap|failed|jams_near_phi_j"):
        r = grow(elastic_mutant, tmp_path, st, "mut", 0.01, 1000)
        check_physics(r, st)
        assert jams_near_phi_j(r.summary["area_fraction_final"])


# -------------------------------------------------------------- bad input ---
BAD = [
    (["--grow", "-1"], "--grow = '-1'"),
    (["--grow", "nan"], "--grow = 'nan'"),
    (["--grow", "0"], "--grow = '0'"),
    (["--grow", "inf"], "--grow = 'inf'"),
    (["--until-pressure", "100"], "--until-pressure 100 needs --grow"),
    (["--grow", "0.1", "--until-pressure", "-5"], "--until-pressure = '-5'"),
    (["--grow", "0.1", "--root", "textbook"], "--root textbook"),
    (["--grow", "0.1", "--reset-every", "100"], "--reset-every 100"),
    (["--grow", "0.1", "--method", "allpairs", "--root", "textbook"], "--root textbook"),
    (["--grow", "0.1", "--method", "hgrid"], "method = hgrid"),
    (["--grow", "0.1", "--coagulate"], "--coagulate"),
    # make fuzz (session 14): growth 3e9 times faster than the disks move drifted the energy and
    # the momentum by 1e-6 (G = 7e8), and G = 1e300 ended in the endless-loop error
    (["--grow", "718080525"], "times the rms speed"),
    (["--grow", "1e300"], "--grow = 1e+300"),
]


@pytest.mark.parametrize("extra,msg", BAD, ids=[" ".join(e) for e, _ in BAD])
def test_bad_growth_input(extra, msg, hdmd, tmp_path):
    path = states.write(tmp_path / "s.xyz", states.mono(50, 0.3, seed=1))
    summ = tmp_path / "s.json"
    p = subprocess.run([hdmd, "run", "--state", str(path), "--method", "generalized", "--collisions", "10",
                        "--summary", str(summ), *extra], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert msg in p.stderr, p.stderr
    assert not summ.exists() and not list(tmp_path.glob("s.json*"))


def test_growth_that_reaches_half_the_box_fails_cleanly(hdmd, tmp_path):
    """Two disks in a box of 20 can grow until the largest is half the box
    wide: the run fails there with a message, and writes no summary."""
    st = states.make_state(20.0, 20.0, [5.0, 15.0], [5.0, 15.0], [1.0, 1.0], vx=[1.0, -1.0], vy=[0.3, 0.0])
    path = states.write(tmp_path / "s.xyz", st)
    summ = tmp_path / "s.json"
    p = subprocess.run([hdmd, "run", "--state", str(path), "--method", "generalized", "--collisions", "100000",
                        "--grow", "1", "--summary", str(summ)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and "half the box" in p.stderr, p.stderr
    assert not summ.exists()
