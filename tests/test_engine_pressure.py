"""The measured pressure of a monodisperse hard-disk fluid agrees with the
virial series through B10, to what the statistics justify.

Z = P A / (N kT) from the collisional virial (summary pressure_Z, with the 2D
kinetic temperature kT = KE / N).  Each density is run from several seeds
(3600 disks from a jittered triangular lattice, 30 collisions per disk of
warm-up to melt it, then 10^6 collisions measured); the statistical error is
the standard error of the seed means.

Reference: Z = 1 + sum_{n=2..10} (B_n / B_2^(n-1)) (2 eta)^(n-1), with the
reduced hard-disk virial coefficients of N. Clisby and B. M. McCoy, "Ninth and
tenth order virial coefficients for hard spheres in D dimensions", J. Stat.
Phys. 122, 15-57 (2006), Table 1 (D = 2; B3, B4 exact), plus the tail beyond
B10 summed as a geometric series with the ratio of the last two coefficients
(0.551; the ratios fall slowly, 0.78 -> 0.55, so this overestimates the tail a
little).  At eta = 0.45 the tail is 0.22 % of Z and Henderson's (1975) equation
is 0.26 % above the reference -- that is why the old test, against Henderson,
had to allow 3 sigma + 0.5 % of Z.  Accepted now: |<Z> - Z_ref| < 3 sigma +
20 % of the tail (the spread of tails for end ratios 0.50 .. 0.55) + 0.02 % of
Z (finite size: 3600 disks; Kolafa and Rottner, Mol. Phys. 104, 3435 (2006),
find O(1/N) corrections of this order).  With the seeds used here that is
0.19 % of Z at eta = 0.45, 0.07 % at 0.3, 0.07 % at 0.05;
test_a_wrong_pressure_is_refused shows that the check refuses the measured
values shifted by 0.4 %, and at eta = 0.45 seeds whose mean is Henderson's Z.
"""
import math

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

NX, NY = 60, 60
SEEDS = (301, 302, 303, 304)
WARMUP = 30 * NX * NY
MEASURE = 10 ** 6
ETAS = {0.05: 2 * 10 ** 5, 0.3: MEASURE, 0.45: MEASURE}

# Clisby & McCoy (2006), Table 1, D = 2: B_n / B_2^(n-1), n = 2 .. 10
VIRIAL_2D = (1.0, 0.78200443, 0.53223180, 0.33355604, 0.1988425, 0.1148728, 0.0649930, 0.0362193,
             0.0199537)


def virial_Z(eta):
    """(Z through B10 plus the geometric tail, the tail)."""
    x = 2.0 * eta
    z = 1.0 + sum(b * x ** (k + 1) for k, b in enumerate(VIRIAL_2D))
    r = VIRIAL_2D[-1] / VIRIAL_2D[-2]
    tail = VIRIAL_2D[-1] * x ** 9 * (r * x) / (1.0 - r * x)
    return z + tail, tail


def tolerance(eta, sem):
    zref, tail = virial_Z(eta)
    return 3.0 * sem + 0.2 * tail + 2e-4 * zref


def accepts(eta, z):
    """The test's criterion on the seed values z."""
    z = np.asarray(z, dtype=float)
    sem = z.std(ddof=1) / math.sqrt(len(z))
    return abs(z.mean() - virial_Z(eta)[0]) < tolerance(eta, sem)


_measured = {}


@pytest.fixture
def measured(hdmd, tmp_path_factory):
    """eta -> the seeds' pressure_Z (each density run once per session)."""
    def get(eta):
        if eta not in _measured:
            measure = ETAS[eta]
            d = tmp_path_factory.mktemp(f"pressure{eta}")
            jobs = {}
            for seed in SEEDS:
                st = states.mono_lattice(NX, NY, eta, seed)
                assert states.area_fraction(st) == pytest.approx(eta, rel=1e-12)
                p = states.write(d / f"s{seed}.xyz", st)
                jobs[seed] = (hdmd, p, d, f"r{seed}", "generalized", measure, dict(log=False, warmup=WARMUP))
            runs = enginerun.run_many(jobs)
            z = []
            for seed in SEEDS:
                s = enginerun.result(runs, seed).summary
                assert s["warmup_collisions"] == WARMUP and s["collisions"] == measure
                assert s["kT_kinetic"] == pytest.approx(1.0, rel=1e-10)  # states are made at kT = 1
                assert s["area_fraction"] == pytest.approx(eta, rel=1e-12)
                z.append(s["pressure_Z"])
            _measured[eta] = np.array(z)
        return _measured[eta]
    return get


def test_reference_values():
    """The series against the coefficients' exact low orders and known values:
    B3 = 4/3 - sqrt(3)/pi; Henderson within 0.3 % below eta = 0.45."""
    assert VIRIAL_2D[1] == pytest.approx(4 / 3 - math.sqrt(3) / math.pi, abs=1e-8)
    for eta in ETAS:
        assert virial_Z(eta)[0] == pytest.approx(formats.henderson_Z(eta), rel=3e-3)


@pytest.mark.parametrize("eta", list(ETAS))
def test_pressure_matches_the_virial_series(eta, measured):
    """(At eta = 0.05 the virial is a 10% correction and crossings outnumber
    collisions: fewer collisions do.)"""
    z = measured(eta)
    zref, tail = virial_Z(eta)
    sem = z.std(ddof=1) / math.sqrt(len(z))
    tol = tolerance(eta, sem)
    print(f"eta={eta}: Z = {z.mean():.5f} +- {sem:.5f} (seeds {np.round(z, 5).tolist()}), "
          f"virial series {zref:.5f} (tail {tail:.5f}), difference {(z.mean() - zref) / zref * 100:+.3f}%, "
          f"allowed {tol / zref * 100:.3f}%")
    assert sem < 0.005 * zref, "seed-to-seed scatter larger than expected"
    assert accepts(eta, z), (z.mean(), sem, zref, tol)


@pytest.mark.parametrize("eta", list(ETAS))
def test_a_wrong_pressure_is_refused(eta, measured):
    """The same seeds with Z off by 0.4 % either way must fail the check (the
    old test accepted 0.5 % + 3 sigma); and seeds whose mean is Henderson's Z
    (0.26 % high at eta = 0.45) fail it too."""
    z = measured(eta)
    assert accepts(eta, z)
    assert not accepts(eta, z * 1.004) and not accepts(eta, z / 1.004)
    assert not accepts(eta, z * formats.henderson_Z(eta) / z.mean()) or eta < 0.4


def test_pressure_is_not_observed_when_off(hdmd, tmp_path):
    p = states.write(tmp_path / "s.xyz", states.mono(300, 0.3, seed=305))
    r = enginerun.run(hdmd, p, tmp_path, "off", "generalized", 1000, "--observe", "none", log=False)
    assert r.summary["pressure_Z"] is None
    r = enginerun.run(hdmd, p, tmp_path, "on", "generalized", 1000, log=False)
    assert r.summary["pressure_Z"] > 1
