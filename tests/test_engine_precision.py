"""A state converts to a lower precision (issue 9, point 5).

A double dump holds pairs that have just collided, touching to the last bit;
read into the float build their rounded coordinates overlap by ~1e-6 and the
state used to be refused.  The float build now moves each such pair apart by
the least amount, says so on stderr, and runs; an overlap larger than the
rounding (a genuinely bad state) is still refused, and the double build
changes nothing."""
import subprocess

import pytest

from hdmdpy import formats, states


@pytest.fixture(scope="module")
def builds(root):
    subprocess.run(["make", "-C", str(root / "engine"), "-j2", "all-precisions"], check=True, capture_output=True)
    return {p: str(root / "engine" / "bin" / f"hdmd{s}") for p, s in
            (("double", ""), ("float", "-float"), ("longdouble", "-longdouble"))}


@pytest.fixture(scope="module")
def dump(builds, tmp_path_factory):
    d = tmp_path_factory.mktemp("prec")
    path = states.write(d / "s.xyz", states.mono(3000, 0.4, seed=41))
    out = d / "dump.xyz"
    subprocess.run([builds["double"], "run", "--state", str(path), "--method", "generalized", "--collisions",
                    "60000", "--dump", str(out), "--quiet"], check=True, capture_output=True)
    return out


def run(exe, state, *extra):
    return subprocess.run([exe, "run", "--state", str(state), "--method", "generalized", "--collisions", "20000",
                           "--quiet", *extra], capture_output=True, text=True, timeout=300)


def test_float_build_separates_rounded_contacts(builds, dump, tmp_path):
    p = run(builds["float"], dump, "--summary", tmp_path / "f.json")
    assert p.returncode == 0, p.stderr
    assert "overlapped by rounding" in p.stderr
    s = formats.read_summary(tmp_path / "f.json")
    assert s["max_overlap"] <= 1e-5 and s["late_collisions"] == 0


def test_double_and_longdouble_change_nothing(builds, dump):
    for prec in ("double", "longdouble"):
        p = run(builds[prec], dump)
        assert p.returncode == 0 and "rounding" not in p.stderr, (prec, p.stderr)


def test_a_real_overlap_is_still_refused(builds, tmp_path):
    st = states.mono(200, 0.3, seed=42)
    st["x"][1], st["y"][1] = st["x"][0] + 0.9 * (st["radius"][0] + st["radius"][1]), st["y"][0]
    path = states.write(tmp_path / "bad.xyz", st)
    p = run(builds["float"], path)
    assert p.returncode == 2 and "overlap" in p.stderr
