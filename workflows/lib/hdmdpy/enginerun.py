"""Running `hdmd run` from the engine tests and comparing what it wrote.

run(exe, state, outdir, tag, method, collisions, *opts) runs the engine with a
summary (and, on request, an event log and a dump) in outdir and returns a
Run with the parsed summary and the paths.  compare_logs() compares two event
logs row by row: pairs exactly, times to a relative 1e-12.
"""
import concurrent.futures
import dataclasses
import os
import pathlib
import subprocess

import numpy as np

from hdmdpy import formats


@dataclasses.dataclass
class Run:
    args: list
    summary: dict
    log: pathlib.Path
    dump: pathlib.Path
    stderr: str

    def events(self):
        return formats.read_events(self.log)


def run(exe, state, outdir, tag, method, collisions, *opts, log=True, dump=False,
        warmup=0, timeout=900):
    outdir = pathlib.Path(outdir)
    summ = outdir / f"{tag}.json"
    logp = outdir / f"{tag}.csv"
    dumpp = outdir / f"{tag}.dump.xyz"
    args = [str(exe), "run", "--state", str(state), "--method", method,
            "--collisions", str(collisions), "--summary", str(summ), "--quiet"]
    if warmup:
        args += ["--warmup", str(warmup)]
    if log:
        args += ["--event-log", str(logp)]
    if dump:
        args += ["--dump", str(dumpp)]
    args += [str(o) for o in opts]
    try:
        proc = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"{' '.join(args)}: no result after {timeout} s") from e
    if proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stderr}")
    return Run(args, formats.read_summary(summ), logp, dumpp, proc.stderr)


def run_many(jobs, workers=None):
    """Run a dict name -> (positional args of run(), optional dict of its
    keyword args) concurrently, two engine processes at a time by default
    (the machine's two cores).  Returns name -> Run, or name -> the
    exception it raised (re-raised by result())."""
    workers = workers or min(2, os.cpu_count() or 1)
    out = {}
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        futs = {}
        for name, job in jobs.items():
            args, kw = (job[:-1], job[-1]) if isinstance(job[-1], dict) else (job, {})
            futs[pool.submit(run, *args, **kw)] = name
        for f in concurrent.futures.as_completed(futs):
            name = futs[f]
            try:
                out[name] = f.result()
            except Exception as e:  # reported by the test that asks for it
                out[name] = e
    return out


def result(runs, name):
    r = runs[name]
    if isinstance(r, Exception):
        raise r
    return r


def compare_logs(ref, got, n=None, rtol=1e-12):
    """Assert that the first n rows (all of ref's when n is None) of two event
    logs agree: pairs exactly, |dt| <= rtol * max(|t|, t_end / rows) so that
    times near 0 are not held to a relative bound.  Returns the number of
    rows whose times are bit-identical."""
    t0, p0 = formats.read_events(ref)
    t1, p1 = formats.read_events(got)
    n = len(p0) if n is None else n
    assert len(p0) >= n, f"reference log {ref} has {len(p0)} rows, fewer than {n}"
    assert len(p1) >= n, f"log {got} has {len(p1)} rows, fewer than {n}"
    t0, p0, t1, p1 = t0[:n], p0[:n], t1[:n], p1[:n]
    bad = np.flatnonzero(np.any(p0 != p1, axis=1))
    if len(bad):
        k = int(bad[0])
        lo, hi = max(0, k - 2), min(n, k + 3)
        ctx = "\n".join(f"  #{q}: ref t={t0[q]!r} {tuple(p0[q])}   got t={t1[q]!r} {tuple(p1[q])}"
                        for q in range(lo, hi))
        raise AssertionError(f"collision #{k} (of {n}) differs: {len(bad)} rows differ\n{ctx}")
    scale = max(abs(float(t0[-1])) / max(n, 1), 1e-300) if n else 1.0
    dt = np.abs(t1 - t0)
    lim = rtol * np.maximum(np.abs(t0), scale)
    over = np.flatnonzero(dt > lim)
    if len(over):
        k = int(over[0])
        raise AssertionError(f"collision #{k} {tuple(p0[k])}: time {t1[k]!r} vs reference {t0[k]!r} "
                             f"(|dt| = {dt[k]:.3g} > {lim[k]:.3g}); {len(over)} rows off")
    return int(np.sum(t0 == t1))


def check_log_consistency(r, n, t_start=0.0):
    """A run's own log is in time order, has n rows with i < j, and the
    summary's sim_time is the time of the last collision: a collision
    discovered late is processed at its (past) time, so sim_time runs ahead
    of the last logged collision or the log goes back in time."""
    t, p = r.events()
    assert len(t) == n == r.summary["collisions"], (len(t), n, r.summary["collisions"])
    assert np.all(p[:, 0] < p[:, 1]), "event log rows must have i < j"
    back = np.flatnonzero(np.diff(t) < 0)
    assert len(back) == 0, (f"event log goes back in time at row {int(back[0]) + 1}: "
                            f"{t[back[0]]!r} then {t[back[0] + 1]!r} {tuple(p[back[0] + 1])}")
    if n:
        st = r.summary["sim_time"]
        span = t[-1] - t_start
        assert abs(st - span) <= 1e-12 * max(abs(t[-1]), 1e-300), (
            f"sim_time {st!r} != {span!r}, the time of the last collision since the start: an "
            f"event was processed after time had moved past it (a collision found late)")
