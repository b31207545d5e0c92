"""The measured pressure of a monodisperse hard-disk fluid agrees with
Henderson's (1975) equation of state Z = (1 + eta^2 / 8) / (1 - eta)^2.

Z = P A / (N kT) from the collisional virial (summary pressure_Z, with the 2D
kinetic temperature kT = KE / N).  Each density is run from several seeds
(3600 disks from a jittered triangular lattice, 30 collisions per disk of
warm-up to melt it, then 10^6 collisions measured); the statistical error is
the standard error of the seed means.  Accepted: |<Z> - Z_H| < 3 sigma +
Henderson's own accuracy (taken as 0.5% of Z at these densities; it is
better than 0.3% below eta = 0.5 against simulation data).
"""
import math

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

NX, NY = 60, 60
SEEDS = (301, 302, 303, 304)
WARMUP = 30 * NX * NY
MEASURE = 10 ** 6


@pytest.mark.parametrize("eta,measure", [(0.05, 2 * 10 ** 5), (0.3, MEASURE), (0.45, MEASURE)])
def test_pressure_matches_henderson(eta, measure, hdmd, tmp_path):
    """(At eta = 0.05 the virial is a 10% correction and crossings outnumber
    collisions: fewer collisions do.)"""
    jobs = {}
    for seed in SEEDS:
        st = states.mono_lattice(NX, NY, eta, seed)
        assert states.area_fraction(st) == pytest.approx(eta, rel=1e-12)
        p = states.write(tmp_path / f"s{seed}.xyz", st)
        jobs[seed] = (hdmd, p, tmp_path, f"r{seed}", "generalized", measure,
                      dict(log=False, warmup=WARMUP))
    runs = enginerun.run_many(jobs)
    z = []
    for seed in SEEDS:
        s = enginerun.result(runs, seed).summary
        assert s["warmup_collisions"] == WARMUP and s["collisions"] == measure
        assert s["kT_kinetic"] == pytest.approx(1.0, rel=1e-10)  # states are made at kT = 1
        assert s["area_fraction"] == pytest.approx(eta, rel=1e-12)
        z.append(s["pressure_Z"])
    z = np.array(z)
    zh = formats.henderson_Z(eta)
    sem = z.std(ddof=1) / math.sqrt(len(z))
    print(f"eta={eta}: Z = {z.mean():.5f} +- {sem:.5f} (seeds {np.round(z, 5).tolist()}), "
          f"Henderson {zh:.5f}, difference {(z.mean() - zh) / zh * 100:+.3f}%")
    assert sem < 0.005 * zh, "seed-to-seed scatter larger than expected"
    assert abs(z.mean() - zh) < 3 * sem + 0.005 * zh, (z.mean(), sem, zh)


def test_pressure_is_not_observed_when_off(hdmd, tmp_path):
    p = states.write(tmp_path / "s.xyz", states.mono(300, 0.3, seed=305))
    r = enginerun.run(hdmd, p, tmp_path, "off", "generalized", 1000, "--observe", "none", log=False)
    assert r.summary["pressure_Z"] is None
    r = enginerun.run(hdmd, p, tmp_path, "on", "generalized", 1000, log=False)
    assert r.summary["pressure_Z"] > 1
