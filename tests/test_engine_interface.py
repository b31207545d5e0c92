"""The engine's interface as docs/INTERFACE.md states it: every documented
flag is in `hdmd run --help` and accepted; the summary has every documented
key; state files round-trip bit-exactly; the event log's format; `hdmd
version` names the precision; and every exported symbol of the library
starts with hdmd_ (the prefix rule of engine/include/hdmd.h).
"""
import math
import pathlib
import re
import subprocess

import numpy as np
import pytest

from hdmdpy import enginerun, formats, states

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "INTERFACE.md").read_text()


def section(title):
    """The text of the INTERFACE.md section whose heading contains title."""
    m = re.search(r"^#+ .*" + re.escape(title) + r".*$", DOC, re.M)
    assert m, f"INTERFACE.md has no section {title!r}"
    rest = DOC[m.end():]
    nxt = re.search(r"^#+ ", rest, re.M)
    return rest[:nxt.start()] if nxt else rest


def documented_flags():
    return re.findall(r"^\| `(--[a-z][a-z-]*)", section("`run` options"), re.M)


def documented_keys():
    """(key, condition) for every key of the summary table; condition is the
    observable the row says it comes 'with', or None."""
    out = []
    for line in section("JSON summary keys").splitlines():
        m = re.match(r"^\| (`[^|]*`) \| (.*)\|$", line)
        if not m or m.group(1).startswith("`key"):
            continue
        cond = re.match(r"with `(\w+)`", m.group(2).strip())
        for k in re.findall(r"`(\w+)`", m.group(1)):
            out.append((k, cond.group(1) if cond else None))
    return out


@pytest.fixture(scope="module")
def small_state(tmp_path_factory):
    d = tmp_path_factory.mktemp("iface")
    st = states.mono(200, 0.35, seed=501)
    return states.write(d / "s.xyz", st, seed=42, population="mono"), st


def test_interface_doc_parses():
    flags = documented_flags()
    assert {"--state", "--method", "--collisions", "--warmup", "--scale", "--cell-factor",
            "--multiplicity", "--event-log", "--dump", "--summary", "--max-wall"} <= set(flags)
    keys = {k for k, _ in documented_keys()}
    assert {"method", "n", "scale", "cells_per_side", "area_fraction", "collisions", "cell_crossings",
            "events", "pair_checks", "wall_seconds", "collisions_per_minute", "sim_time",
            "kinetic_energy_initial", "kinetic_energy_final", "momentum_final", "max_overlap",
            "pressure_Z", "seed", "build"} <= keys


def test_help_documents_every_flag(run_hdmd):
    text = run_hdmd("run", "--help").stdout
    missing = [f for f in documented_flags() if not re.search(re.escape(f) + r"\b", text)]
    assert not missing, f"hdmd run --help does not document {missing}"
    assert run_hdmd("help", "run").stdout == text
    for cmd in ("generate", "geometry"):
        assert run_hdmd(cmd, "--help").stdout.strip()
    assert "run" in run_hdmd("help").stdout


# a valid value for every flag of the table (files go to the test's folder)
def flag_value(flag, tmp):
    return {"--warmup": "5", "--scale": "1.5", "--cell-factor": "1.2", "--multiplicity": "recheck",
            "--root": "textbook", "--crossing-scan": "forward", "--reset-every": "50",
            "--observe": "pressure", "--observe-out": str(tmp / "obs"), "--observe-every": "20",
            "--frames-format": "xyz", "--gr-rmax": "3", "--gr-bins": "50", "--velocity-bins": "30",
            "--event-log": str(tmp / "e.csv"), "--dump": str(tmp / "d.xyz"),
            "--summary": str(tmp / "s.json"), "--progress": "0", "--max-wall": "0",
            "--hosts": "sparse", "--queue": "heap4", "--kernel": "scalar", "--small-scan": "batch",
            "--checkpoint": str(tmp / "c.ck"), "--levels": "2", "--level-ratio": "1.5", "--grow": "0.01"}.get(flag)


@pytest.mark.parametrize("flag", [f for f in documented_flags()
                                  if f not in ("--state", "--method", "--collisions",
                                               # need --checkpoint or a checkpoint: tests/test_checkpoint.py
                                               "--checkpoint-every", "--stop-after", "--resume",
                                               # needs --grow: tests/test_growth.py
                                               "--until-pressure")])
def test_every_documented_flag_is_accepted(flag, run_hdmd, small_state, tmp_path):
    path, _ = small_state
    value = flag_value(flag, tmp_path)
    assert value is not None, f"the test knows no value for the documented flag {flag}"
    method = {"--cell-factor": "standard", "--levels": "hgrid", "--level-ratio": "hgrid"}.get(flag, "generalized")
    proc = run_hdmd("run", "--state", path, "--method", method, "--collisions", 100, flag, value,
                    "--quiet", check=False)
    assert proc.returncode == 0, f"{flag} {value}: {proc.stderr}"


def test_summary_has_every_documented_key(hdmd, small_state, tmp_path):
    path, st = small_state
    (tmp_path / "obs").mkdir()
    plain = enginerun.run(hdmd, path, tmp_path, "plain", "generalized", 500).summary
    full = enginerun.run(hdmd, path, tmp_path, "full", "generalized", 500, "--observe",
                         "pressure,velocity,gr,overlap,frames,events", "--observe-out",
                         tmp_path / "obs" / "x").summary
    keys = documented_keys()
    missing = [k for k, cond in keys if cond is None and k not in plain]
    assert not missing, f"summary lacks {missing}"
    missing = [k for k, _ in keys if k not in full]
    assert not missing, f"summary with every observable lacks {missing}"
    for k in ("compiler", "flags", "precision", "revision"):
        assert isinstance(plain["build"][k], str) and plain["build"][k], k
    assert plain["build"]["precision"] == "double"
    # values that the test can know
    assert plain["method"] == "generalized" and plain["multiplicity"] == "dedup"
    assert plain["n"] == st["n"] and plain["seed"] == 42 and plain["population"] == "mono"
    assert plain["area_fraction"] == pytest.approx(states.area_fraction(st), rel=1e-12)
    assert plain["cells_per_side"] == plain["cells_x"] == math.floor(st["lx"] * 1)
    assert plain["collisions"] == 500 and plain["warmup_collisions"] == 0
    assert plain["collisions_per_minute"] == pytest.approx(60 * plain["collisions_per_second"], rel=1e-9)
    assert len(plain["momentum_initial"]) == 2 and len(plain["momentum_final"]) == 2
    assert plain["kT_kinetic"] == pytest.approx(plain["kinetic_energy_final"] / st["n"], rel=1e-12)
    assert plain["stopped_by_wall_limit"] is False and plain["peak_rss_bytes"] > 0


def test_summary_seed_is_null_without_one(hdmd, tmp_path):
    p = states.write(tmp_path / "s.xyz", states.mono(100, 0.3, seed=502))
    s = enginerun.run(hdmd, p, tmp_path, "r", "allpairs", 10).summary
    assert s["seed"] is None and s["population"] is None


def awkward_state():
    """Numbers whose decimal form is long: thirds, near-ulps, tiny and huge
    magnitudes, negative zero velocity, non-contiguous and negative ids."""
    rng = np.random.default_rng(503)
    L = 37.0 / 3.0
    x, y, r = states.insert(L, L * 1.1, rng.uniform(0.1, 0.6, 30), rng)
    v = rng.normal(size=(30, 2)) / 3.0
    v[0] = [1e-300, -2.5e-17]
    v[1] = [-0.0, 1.0 + 2.0 ** -52]
    m = rng.uniform(0.5, 3.0, 30) / 7.0
    m[2] = 1e200
    st = states.make_state(L, L * 1.1, x, y, r, vx=v[:, 0], vy=v[:, 1], mass=m,
                           ids=np.array([-5, 0, 9007199254740] + list(range(3, 30))) * 1)
    st["time"] = 1.0 / 7.0
    return st


def test_state_round_trips_bit_exactly(hdmd, tmp_path):
    st = awkward_state()
    p = states.write(tmp_path / "in.xyz", st, seed=7, population="custom", unit_length_m=1e-08,
                     temperature_K=300, density_kg_m3=1000, kT=1, note="kept")
    r = enginerun.run(hdmd, p, tmp_path, "rt", "generalized", 0, dump=True, log=True)
    a, b = formats.read_xyz(p), formats.read_xyz(r.dump)
    for k in ("id", "x", "y", "vx", "vy", "radius", "mass"):
        assert np.array_equal(a[k], b[k]), f"column {k} changed"
        if a[k].dtype.kind == "f":
            assert np.array_equal(np.signbit(a[k]), np.signbit(b[k])), f"sign of zero in {k}"
    assert (a["lx"], a["ly"], a["time"]) == (b["lx"], b["ly"], b["time"])
    for key in ("seed", "population", "unit_length_m", "temperature_K", "density_kg_m3", "kT", "note"):
        assert key in b["header"], f"header key {key} dropped"
        assert float(b["header"][key]) == float(a["header"][key]) if key not in ("population", "note") \
            else b["header"][key] == a["header"][key]
    # and the dump of the dump is the same text
    r2 = enginerun.run(hdmd, r.dump, tmp_path, "rt2", "allpairs", 0, dump=True)
    assert r2.dump.read_text() == r.dump.read_text()
    assert r.summary["sim_time"] == 0 and r.events()[0].size == 0


def test_two_component_columns_are_read(hdmd, tmp_path):
    st = states.mono(50, 0.3, seed=504)
    p = tmp_path / "two.xyz"
    with open(p, "w") as f:
        f.write(f"{st['n']}\nLattice=\"{float(st['lx'])!r} 0 0 0 {float(st['ly'])!r} 0 0 0 1\" "
                "Properties=id:I:1:pos:R:2:velo:R:2:radius:R:1:mass:R:1 Time=0\n")
        for k in range(st["n"]):
            vals = [float(st[c][k]) for c in ("x", "y", "vx", "vy", "radius", "mass")]
            f.write(f"{k} " + " ".join(repr(v) for v in vals) + "\n")
    q = states.write(tmp_path / "three.xyz", st)
    r2 = enginerun.run(hdmd, p, tmp_path, "two", "generalized", 300, dump=True)
    r3 = enginerun.run(hdmd, q, tmp_path, "three", "generalized", 300)
    enginerun.compare_logs(r3.log, r2.log)
    assert np.array_equal(formats.read_xyz(r2.dump)["id"], np.arange(st["n"]))


def test_event_log_format(hdmd, small_state, tmp_path):
    path, st = small_state
    r = enginerun.run(hdmd, path, tmp_path, "log", "standard", 400)
    lines = r.log.read_text().splitlines()
    assert lines[0] == "time,i,j" and len(lines) == 401
    ids = set(st["id"].tolist())
    for line in lines[1:]:
        t, i, j = line.split(",")
        assert int(i) < int(j) and int(i) in ids and int(j) in ids
        assert format(float(t), ".17g") == t, f"time {t} is not written with 17 significant digits"


def test_warmup_is_not_logged(hdmd, small_state, tmp_path):
    path, _ = small_state
    full = enginerun.run(hdmd, path, tmp_path, "full", "generalized", 300)
    part = enginerun.run(hdmd, path, tmp_path, "part", "generalized", 200, warmup=100)
    t, p = full.events()
    t2, p2 = part.events()
    assert part.summary["warmup_collisions"] == 100 and len(t2) == 200
    assert np.array_equal(p[100:], p2) and np.array_equal(t[100:], t2)
    assert part.summary["sim_time"] == pytest.approx(t[-1] - t[99], rel=1e-12)


@pytest.mark.parametrize("binary,precision", [("hdmd", "double"), ("hdmd-float", "float"),
                                              ("hdmd-longdouble", "longdouble")])
def test_version_names_the_precision(binary, precision, engine_build):
    exe = engine_build(binary)
    out = subprocess.run([str(exe), "version"], capture_output=True, text=True, check=True).stdout
    assert re.search(r"^precision: " + precision + r"$", out, re.M), out
    assert out.startswith("hdmd ")


def test_exported_symbols_have_the_prefix():
    """CI guard: every symbol that libhdmd.a defines and exports starts with
    hdmd_ (so the library can be linked into other programs, rebound-style)."""
    subprocess.run(["make", "-s", "-C", str(ROOT / "engine"), "lib"], check=True, capture_output=True)
    lib = ROOT / "engine" / "build" / "double" / "libhdmd.a"
    out = subprocess.run(["nm", "-g", "--defined-only", str(lib)], capture_output=True, text=True,
                         check=True).stdout
    syms = [ln.split()[-1] for ln in out.splitlines()
            if ln.strip() and not ln.endswith(":") and len(ln.split()) >= 3]
    assert len(syms) > 20, "nm found (almost) nothing: is the library built?"
    bad = sorted(s for s in syms if not s.startswith("hdmd_"))
    assert not bad, f"exported symbols without the hdmd_ prefix: {bad}"


def test_max_wall_bounds_a_run_without_collisions(hdmd, tmp_path):
    """Two disks flying along parallel rows never meet; the cell methods
    keep processing crossings.  --max-wall 1 must still end the run (the
    summary says stopped_by_wall_limit)."""
    st = states.make_state(50.0, 50.0, [5.0, 5.0], [5.0, 20.0], [0.5, 0.5], vx=[1, -1], vy=[0, 0],
                           mass=[1, 1])
    p = states.write(tmp_path / "s.xyz", st)
    r = enginerun.run(hdmd, p, tmp_path, "r", "generalized", 1, "--max-wall", 1, timeout=6)
    assert r.summary["stopped_by_wall_limit"] is True and r.summary["collisions"] == 0
    assert r.summary["wall_seconds"] < 5


def test_run_lets_go_of_the_state_while_it_runs(hdmd, tmp_path):
    """Unless an observable samples the state, `hdmd run` hands the state's per-disk
    values to the simulation (hdmd_sim_create_taking: freed before the cells and the
    calendar are made, given back by hdmd_sim_finish after the calendar and the cells
    are freed).  Peak memory is deterministic enough to compare: at N = 2e5 the peak
    must be at least 30 bytes a disk below a run that keeps them (--observe velocity:
    48 bytes of values, a histogram of a few kB), and the final state and the event log
    must be the same bits.  (A sanitizer build keeps freed memory in quarantine, so there
    only the bits are compared.)"""
    st = states.mono_lattice(500, 400, 0.16, seed=7)
    p = states.write(tmp_path / "s.xyz", st)
    runs = {obs: enginerun.run(hdmd, p, tmp_path, obs, "generalized", 20000, "--observe", obs,
                               "--observe-out", tmp_path / f"o-{obs}", "--observe-every", 10000,
                               dump=True)
            for obs in ("none", "velocity")}
    assert runs["none"].dump.read_bytes() == runs["velocity"].dump.read_bytes()
    assert runs["none"].log.read_bytes() == runs["velocity"].log.read_bytes()
    if "sanitize" in runs["none"].summary["build"]["flags"]:
        return
    n = st["n"]
    peak = {k: r.summary["peak_rss_bytes"] / n for k, r in runs.items()}
    assert peak["none"] < peak["velocity"] - 30, peak


def test_run_stops_between_events(c_unit):
    """hdmd_sim_run(s, n, t_stop) stopped by t_stop leaves the clock at t_stop, so that
    hdmd_sim_sync shows the disks between two events, and hdmd_sim_next_event names the
    next event's time (tests/c/test_clock.c, on allpairs, standard, generalized and hgrid):
    the stop processes nothing, the synced positions are the earlier ones moved on by
    v dt, the next event is at the named time, a t_stop in the past moves nothing, and a
    run stopped halfway between every two collisions logs the same collisions, bit for
    bit, as one that never stopped.  (Before, the clock stayed at the last event, which
    left compression unable to grow two disks: tests/test_fuzz.py.)"""
    rc, lines, out = c_unit("test_clock")
    names = {ln.split()[1] for ln in lines}
    for m in ("allpairs", "standard", "generalized", "hgrid"):
        for c in ("clock_at_t_stop", "stop_runs_nothing", "sync_between", "next_is_next", "stop_in_the_past",
                  "same_sequence"):
            assert f"{c}_{m}" in names, out
    assert rc == 0 and not any(" FAIL" in ln for ln in lines), out
