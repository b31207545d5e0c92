"""The phase clocks of a measurement build (engine/dynamics/events.c, -DHDMD_PHASE_TICKS).

Issue 9's eighteenth pass found where the time of an event goes at N = 2 x 10^6 with
throwaway builds that read the time-stamp counter about the calendar's top, a crossing
and a collision's two rescans, because `perf` with `cpu-clock` in this VM puts its
samples where the guest was interrupted, not where it waited.  The clocks are now a
build flag whose times go into the run's summary (`phase_unit`, `phase_ticks`,
`phase_runs`; docs/INTERFACE.md).  A clock moves no state: the timed build must give
the default build's event log and final state bit for bit, count every phase as often as
the counters say it ran, and the default build must report no phases at all.
"""
import platform

from hdmdpy import enginerun, states

PHASES = ("top", "crossing", "rescan_first", "rescan_second", "rescan_other")


def test_the_phase_clocks_time_every_phase_and_change_no_bit(engine_mutant, hdmd, tmp_path):
    timed = engine_mutant("HDMD_PHASE_TICKS")
    path = states.write(tmp_path / "m.xyz", states.mono(2000, 0.3, seed=17))
    plain = enginerun.run(hdmd, path, tmp_path, "plain", "generalized", 20000, "--scale", "1", dump=True,
                          warmup=2001)
    got = enginerun.run(timed, path, tmp_path, "timed", "generalized", 20000, "--scale", "1", dump=True,
                        warmup=2001)
    assert got.log.read_bytes() == plain.log.read_bytes(), "the timed build's event log differs"
    assert got.dump.read_bytes() == plain.dump.read_bytes(), "the timed build's final state differs"

    assert plain.summary["phase_unit"] is None and plain.summary["phase_ticks"] is None
    assert plain.summary["phase_runs"] is None

    s = got.summary
    assert s["phase_unit"] == ("tsc" if platform.machine() in ("x86_64", "AMD64", "i686") else "ns")
    runs, ticks = s["phase_runs"], s["phase_ticks"]
    assert set(runs) == set(PHASES) and set(ticks) == set(PHASES)
    # the measurement phase only (the warm-up's are reset with the other counters)
    assert runs["top"] == s["events"]
    assert runs["crossing"] == s["cell_crossings"] > 0
    assert runs["rescan_first"] == runs["rescan_second"] == s["collisions"] == 20000
    assert runs["rescan_other"] == s["events"] - s["collisions"] - s["cell_crossings"]
    for p in PHASES:
        if runs[p]:
            assert ticks[p] > 0, f"phase {p} ran {runs[p]} times in no time"
