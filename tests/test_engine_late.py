"""Collisions found too late are counted and flagged (issue 14).

A collision whose predicted time is already behind the clock when it is
processed means a candidate was missed and found later (after a crossing of
the other disk, say): the dynamics went back in time, silently, before.  The
engine now counts them (`late_collisions`, `late_collision_max` in the
summary) and warns on stderr; the long runs assert there are none.

Both tests here must see the check fire: the paper's sparse host rule on its
documented case (the collision is found 4.5 time units late), and a mutant
engine that skips one small-disk crossing scan in a thousand (the mutation
that 7 of the 10 long-run tests did not notice).
"""
import json

import pytest
from test_engine_sequence import _sparse_scene

from hdmdpy import enginerun, states


def test_sparse_rule_is_flagged_late(hdmd, tmp_path):
    path = states.write(tmp_path / "s.xyz", _sparse_scene())
    good = enginerun.run(hdmd, path, tmp_path, "dense", "generalized", 2)
    assert good.summary["late_collisions"] == 0 and good.summary["late_collision_max"] == 0
    bad = enginerun.run(hdmd, path, tmp_path, "sparse", "generalized", 2, "--hosts", "sparse")
    assert bad.summary["late_collisions"] == 1
    assert bad.summary["late_collision_max"] == pytest.approx(4.52, abs=0.05)
    assert "found too late" in bad.stderr


@pytest.fixture(scope="module")
def mutant(engine_mutant):
    """The engine built with -DHDMD_MUTANT_SKIP_SCANS, in a copy of engine/."""
    return engine_mutant("HDMD_MUTANT_SKIP_SCANS")


def test_skipped_crossing_scans_are_flagged(mutant, hdmd, tmp_path):
    path = states.write(tmp_path / "m.xyz", states.mono(2000, 0.3, seed=31))
    ok = enginerun.run(hdmd, path, tmp_path, "ok", "generalized", 100000, log=False)
    assert ok.summary["late_collisions"] == 0
    bad = enginerun.run(mutant, path, tmp_path, "bad", "generalized", 100000, log=False)
    assert bad.summary["late_collisions"] > 0, json.dumps(bad.summary)
    assert "found too late" in bad.stderr
