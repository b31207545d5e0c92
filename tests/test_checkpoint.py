"""Checkpoints and resume (issue 14, part 1; docs/INTERFACE.md "Checkpoints").

A run cut at any checkpoint -- in the warm-up, at its end, in the
measurement -- and resumed must give the same event log, byte for byte, and
the same summary (rates and timings aside) as the run never cut, for every
method, on states with large disks, with time-origin resets and with either
event calendar.  A run killed by SIGTERM stops cleanly (exit 3, checkpoint,
summary saying so) and resumes to the same result.  A checkpoint that is
truncated, corrupted, of another format version or precision, or not a
checkpoint at all is refused with exit 2, a message naming what is wrong and
no outputs.

The tests can fail: restoring the calendar by filing every disk's event
again (the first design) failed allpairs-huge on the event count (26672
against 26676: a tie between a stale and a valid event of one pair, see
engine/dynamics/checkpoint.c); test_repredicting_resume_is_caught builds an engine whose
restore re-predicts every disk's event (-DHDMD_MUTANT_CKPT_REPREDICT) and
shows that the comparison catches it; test_dump_is_not_a_checkpoint shows
that continuing from a --dump (what users had before) does not give the same
log, so identical logs are not a given.
"""
import json
import os
import pathlib
import signal
import subprocess
import time

import pytest

from hdmdpy import checkpoint as ckfile
from hdmdpy import states

ROOT = pathlib.Path(__file__).resolve().parent.parent

# summary keys that describe this process, not the run
NOT_COMPARED = {"wall_seconds", "collisions_per_minute", "collisions_per_second", "cpu_seconds",
                "collisions_per_cpu_second", "peak_rss_bytes", "checkpoints_written", "resumes",
                "checkpoint_every", "checkpoint_seconds", "observe_seconds", "observe_cpu_seconds",
                # speed only, and auto's choice is made whenever the cells are: a resumed process
                # reads a grown system's blocks afresh (docs/INTERFACE.md)
                "small_scan"}


def run(exe, *args, timeout=600):
    return subprocess.run([exe, "run", *map(str, args)], capture_output=True, text=True, timeout=timeout)


def compared(path):
    d = json.loads(pathlib.Path(path).read_text())
    return {k: v for k, v in d.items() if k not in NOT_COMPARED}


@pytest.fixture(scope="module")
def scenes(tmp_path_factory, hdmd):
    """name -> state file: three Table 1 populations from the engine's own
    generator, two small scenes for allpairs (O(N) per scan), and 40,000
    disks for the deep look-ahead's tier (from 2^15 disks), whose calendar
    holds list links back (engine/queue/queue.h, "pending")."""
    d = tmp_path_factory.mktemp("ckpt_states")
    out = {}
    for pop in ("mono+1x50", "mono+30lin", "mono"):
        p = d / f"{pop}.xyz"
        subprocess.run([hdmd, "generate", "--population", pop, "--seed", "1", "--out", p, "--quiet"],
                       check=True)
        out[pop] = p
    out["small-mono"] = states.write(d / "small-mono.xyz", states.mono(400, 0.45, seed=7))
    out["small-huge"] = states.write(d / "small-huge.xyz", states.huge(seed=8))
    out["lattice-40k"] = states.write(d / "lattice-40k.xyz", states.mono_lattice(200, 200, 0.35, seed=9))
    return out


def reference(exe, tmp, args):
    """The run never cut, and without any checkpoint flag."""
    log, summ = tmp / "full.csv", tmp / "full.json"
    p = run(exe, *args, "--event-log", log, "--summary", summ, "--quiet")
    assert p.returncode == 0, p.stderr
    return log, summ


def cut_and_resume(exe, tmp, args, stops, every, overlap_tol=1e-9):
    """Stop at each run-collision count in stops (exit 3), resume, finish."""
    ck, log, summ = tmp / "c.ck", tmp / "cut.csv", tmp / "cut.json"
    p = run(exe, *args, "--event-log", log, "--summary", summ, "--checkpoint", ck,
            "--checkpoint-every", every, "--stop-after", stops[0], "--quiet")
    assert p.returncode == 3, p.stderr
    for k, at in enumerate(stops):
        s = json.loads(summ.read_text())
        assert s["completed"] is False and s["stopped_by"] == "stop-after"
        assert s["run_collisions"] == at and s["checkpoint"] == str(ck)
        assert 0 <= s["max_overlap"] < overlap_tol   # the independent overlap grid, at the checkpoint
        assert ck.exists() and not log.exists()   # the log so far is in its temp file
        more = ["--stop-after", stops[k + 1]] if k + 1 < len(stops) else []
        p = run(exe, "--resume", ck, "--summary", summ, *more, "--quiet")
        assert p.returncode == (3 if more else 0), p.stderr
    assert not ck.exists()            # removed once the run completed
    return log, summ


WARMUP = 5001
NCOLL = 20000

CASES = {
    # name: (scene, run arguments[, warm-up, collisions]: fewer where a scan is long)
    "allpairs-mono": ("small-mono", ["--method", "allpairs"]),
    "allpairs-huge": ("small-huge", ["--method", "allpairs"], 1001, 8000),
    "standard-1x50": ("mono+1x50", ["--method", "standard", "--cell-factor", "1.25"], 501, 2000),
    "standard-30lin": ("mono+30lin", ["--method", "standard"]),
    "generalized-1x50": ("mono+1x50", ["--method", "generalized", "--scale", "1"]),
    "generalized-30lin": ("mono+30lin", ["--method", "generalized", "--scale", "2"]),
    "generalized-1x50-recheck-heap4": ("mono+1x50", ["--method", "generalized", "--scale", "0.75",
                                                       "--multiplicity", "recheck", "--queue", "heap4"]),
    "generalized-30lin-resets": ("mono+30lin", ["--method", "generalized", "--scale", "1",
                                                "--reset-every", "3000"]),
    # the deep tier: a checkpoint taken while the calendar holds a link back saves it as made
    "generalized-deep-40k": ("lattice-40k", ["--method", "generalized", "--scale", "1"], 2001, 20000),
    # hgrid (issue 12): the recipe's levels, and levels forced (saved and checked on resume)
    "hgrid-1x50": ("mono+1x50", ["--method", "hgrid"]),
    "hgrid-30lin-L3-heap4": ("mono+30lin", ["--method", "hgrid", "--levels", "3", "--level-ratio", "2.5",
                                             "--queue", "heap4"]),
    # growth (issue 13): radii, growth steps, the standard method's rebuilt grid and the
    # generalized method's geometries for the interval's end are saved and restored
    "allpairs-mono-grow": ("small-mono", ["--method", "allpairs", "--grow", "0.02"], 2001, 8000),
    "standard-mono-grow": ("small-mono", ["--method", "standard", "--grow", "0.02"]),
    "generalized-mono-grow": ("small-mono", ["--method", "generalized", "--grow", "0.02"]),
    "generalized-30lin-grow": ("mono+30lin", ["--method", "generalized", "--scale", "2", "--grow", "0.02"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_cut_anywhere_same_log_and_summary(case, scenes, hdmd, tmp_path):
    scene, extra, warmup, ncoll = (CASES[case] + (WARMUP, NCOLL))[:4]
    args = ["--state", scenes[scene], "--collisions", ncoll, "--warmup", warmup, *extra]
    full_log, full_summ = reference(hdmd, tmp_path, args)
    # in the warm-up, at its very end, twice in the measurement (off the
    # periodic grid), and periodic checkpoints in between
    stops = [warmup // 3, warmup, warmup + ncoll // 5 + 123, warmup + 3 * ncoll // 4 + 7]
    log, summ = cut_and_resume(hdmd, tmp_path, args, stops, every=ncoll // 8)
    assert log.read_bytes() == full_log.read_bytes()
    a, b = compared(full_summ), compared(summ)
    assert a == b, {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}
    assert b["collisions"] == ncoll and b["warmup_collisions"] == warmup
    assert json.loads(summ.read_text())["resumes"] == 4
    if "--grow" in extra:
        assert b["rescales"] >= 3 and b["growth_rate"] > 0


def test_killed_after_a_checkpoint_resumes_from_it(scenes, hdmd, tmp_path):
    """A process killed (SIGKILL) after a checkpoint left rows beyond it in the
    log's temp file; the resume cuts them off and continues."""
    args = ["--state", scenes["mono+1x50"], "--method", "generalized", "--collisions", NCOLL,
            "--warmup", WARMUP]
    full_log, full_summ = reference(hdmd, tmp_path, args)
    ck, log, summ = tmp_path / "c.ck", tmp_path / "cut.csv", tmp_path / "cut.json"
    p = run(hdmd, *args, "--event-log", log, "--summary", summ, "--checkpoint", ck,
            "--stop-after", 12000, "--quiet")
    assert p.returncode == 3, p.stderr
    tmp_log = pathlib.Path(str(log) + ".tmp")
    with open(tmp_log, "a") as f:       # what the killed process wrote after the checkpoint
        f.write("1.5,1,2\n1.6,3,4\n")
    p = run(hdmd, "--resume", ck, "--summary", summ, "--quiet")
    assert p.returncode == 0, p.stderr
    assert log.read_bytes() == full_log.read_bytes()
    assert compared(summ) == compared(full_summ)


def terminate_after_first_checkpoint(proc, ck):
    deadline = time.time() + 120
    while not ck.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be signalled; make it longer"
    proc.send_signal(signal.SIGTERM)


def test_sigterm_stops_cleanly_and_resumes(scenes, hdmd, tmp_path):
    args = ["--state", scenes["mono+1x50"], "--method", "generalized", "--collisions", 1000000,
            "--warmup", WARMUP, "--observe", "pressure"]
    full_log, full_summ = reference(hdmd, tmp_path, args)
    ck, log, summ = tmp_path / "c.ck", tmp_path / "cut.csv", tmp_path / "cut.json"
    proc = subprocess.Popen([hdmd, "run", *map(str, [*args, "--event-log", log, "--summary", summ,
                                                     "--checkpoint", ck, "--checkpoint-every", 100000])],
                            stderr=subprocess.PIPE, text=True)
    terminate_after_first_checkpoint(proc, ck)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, err
    assert "stopped (SIGTERM)" in err and "--resume" in err
    s = json.loads(summ.read_text())
    assert s["completed"] is False and s["stopped_by"] == "SIGTERM"
    assert 0 < s["run_collisions"] < WARMUP + 1000000
    p = run(hdmd, "--resume", ck, "--summary", summ, "--quiet")
    assert p.returncode == 0, p.stderr
    assert log.read_bytes() == full_log.read_bytes()
    assert compared(summ) == compared(full_summ)


def test_queue_bucket_width_does_not_order_events(scenes, hdmd, tmp_path):
    """A restored calendar is re-tuned (its bucket width differs from the
    uninterrupted run's); ordering is by (t, key) whatever the width: the
    bucketed calendar and the bucket-free heap give the same log and counts."""
    args = ["--state", scenes["mono+30lin"], "--method", "generalized", "--collisions", NCOLL,
            "--warmup", WARMUP]
    logs, summs = [], []
    for q in ("calendar", "heap4"):
        p = run(hdmd, *args, "--queue", q, "--event-log", tmp_path / f"{q}.csv",
                "--summary", tmp_path / f"{q}.json", "--quiet")
        assert p.returncode == 0, p.stderr
        logs.append((tmp_path / f"{q}.csv").read_bytes())
        s = compared(tmp_path / f"{q}.json")
        s.pop("queue")
        summs.append(s)
    assert logs[0] == logs[1]
    assert summs[0] == summs[1]


def test_dump_is_not_a_checkpoint(scenes, hdmd, tmp_path):
    """Continuing from a --dump loses the lazy clocks and pending events: the
    log differs.  (So the byte-for-byte comparisons above can fail.)"""
    st = scenes["mono+1x50"]
    args = ["--method", "generalized", "--warmup", 0]
    p = run(hdmd, "--state", st, *args, "--collisions", 20000, "--event-log", tmp_path / "full.csv", "--quiet")
    assert p.returncode == 0, p.stderr
    p = run(hdmd, "--state", st, *args, "--collisions", 8000, "--event-log", tmp_path / "a.csv",
            "--dump", tmp_path / "d.xyz", "--quiet")
    assert p.returncode == 0, p.stderr
    p = run(hdmd, "--state", tmp_path / "d.xyz", *args, "--collisions", 12000, "--event-log",
            tmp_path / "b.csv", "--quiet")
    assert p.returncode == 0, p.stderr
    joined = (tmp_path / "a.csv").read_text() + (tmp_path / "b.csv").read_text().split("\n", 1)[1]
    assert joined != (tmp_path / "full.csv").read_text()


def build_mutant(tmp_path_factory, define):
    """The engine built with -D{define} (a deliberately broken variant)."""
    d = tmp_path_factory.mktemp("mutant")
    (d / "buildinfo.h").write_text('#define HDMD_BUILD_COMPILER "gcc"\n#define HDMD_BUILD_FLAGS "mutant"\n'
                                   '#define HDMD_BUILD_REVISION "mutant"\n')
    eng = ROOT / "engine"
    src = [str(p) for room in ("memory", "geometry", "registry", "queue", "dynamics", "hgrid", "io", "check",
                               "populations", "observe", "cli") for p in sorted((eng / room).glob("*.c"))]
    exe = d / "hdmd-mutant"
    subprocess.run(["gcc", "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-O1", "-ffp-contract=off",
                    f"-D{define}", f"-I{eng / 'include'}", f"-I{eng}", f"-I{d}",
                    *src, "-lm", "-o", exe], check=True)
    return str(exe)


@pytest.fixture(scope="module")
def mutant(tmp_path_factory):
    """An engine whose restore re-predicts every event instead of re-filing it."""
    return build_mutant(tmp_path_factory, "HDMD_MUTANT_CKPT_REPREDICT")


def test_repredicting_resume_is_caught(mutant, scenes, tmp_path):
    args = ["--state", scenes["mono+1x50"], "--method", "generalized", "--collisions", NCOLL,
            "--warmup", WARMUP]
    full_log, full_summ = reference(mutant, tmp_path, args)
    log, summ = cut_and_resume(mutant, tmp_path, args, [9123], every=0)
    a, b = compared(full_summ), compared(summ)
    assert a != b or log.read_bytes() != full_log.read_bytes()


# ---- refusals -----------------------------------------------------------------

@pytest.fixture
def checkpoint(scenes, hdmd, tmp_path):
    ck = tmp_path / "c.ck"
    p = run(hdmd, "--state", scenes["mono+1x50"], "--method", "generalized", "--collisions", NCOLL,
            "--warmup", WARMUP, "--checkpoint", ck, "--stop-after", 8000, "--quiet")
    assert p.returncode == 3, p.stderr
    return ck


def header_payload(ck):
    return ckfile.header_payload(ck.read_bytes())


def spoil_truncate(ck):
    ck.write_bytes(ck.read_bytes()[:-100])


def spoil_flip(ck):
    h, p = header_payload(ck)
    p = bytearray(p)
    p[len(p) // 2] ^= 0x01
    ck.write_bytes(h + bytes(p))


def spoil_version(ck):
    ck.write_bytes(ck.read_bytes().replace(b"hdmd-checkpoint 2\n", b"hdmd-checkpoint 7\n", 1))


def spoil_precision(ck):
    ck.write_bytes(ck.read_bytes().replace(b"precision=double real_bytes=8",
                                           b"precision=float real_bytes=4", 1))


def spoil_header(ck):
    h, p = header_payload(ck)
    ck.write_bytes(h.split(b"\n")[0] + b"\n" + b"precision=double\n" + p)


def spoil_not_checkpoint(ck):
    ck.write_text("10\nLattice=...\n")


def spoil_empty(ck):
    ck.write_bytes(b"")


REFUSALS = {
    "truncated": (spoil_truncate, "truncated"),
    "corrupted": (spoil_flip, "corrupted"),
    "version": (spoil_version, "format version 7"),
    "precision": (spoil_precision, "precision = float"),
    "header": (spoil_header, "header line 2"),
    "not-a-checkpoint": (spoil_not_checkpoint, "not an hdmd checkpoint"),
    "empty": (spoil_empty, "not an hdmd checkpoint"),
}


@pytest.mark.parametrize("what", sorted(REFUSALS))
def test_bad_checkpoint_refused(what, checkpoint, hdmd, tmp_path):
    spoil, message = REFUSALS[what]
    spoil(checkpoint)
    before = checkpoint.read_bytes()
    summ, dump = tmp_path / "s.json", tmp_path / "d.xyz"
    p = run(hdmd, "--resume", checkpoint, "--summary", summ, "--dump", dump)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and str(checkpoint) in p.stderr, p.stderr
    assert not summ.exists() and not dump.exists()
    assert not list(tmp_path.glob("*.tmp"))
    assert checkpoint.read_bytes() == before


def test_missing_checkpoint_refused(hdmd, tmp_path):
    p = run(hdmd, "--resume", tmp_path / "none.ck")
    assert p.returncode == 2 and "cannot read" in p.stderr


def test_other_precision_build_refuses(checkpoint, engine_build, tmp_path):
    """The float engine refuses a double checkpoint."""
    exe = engine_build("hdmd-float")   # built (up to date) by the fixture, never skipped
    p = run(exe, "--resume", checkpoint)
    assert p.returncode == 2 and "precision = double" in p.stderr


def test_resume_flags(checkpoint, hdmd, tmp_path):
    p = run(hdmd, "--resume", checkpoint, "--method", "standard")
    assert p.returncode == 2 and "--method comes from the checkpoint" in p.stderr
    p = run(hdmd, "--state", "x.xyz", "--method", "generalized", "--collisions", 1, "--checkpoint-every", 5)
    assert p.returncode == 2 and "need --checkpoint" in p.stderr
    p = run(hdmd, "--resume", checkpoint, "--kernel", "fastest")
    assert p.returncode == 2 and "--kernel = 'fastest'" in p.stderr


def test_event_log_missing_refused(scenes, hdmd, tmp_path):
    ck, log = tmp_path / "c.ck", tmp_path / "e.csv"
    p = run(hdmd, "--state", scenes["mono+1x50"], "--method", "generalized", "--collisions", NCOLL,
            "--warmup", 100, "--checkpoint", ck, "--stop-after", 3000, "--event-log", log, "--quiet")
    assert p.returncode == 3, p.stderr
    os.remove(str(log) + ".tmp")
    p = run(hdmd, "--resume", ck, "--summary", tmp_path / "s.json")
    # named with the likely cause: a resume from another directory misses relative paths
    assert p.returncode == 2 and "is missing" in p.stderr and "resume in its directory" in p.stderr
    assert not (tmp_path / "s.json").exists() and not log.exists()


@pytest.mark.parametrize("precision", ["float", "longdouble"])
def test_other_precisions_resume_exactly(precision, scenes, engine_build, tmp_path):
    """The float and long double builds cut and resume exactly too."""
    exe = engine_build(f"hdmd-{precision}")   # built (up to date) by the fixture, never skipped
    args = ["--state", scenes["mono+30lin"], "--method", "generalized", "--collisions", 8000,
            "--warmup", 2001]
    full_log, full_summ = reference(exe, tmp_path, args)
    log, summ = cut_and_resume(exe, tmp_path, args, [1000, 5555], every=1500,
                               overlap_tol=1e-4 if precision == "float" else 1e-9)
    assert log.read_bytes() == full_log.read_bytes()
    assert compared(summ) == compared(full_summ)


PRECISION_CASES = {
    # the restore checks sim.h's invariants in every build (session 15): cell positions to the
    # build's rounding (a float position near 200 is good to 1.5e-5), radii of a growing run to
    # the rounding of r0 F (4e-8 in float); both refused correct float checkpoints at first
    "standard-mono": ("mono", ["--method", "standard"], 0),
    "hgrid-1x50": ("mono+1x50", ["--method", "hgrid"], 0),
    "generalized-30lin-grow": ("mono+30lin", ["--method", "generalized", "--scale", "2", "--grow", "0.02"], 2001),
    "standard-mono-grow": ("small-mono", ["--method", "standard", "--grow", "0.02"], 2001),
    "allpairs-mono-grow": ("small-mono", ["--method", "allpairs", "--grow", "0.02"], 2001),
}


@pytest.mark.parametrize("precision", ["float", "longdouble"])
@pytest.mark.parametrize("case", sorted(PRECISION_CASES))
def test_other_precisions_resume_exactly_at_many_cuts(case, precision, scenes, engine_build, tmp_path):
    """Twelve cuts of one run in the float and long double builds, every method and growth:
    each resume passes the restore's checks and the run is the run never cut."""
    exe = engine_build(f"hdmd-{precision}")
    scene, opts, warmup = PRECISION_CASES[case]
    args = ["--state", scenes[scene], *opts, "--collisions", 8000, "--warmup", warmup]
    full_log, full_summ = reference(exe, tmp_path, args)
    stops = [warmup + 450 * k + k * k for k in range(1, 13)]
    log, summ = cut_and_resume(exe, tmp_path, args, stops, every=10 ** 9,
                               overlap_tol=1e-4 if precision == "float" else 1e-9)
    assert log.read_bytes() == full_log.read_bytes()
    assert compared(summ) == compared(full_summ)


def test_workflow_wrapper_resumes_after_a_kill(scenes, hdmd, tmp_path):
    """workflows/scripts/run_engine.py (every timed workflow run): SIGTERM to
    the wrapper reaches the engine, which checkpoints; the job fails (exit 3);
    the rerun resumes and ends as the uninterrupted run."""
    import sys
    script = ROOT / "workflows" / "scripts" / "run_engine.py"
    base = [sys.executable, str(script), "--engine", hdmd, "--state", str(scenes["mono+1x50"]),
            "--variant", "generalized-dedup", "--value", "1", "--collisions", "1500000",
            "--phase", "scaling"]
    ref = tmp_path / "ref.json"
    subprocess.run([*base, "--summary", str(ref), "--log", str(tmp_path / "ref.log")], check=True,
                   capture_output=True)
    ck, out, log = tmp_path / "ck" / "run.ckpt", tmp_path / "out.json", tmp_path / "out.log"
    cmd = [*base, "--summary", str(out), "--log", str(log), "--checkpoint", str(ck),
           "--checkpoint-every", "200000"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    terminate_after_first_checkpoint(proc, ck)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, err
    assert ck.exists() and not out.exists()
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert not ck.exists()
    a, b = json.loads(ref.read_text()), json.loads(out.read_text())
    assert b["workflow"]["resumed"] is True and b["resumes"] == 1
    assert "--resume" in log.read_text()
    drop = NOT_COMPARED | {"workflow", "summary"}
    assert {k: v for k, v in a.items() if k not in drop} == {k: v for k, v in b.items() if k not in drop}


def test_soak_script_checks_every_checkpoint(scenes, hdmd, tmp_path):
    """workflows/scripts/soak.py (docs/SOAK.md) on a small budget: one row per
    checkpoint with the overlap grid's answer and the energy drift; a check
    that fails fails the job and keeps the rows and the checkpoint."""
    import sys
    script = ROOT / "workflows" / "scripts" / "soak.py"
    base = [sys.executable, str(script), "--engine", hdmd, "--state", str(scenes["mono+30lin"]),
            "--collisions", "50000", "--checkpoint-every", "10000", "--population", "mono+30lin"]
    ck, out = tmp_path / "s.ckpt", tmp_path / "soak.json"
    p = subprocess.run([*base, "--checkpoint", str(ck), "--out", str(out), "--log", str(tmp_path / "s.log")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    s = json.loads(out.read_text())
    assert [r["run_collisions"] for r in s["rows"]] == [10000, 20000, 30000, 40000, 50000]
    assert s["passed"] and s["worst_max_overlap"] < 1e-9 and s["worst_abs_energy_drift_rel"] < 1e-8
    assert s["final"]["resumes"] == 4 and not ck.exists()
    csv_out = tmp_path / "soak.csv"
    p = subprocess.run([sys.executable, str(script), "--table", str(out), str(csv_out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "mono+30lin" in csv_out.read_text()
    # an impossible overlap limit: the first checkpoint fails the job
    ck2, out2 = tmp_path / "f.ckpt", tmp_path / "fail.json"
    p = subprocess.run([*base, "--checkpoint", str(ck2), "--out", str(out2), "--log", str(tmp_path / "f.log"),
                        "--max-overlap", "-1"], capture_output=True, text=True)
    assert p.returncode == 1 and "FAILED at 10000 collisions" in p.stderr
    assert not out2.exists() and ck2.exists() and pathlib.Path(str(ck2) + ".rows.jsonl").exists()


# ---- the sampled observables (velocity, gr, overlap, frames, series) -----------------------
# Their accumulators are in the checkpoint's "observe" section; the files that grow as the run
# goes (frames, series) stay in PATH.tmp until the run completes, the checkpoint records their
# length, and a resume cuts them back to it (what a killed process wrote after it) and goes on.

OBSERVABLES = {
    # name: (--observe, extra flags, files compared)
    "velocity": ("velocity", [], [".velocity.json"]),
    "gr": ("gr", ["--gr-bins", 120], [".gr.json"]),
    "overlap": ("overlap", [], [".overlap.json"]),
    "frames-xyz": ("frames", [], [".frames.xyz"]),
    "frames-gsd": ("frames", ["--frames-format", "gsd"], [".frames.gsd"]),
    "series": ("series", [], [".series.csv"]),
    "all": ("pressure,velocity,gr,overlap,frames,series", [],
            [".velocity.json", ".gr.json", ".overlap.json", ".frames.xyz", ".series.csv"]),
}
GROWING = (".frames.xyz", ".frames.gsd", ".series.csv")
OBS_WARMUP, OBS_NCOLL, OBS_EVERY = 2001, 12000, 1000


def file_bytes(path):
    """The file's bytes; the series without its two process columns (cpu_seconds,
    wall_seconds), which are times, not results."""
    raw = pathlib.Path(path).read_bytes()
    if str(path).endswith(".series.csv"):
        rows = [r.split(b",") for r in raw.splitlines()]
        assert all(len(r) == 10 for r in rows), raw[:300]
        return b"\n".join(b",".join(r[:3] + r[5:]) for r in rows)
    return raw


def obs_args(scenes, name, method="generalized"):
    what, extra, _ = OBSERVABLES[name]
    return ["--state", scenes["mono+30lin"], "--method", method, "--collisions", OBS_NCOLL, "--warmup",
            OBS_WARMUP, "--observe", what, "--observe-every", OBS_EVERY, *extra]


def obs_cut_and_resume(exe, tmp, args, suffixes, stops, kill_garbage=True):
    """Cut at each of stops, resume; before each resume, append garbage to the growing
    files' temp files (a process killed after its checkpoint).  Returns the prefix."""
    ck, pre, summ = tmp / "c.ck", tmp / "cut", tmp / "cut.json"
    p = run(exe, *args, "--observe-out", pre, "--summary", summ, "--checkpoint", ck,
            "--checkpoint-every", 3500, "--stop-after", stops[0], "--quiet")
    assert p.returncode == 3, p.stderr
    for k in range(len(stops)):
        for suf in suffixes:     # no half-written output: nothing under the final names
            assert not pathlib.Path(f"{pre}{suf}").exists()
            if suf in GROWING and stops[k] > OBS_WARMUP and kill_garbage:
                with open(f"{pre}{suf}.tmp", "ab") as f:
                    f.write(b"half a frame, written after the checkpoint\n" * 3)
        more = ["--stop-after", stops[k + 1]] if k + 1 < len(stops) else []
        p = run(exe, "--resume", ck, "--summary", summ, *more, "--quiet")
        assert p.returncode == (3 if more else 0), p.stderr
    assert not ck.exists() and not list(tmp.glob("*.tmp"))
    return pre, summ


@pytest.mark.parametrize("name", sorted(OBSERVABLES))
def test_observables_resume_to_the_same_files(name, scenes, hdmd, tmp_path):
    args = obs_args(scenes, name)
    suffixes = OBSERVABLES[name][2]
    full, full_summ = tmp_path / "full", tmp_path / "full.json"
    p = run(hdmd, *args, "--observe-out", full, "--summary", full_summ, "--quiet")
    assert p.returncode == 0, p.stderr
    # in the warm-up, at its end, on a sample, between samples, just before the end
    stops = [700, OBS_WARMUP, OBS_WARMUP + 3 * OBS_EVERY, OBS_WARMUP + 7 * OBS_EVERY + 321,
             OBS_WARMUP + OBS_NCOLL - 5]
    pre, summ = obs_cut_and_resume(hdmd, tmp_path, args, suffixes, stops)
    for suf in suffixes:
        assert file_bytes(f"{pre}{suf}") == file_bytes(f"{full}{suf}"), suf
    a, b = compared(full_summ), compared(summ)
    a.pop("observe_files"), b.pop("observe_files")
    assert a == b, {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}
    assert b["observe_samples"] == OBS_NCOLL // OBS_EVERY + 1


def test_gsd_frames_resumed_are_read_by_gsd(scenes, hdmd, tmp_path):
    """The continued GSD file is a valid one (index written at the end, as always)."""
    gsd_hoomd = pytest.importorskip("gsd.hoomd")
    pre, _ = obs_cut_and_resume(hdmd, tmp_path, obs_args(scenes, "frames-gsd"), [".frames.gsd"],
                                [OBS_WARMUP + 2500, OBS_WARMUP + 9000])
    with gsd_hoomd.open(f"{pre}.frames.gsd", "r") as t:
        assert len(t) == OBS_NCOLL // OBS_EVERY + 1
        assert [int(f.configuration.step) for f in t][:3] == [0, 1000, 2000]


@pytest.fixture(scope="module")
def obs_mutant(tmp_path_factory):
    """An engine whose checkpoint loses a sum of the velocity histogram (<u^4>)."""
    return build_mutant(tmp_path_factory, "HDMD_MUTANT_CKPT_OBS")


def test_broken_observable_save_is_caught(obs_mutant, scenes, tmp_path):
    args = obs_args(scenes, "velocity")
    full = tmp_path / "full"
    p = run(obs_mutant, *args, "--observe-out", full, "--quiet")
    assert p.returncode == 0, p.stderr
    pre, _ = obs_cut_and_resume(obs_mutant, tmp_path, args, [".velocity.json"], [OBS_WARMUP + 4321])
    assert file_bytes(f"{pre}.velocity.json") != file_bytes(f"{full}.velocity.json")


@pytest.fixture
def obs_checkpoint(scenes, hdmd, tmp_path):
    ck = tmp_path / "run.ck"
    p = run(hdmd, *obs_args(scenes, "all"), "--observe-out", tmp_path / "o", "--checkpoint", ck,
            "--stop-after", OBS_WARMUP + 4500, "--quiet")
    assert p.returncode == 3, p.stderr
    return ck


def sections(ck):
    """header lines, [[name, bytes]] of a checkpoint."""
    return ckfile.split(ck.read_bytes())


def write_sections(ck, h, secs):
    """A checkpoint with these sections and a correct checksum (damage the checksum cannot see)."""
    ck.write_bytes(ckfile.join(h, secs))


def spoil_observe_short(ck):
    h, secs = sections(ck)
    write_sections(ck, h, [(n, b[:len(b) // 2] if n == b"observe" else b) for n, b in secs])


def spoil_observe_long(ck):
    h, secs = sections(ck)
    write_sections(ck, h, [(n, b + b"\0" * 8 if n == b"observe" else b) for n, b in secs])


def spoil_observe_gone(ck):
    h, secs = sections(ck)
    write_sections(ck, h, [(n, b) for n, b in secs if n != b"observe"])


def spoil_frames_short(ck):
    tmp = pathlib.Path(str(ck.parent / "o") + ".frames.xyz.tmp")
    tmp.write_bytes(tmp.read_bytes()[:-1000])


def spoil_series_gone(ck):
    os.remove(str(ck.parent / "o") + ".series.csv.tmp")


OBS_REFUSALS = {
    "truncated": (spoil_truncate, "truncated"),
    "corrupted": (spoil_flip, "corrupted"),
    "observe-section-short": (spoil_observe_short, "malformed"),
    "observe-section-long": (spoil_observe_long, "too many"),
    "observe-section-gone": (spoil_observe_gone, "no 'observe' section"),
    "frames-file-short": (spoil_frames_short, "fewer than the"),
    "series-file-gone": (spoil_series_gone, "is missing"),
}


@pytest.mark.parametrize("what", sorted(OBS_REFUSALS))
def test_bad_observables_checkpoint_refused(what, obs_checkpoint, hdmd, tmp_path):
    """Refused with exit 2 and the problem named; no output appears under a final name."""
    spoil, message = OBS_REFUSALS[what]
    spoil(obs_checkpoint)
    summ, dump = tmp_path / "s.json", tmp_path / "d.xyz"
    p = run(hdmd, "--resume", obs_checkpoint, "--summary", summ, "--dump", dump)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr, p.stderr
    assert not summ.exists() and not dump.exists()
    assert not [f for f in tmp_path.glob("o.*") if not f.name.endswith(".tmp")]


def resumed_with(hdmd, tmp_path, args, *flags):
    """Run args whole, and cut at 9,000 collisions and resumed with flags: the same event log,
    byte for byte.  Returns the two summaries' paths (whole, resumed)."""
    full_log, full_summ = reference(hdmd, tmp_path, args)
    ck, log, summ = tmp_path / "c.ck", tmp_path / "cut.csv", tmp_path / "cut.json"
    p = run(hdmd, *args, "--event-log", log, "--summary", summ, "--checkpoint", ck, "--stop-after", 9000,
            "--quiet")
    assert p.returncode == 3, p.stderr
    p = run(hdmd, "--resume", ck, "--summary", summ, *flags, "--quiet")
    assert p.returncode == 0, p.stderr
    assert log.read_bytes() == full_log.read_bytes()
    return full_summ, summ


def test_resume_on_another_kernel(scenes, hdmd, tmp_path):
    """--kernel beside --resume: every kernel gives the same bits (tests/test_engine_kernels.py),
    so a run may be continued on another (a cluster node with other vector units)."""
    kernels = [k for k in ("scalar", "avx2", "avx512")
               if run(hdmd, "--state", scenes["mono+30lin"], "--method", "generalized", "--collisions", 1,
                      "--kernel", k, "--observe", "none", "--quiet").returncode == 0]
    args = ["--state", scenes["mono+30lin"], "--method", "generalized", "--collisions", NCOLL, "--warmup", WARMUP,
            "--kernel", kernels[-1]]
    full_summ, summ = resumed_with(hdmd, tmp_path, args, "--kernel", "scalar")
    a, b = compared(full_summ), compared(summ)
    assert b.pop("kernel") == "scalar" and a.pop("kernel") == kernels[-1]
    assert a == b


def test_resume_with_another_small_scan(scenes, hdmd, tmp_path):
    """--small-scan beside --resume: direct and batch give the same bits
    (tests/test_engine_kernels.py), so a run cut with one continues with the other."""
    args = ["--state", scenes["mono+30lin"], "--method", "generalized", "--collisions", NCOLL, "--warmup", WARMUP,
            "--small-scan", "batch"]
    full_summ, summ = resumed_with(hdmd, tmp_path, args, "--small-scan", "direct")
    assert json.loads(summ.read_text())["small_scan"] == "direct"
    assert json.loads(full_summ.read_text())["small_scan"] == "batch"
    assert compared(full_summ) == compared(summ)


# ------------------------------------------- the growth block's two formats ---
GRW1, GRW2 = b"HDMDGRW1"[::-1], b"HDMDGRW2"[::-1]  # the tags' little-endian bytes
JAM_AT = 8 + 12 * 8 + 4 + 2 * 8  # tag, the struct's scalars, stopped, grow_at, grow_g (double build)


def with_growth_block(ck, change):
    """The checkpoint with its sim section's growth block (engine/dynamics/growth.c)
    passed through change(sim bytes, offset of the tag), the checksum made right."""
    h, secs = sections(ck)
    out = []
    for name, b in secs:
        if name == b"sim":
            at = b.index(GRW2)
            assert b.find(GRW2, at + 1) < 0
            b = change(b, at)
        out.append((name, b))
    write_sections(ck, h, out)


def test_a_growth_block_of_the_first_format_is_read(scenes, hdmd, tmp_path):
    """Session 15 added the jam's clock value and count to the growth block
    (HDMDGRW2); a checkpoint of session 14's engines (HDMDGRW1, the same without
    them) must still resume.  Cut far from any jam, it resumes to the run never
    cut.  The checkpoint is made HDMDGRW1 by hand: its tag, and the 16 bytes cut."""
    args = ["--state", scenes["small-mono"], "--method", "generalized", "--grow", "0.02", "--collisions", NCOLL,
            "--warmup", WARMUP]
    full_log, full_summ = reference(hdmd, tmp_path, args)
    ck, log, summ = tmp_path / "c.ck", tmp_path / "cut.csv", tmp_path / "cut.json"
    p = run(hdmd, *args, "--event-log", log, "--summary", summ, "--checkpoint", ck, "--stop-after", 9000, "--quiet")
    assert p.returncode == 3, p.stderr
    with_growth_block(ck, lambda b, at: b[:at] + GRW1 + b[at + 8:at + JAM_AT] + b[at + JAM_AT + 16:])
    p = run(hdmd, "--resume", ck, "--summary", summ, "--quiet")
    assert p.returncode == 0, p.stderr
    assert log.read_bytes() == full_log.read_bytes()
    assert compared(summ) == compared(full_summ)


def test_a_negative_jam_count_is_refused(scenes, hdmd, tmp_path):
    """A growth block whose jam count is negative (a checksum cannot see a wrong
    writer) is refused by name, exit 2, and nothing is written."""
    args = ["--state", scenes["small-mono"], "--method", "generalized", "--grow", "0.02", "--collisions", NCOLL,
            "--warmup", WARMUP]
    ck, summ = tmp_path / "c.ck", tmp_path / "cut.json"
    p = run(hdmd, *args, "--summary", summ, "--checkpoint", ck, "--stop-after", 9000, "--quiet")
    assert p.returncode == 3, p.stderr
    minus_one = (-1).to_bytes(8, "little", signed=True)
    with_growth_block(ck, lambda b, at: b[:at + JAM_AT + 8] + minus_one + b[at + JAM_AT + 16:])
    summ.unlink()
    p = run(hdmd, "--resume", ck, "--summary", summ, "--quiet")
    assert p.returncode == 2, p.stderr
    assert "the growth block is invalid: its jam count is -1" in p.stderr, p.stderr
    assert not summ.exists()
