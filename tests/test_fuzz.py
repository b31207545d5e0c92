"""Hostile input, fuzzed (Hypothesis): state files, population files, the
command lines of `hdmd run`, `hdmd generate` and `hdmd geometry`, and
checkpoints whose sections were changed and their checksum made right again.

The contract (docs/INTERFACE.md, docs/POPULATIONS.md): every input ends in
  * exit 0 with a valid result: every output file asked for is there, the
    summary is strict JSON whose energies, momenta and overlap are finite
    numbers, the dump reads back with the disks announced, the event log has
    one row per collision; or
  * exit 2 with a short message on stderr that names the field (the line, the
    key or the option), and no output file at all -- no result, no .tmp;
never a signal (crash), a hang (every run has a timeout, and `run` gets
--max-wall so that a legal state that never collides ends), exit 1, an
empty message or half-written output.  Sanitizer findings abort with exit
1 and a report (`make test` runs this file against bin/hdmd-sanitize too).
`generate` may also exit 1 with "could not reach" for a density that is
merely too high to pack (documented in docs/POPULATIONS.md); the fuzzer
keeps its populations dilute enough that this is rare.

The values include ones that parse but make no physical sense: velocities and
masses whose kinetic energy overflows, radii near the largest double, boxes of
1e-300, counts past int64, NaN and infinity spelled in several ways, huge
disk-count headers with few lines.

Budget: CI runs a few hundred examples in all, derandomized (the same
examples every run).  A long session (random, more examples):
    make fuzz                       # HDMD_FUZZ_EXAMPLES=2000 by default
    HDMD_FUZZ_EXAMPLES=20000 .venv/bin/python -m pytest tests/test_fuzz.py
HDMD_EXE=engine/bin/hdmd-sanitize runs it against the sanitizer build.
"""
import json
import math
import os
import pathlib
import re
import subprocess
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from hdmdpy import checkpoint as ckfile
from hdmdpy import formats

LONG = int(os.environ.get("HDMD_FUZZ_EXAMPLES", "0") or 0)
SANITIZED = "sanitize" in os.environ.get("HDMD_EXE", "")
TIMEOUT = 120 if SANITIZED else 30     # a hang, not a slow run: --max-wall is 0.3 s


def budget(n):
    """CI: n examples, derandomized; long session: HDMD_FUZZ_EXAMPLES, random."""
    return settings(max_examples=LONG or n, derandomize=not LONG, deadline=None, database=None,
                    print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.function_scoped_fixture])


# ---------------------------------------------------------------- values ---
NAN_INF = ["nan", "NaN", "NAN", "-nan", "+nan", "nan(0x7ff)", "inf", "-inf", "+inf", "Inf", "INF",
           "infinity", "-Infinity", "INFINITY", "1e309", "-1e309", "1e99999", "0x1p1024"]
HUGE = ["1.7976931348623157e308", "-1.7976931348623157e308", "1e308", "8.98846567431158e307", "1e300",
        "1e200", "1e155", "1e150", "1e100", "1e30"]
TINY = ["1e-300", "-1e-300", "4.9e-324", "5e-324", "2.2250738585072014e-308", "1e-320", "0x1p-1074",
        "1e-200", "1e-150", "1e-100", "1e-30", "0", "-0", "0.0", "-0.0", "0e10"]
INTS = ["9223372036854775807", "9223372036854775808", "-9223372036854775808", "-9223372036854775809",
        "18446744073709551615", "18446744073709551616", "99999999999999999999999", "2147483648",
        "4294967296", "-1", "-2", "1", "2", "3", "1000000000000"]
JUNK = ["", " ", "abc", "1,5", "1e", "e5", "+", "-", "--", ".", "1..2", "0x", "0x10", "1_000", "1e+",
        "\t", "1 2", "\"", "\"3\"", "'3'", "\u0661", "\u00a0" "1", "1\x00", "=", "#", "[fixed]", "3#"]
HOSTILE = NAN_INF + HUGE + TINY + INTS + JUNK

finite = st.floats(allow_nan=False, allow_infinity=False)
number_token = st.one_of(
    st.sampled_from(HOSTILE),
    finite.map(lambda v: f"{v:.17g}"),
    st.integers(min_value=-2 ** 70, max_value=2 ** 70).map(str),
    st.floats(min_value=-10, max_value=10).map(lambda v: f"{v:.17g}"),
)
# text the engine must survive anywhere (control characters, odd Unicode, no NUL
# because argv cannot carry it)
garbage = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=40)


# ------------------------------------------------------------- the check ---
def _strict_json(path):
    def bad(c):
        raise ValueError(f"{path.name}: non-JSON constant {c}")
    return json.loads(path.read_text(), parse_constant=bad)


def check_outcome(proc, outdir, outputs, fields=(), allow1=()):
    """Assert the contract for one engine call; outputs: the files (names in
    outdir) asked for; fields: words of which a rejection must name one."""
    err = proc.stderr or ""
    rc = proc.returncode
    left = sorted(p.name for p in pathlib.Path(outdir).iterdir())
    assert rc >= 0, f"killed by signal {-rc}:\n{err[-3000:]}"
    assert "runtime error" not in err and "Sanitizer" not in err, err[-3000:]
    assert not [n for n in left if n.endswith(".tmp")], f"exit {rc}: .tmp files left: {left}\n{err}"
    if rc == 1 and any(a in err for a in allow1):
        event(f"exit 1 ({[a for a in allow1 if a in err][0]})")
        assert err.strip(), "exit 1 without a message"
        assert not left, f"exit 1 left files: {left}"
        return "allowed-1"
    assert rc in (0, 2), f"exit {rc} (0 or 2 expected):\n{err[-3000:]}"
    event(f"exit {rc}")
    if rc == 2:
        lines = err.strip().splitlines()
        assert lines, "exit 2 without a message"
        assert len(lines) <= 3 and "Traceback" not in err, err
        assert not left, f"exit 2 left files: {left}\n{err}"
        if fields:
            assert any(f in err for f in fields), f"message names none of {fields}: {err!r}"
        return "rejected"
    missing = [o for o in outputs if o not in left]
    assert not missing, f"exit 0 but {missing} missing (have {left})\n{err}"
    return "ok"


def check_run_result(outdir, summary="s.json", dump="d.xyz", log="e.csv", drift=True):
    outdir = pathlib.Path(outdir)
    s = _strict_json(outdir / summary)
    for k in ("kinetic_energy_initial", "kinetic_energy_final", "max_overlap", "sim_time"):
        assert isinstance(s[k], (int, float)) and math.isfinite(s[k]), (k, s[k])
    for k in ("momentum_initial", "momentum_final"):
        assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in s[k]), (k, s[k])
    assert s["kinetic_energy_initial"] > 0
    if drift:
        assert abs(s["energy_drift_rel"]) < 1e-6, s["energy_drift_rel"]
    d = formats.read_xyz(outdir / dump)
    assert d["n"] == s["n"] == len(d["id"])
    for k in ("x", "y", "vx", "vy", "radius", "mass"):
        assert np.all(np.isfinite(d[k])), k
    rows = (outdir / log).read_text().splitlines()
    assert rows[0] == "time,i,j" and len(rows) - 1 == s["collisions"]
    return s


def call(exe, args, outdir):
    try:
        # argv cannot carry NUL (files can): cut an argument there
        return subprocess.run([exe, *(str(a).split("\x00")[0] for a in args)], capture_output=True, text=True, errors="replace",
                              timeout=TIMEOUT, cwd=outdir.parent, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hang: hdmd {' '.join(map(str, args))} still running after {TIMEOUT} s")


# ------------------------------------------------------------ state files ---
ROW_FIELDS = ["id", "x", "y", "z", "vx", "vy", "vz", "radius", "mass"]
HEADER_TMPL = ('Lattice="{lx} 0 0 0 {ly} 0 0 0 1" '
               'Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time={time}')


@st.composite
def base_state(draw):
    """A small valid state (2..6 disks on a grid, well apart, moving), with its
    lengths, speeds and masses scaled by factors that may be extreme."""
    n = draw(st.integers(2, 6))
    lscale = draw(st.sampled_from([1.0, 1.0, 1.0, 1e-3, 1e-30, 1e30, 1e-150, 1e150, 1e-300, 1e300]))
    vscale = draw(st.sampled_from([1.0, 1.0, 1.0, 1e-8, 1e8, 1e-150, 1e150, 1e-300, 1e300]))
    mscale = draw(st.sampled_from([1.0, 1.0, 1.0, 1e-10, 1e10, 1e-300, 1e300]))
    L = 12.0
    rows = []
    for k in range(n):
        cx, cy = 2.0 + 4.0 * (k % 3), 2.0 + 4.0 * (k // 3)
        r = draw(st.floats(0.2, 0.9))
        vx, vy = draw(st.floats(-1, 1)), draw(st.floats(-1, 1))
        m = draw(st.floats(0.1, 10))
        rows.append([str(10 + 3 * k), repr(cx * lscale), repr(cy * lscale), "0", repr(vx * vscale),
                     repr(vy * vscale), "0", repr(r * lscale), repr(m * mscale)])
    return {"n": n, "lx": repr(L * lscale), "ly": repr(L * lscale), "time": "0", "rows": rows,
            "props": None}


def render(s):
    header = HEADER_TMPL.format(lx=s["lx"], ly=s["ly"], time=s["time"])
    if s["props"] is not None:
        header = header.replace("Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1",
                                f"Properties={s['props']}")
    header += s.get("extra", "")
    lines = [str(s["count"]) if "count" in s else str(s["n"]), header]
    lines += [" ".join(r) for r in s["rows"]]
    return "\n".join(lines) + "\n"


PROPS = ["id:I:1:pos:R:2:velo:R:2:radius:R:1:mass:R:1", "id:I:1:pos:R:3:velo:R:3:radius:R:1",
         "id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:mass:R:1", "id:I:1:pos:R:4:velo:R:3:radius:R:1:mass:R:1",
         "id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R", "id:I:-1:pos:R:3:velo:R:3:radius:R:1:mass:R:1",
         "id:I:99999999999:pos:R:3:velo:R:3:radius:R:1:mass:R:1", ":::", "", "pos:R:3:id:I:1:velo:R:3:radius:R:1:mass:R:1",
         "id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:charge:R:1"]


@st.composite
def hostile_state(draw):
    """Returns (file text, words of which a rejection must name one)."""
    s = draw(base_state())
    # what the base state itself may be refused for (its scales are extreme)
    fields = {"velo", "box", "mass", "radius", "disk id", "overlap", "Time"}
    for _ in range(draw(st.integers(0, 3))):
        what = draw(st.sampled_from(["cell", "cell", "cell", "count", "lattice", "time", "props", "drop",
                                     "dup", "extra", "garbage_row", "cut", "header_kv"]))
        n = len(s["rows"])
        if what == "cell" and n:
            i = draw(st.integers(0, n - 1))
            if not s["rows"][i]:
                continue
            c = draw(st.integers(0, len(s["rows"][i]) - 1))
            s["rows"][i][c] = draw(number_token)
            fields |= {f"line {i + 3}", ROW_FIELDS[min(c, 8)], "id:"}
        elif what == "count":
            s["count"] = draw(st.one_of(st.sampled_from(INTS + JUNK + NAN_INF + ["1e3", " 4", "4 ", "0x4", "+4"]),
                                        st.integers(0, 10 ** 12).map(str)))
            fields |= {"line 1", "line ", "more lines", "disks", "out of memory"}
        elif what == "lattice":
            vals = draw(st.lists(number_token, min_size=1, max_size=10))
            if draw(st.booleans()) and len(vals) >= 2:
                s["lx"], s["ly"] = vals[0], vals[1]
                fields |= {"Lattice", "box", "Lx", "Ly", "radius", "overlap", "disk id"}
            else:
                s["lx"] = " ".join(vals)
                fields |= {"Lattice", "box", "Lx"}
        elif what == "time":
            s["time"] = draw(number_token)
            fields |= {"Time"}
        elif what == "props":
            s["props"] = draw(st.sampled_from(PROPS))
            fields |= {"Properties", "line ", "columns"}
        elif what == "drop" and n:
            del s["rows"][draw(st.integers(0, n - 1))]
            fields |= {"line ", "ends after", "disks"}
        elif what == "dup" and n:
            s["rows"].append(list(s["rows"][draw(st.integers(0, n - 1))]))
            fields |= {"more lines", "line "}
        elif what == "extra":
            k = draw(st.sampled_from(["seed", "population", "kT", "temperature_K", "unit_length_m", "pbc",
                                      "foo", "Time", "Lattice"]))
            s["extra"] = s.get("extra", "") + f" {k}={draw(number_token).replace(' ', '')}"
            fields |= {k, "header"}
        elif what == "garbage_row" and n:
            s["rows"][draw(st.integers(0, n - 1))] = [draw(garbage).replace("\n", " ").replace("\r", " ")]
            fields |= {"line ", "column"}
        elif what == "cut" and n:
            i = draw(st.integers(0, n - 1))
            s["rows"][i] = s["rows"][i][:draw(st.integers(0, 8))]
            fields |= {"line ", "column"}
        elif what == "header_kv":
            s["extra"] = s.get("extra", "") + " " + draw(garbage).replace("\n", " ").replace("\r", " ")
            fields |= {"header", "line 2", "Lattice", "Properties", "Time"}
    return render(s), sorted(fields)


METHODS = [["--method", "allpairs"], ["--method", "standard"], ["--method", "generalized"],
           ["--method", "generalized", "--scale", "3"]]


def run_state(exe, text, fields, method, collisions=40):
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        (d / "in.xyz").write_text(text, errors="surrogateescape")
        out = d / "out"
        out.mkdir()
        args = ["run", "--state", d / "in.xyz", *method, "--collisions", collisions,
                "--summary", out / "s.json", "--dump", out / "d.xyz", "--event-log", out / "e.csv",
                "--max-wall", "0.3", "--quiet"]
        proc = call(exe, args, out)
        what = check_outcome(proc, out, ["s.json", "d.xyz", "e.csv"], fields)
        if what == "ok":
            check_run_result(out)
        return what, proc


@budget(120)
@given(case=hostile_state(), method=st.sampled_from(METHODS))
def test_fuzz_state_files(hdmd, case, method):
    text, fields = case
    run_state(hdmd, text, fields, method)


@budget(40)
@given(blob=st.one_of(st.binary(max_size=300),
                      st.lists(garbage, max_size=6).map("\n".join).map(str.encode)))
def test_fuzz_state_files_unstructured(hdmd, blob):
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        (d / "in.xyz").write_bytes(blob)
        out = d / "out"
        out.mkdir()
        proc = call(hdmd, ["run", "--state", d / "in.xyz", "--method", "generalized", "--collisions", 10,
                           "--summary", out / "s.json", "--max-wall", "0.3"], out)
        check_outcome(proc, out, ["s.json"], ["line ", "header", "disks"])


# ---------------------------------------------------- run's command line ---
GOOD_STATE = ("6\n" + HEADER_TMPL.format(lx="12", ly="12", time="0") + "\n" + "".join(
    f"{k} {2 + 4 * (k % 3)} {2 + 4 * (k // 3)} 0 {0.3 - 0.1 * k} {0.2 * (k % 2) - 0.1} 0 0.8 1\n"
    for k in range(6)))

RUN_FLAGS = {
    "--method": ["allpairs", "standard", "generalized"],
    "--collisions": ["0", "50", "100000000000"],
    "--warmup": ["0", "10"],
    "--scale": ["0.5", "1", "3", "6", "1e-3", "1e3"],
    "--cell-factor": ["1", "1.5", "4", "1e6"],
    "--multiplicity": ["dedup", "recheck"],
    "--root": ["stable", "textbook"],
    "--crossing-scan": ["full", "forward"],
    "--reset-every": ["0", "1", "7"],
    "--hosts": ["dense", "sparse"],
    "--queue": ["calendar", "heap4"],
    "--observe": ["pressure", "none", "velocity,gr,overlap,frames,events", "gr", "frames", "pressure,,gr",
                  ",", "velocity,velocity"],
    "--observe-every": ["1", "7", "1000"],
    "--frames-format": ["xyz", "gsd"],
    "--gr-rmax": ["0.5", "2", "5.9", "6", "1e9"],
    "--gr-bins": ["1", "10", "200", "100000"],
    "--velocity-bins": ["1", "60", "1000"],
    "--progress": ["0", "0.05"],
    "--max-wall": ["0", "0.2"],
    "--grow": ["0.01", "1", "1e-300", "1e300", "-1", "nan"],  # growth (issue 13)
    "--until-pressure": ["5", "1e9", "0"],
}


def _bounded_warmup(v):
    """--max-wall bounds the measurement only (docs/INTERFACE.md), so a legal warm-up of
    millions of collisions is a long run, not a hang (make fuzz, session 14: --warmup
    8068029 of the 6 disks took 30 s, the harness's limit): larger counts become 1e5."""
    try:
        return "100000" if int(v) > 100000 else v
    except ValueError:
        return v


@st.composite
def run_command_line(draw):
    args, fields = [], set()
    flags = draw(st.lists(st.sampled_from(sorted(RUN_FLAGS) + ["--bogus", "-x", "--state", "--help", ""]),
                          max_size=7))
    for f in flags:
        if f in RUN_FLAGS:
            v = draw(st.one_of(st.sampled_from(RUN_FLAGS[f]), st.sampled_from(RUN_FLAGS[f]),
                               number_token, garbage))
            if f == "--warmup":
                v = _bounded_warmup(v)
            args += [f, v]
            fields.add(f)
        elif f == "--state":
            args += [f, draw(st.sampled_from(["missing.xyz", ".", "/dev/null", "", "in.xyz"]))]
            fields |= {"--state", "line", "cannot open", "missing", "empty"}
        else:
            args.append(f)
            fields |= {"unknown option", "unexpected argument", "needs a value", "usage"}
    if draw(st.booleans()) and args:
        args = args[:-1]                       # a flag left without its value
        fields |= {"needs a value"}
    return args, sorted(fields | {"required", "--observe", "unexpected argument"})


@budget(120)
@given(case=run_command_line())
def test_fuzz_run_command_line(hdmd, case):
    extra, fields = case
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        (d / "in.xyz").write_text(GOOD_STATE)
        out = d / "out"
        out.mkdir()
        # defaults first (a later flag overrides them); the wall limit last, so
        # that a legal huge --collisions still ends
        args = ["run", "--state", d / "in.xyz", "--method", "generalized", "--collisions", 30,
                "--summary", out / "s.json", "--dump", out / "d.xyz", "--event-log", out / "e.csv",
                "--observe-out", out / "o", "--quiet", *extra, "--max-wall", "0.3"]
        proc = call(hdmd, args, out)
        if "--help" in extra and proc.returncode == 0:
            assert "usage" in proc.stdout and not list(out.iterdir())
            return
        what = check_outcome(proc, out, ["s.json", "d.xyz", "e.csv"], fields)
        if what == "ok":
            # a growing run's energy is restored at its steps and its end, not kept between
            # them: after a warm-up the measurement starts mid-interval, heated, and
            # energy_drift_rel is that heat (docs/INTERFACE.md: with --warmup 0 it checks the
            # restore); make fuzz, session 14: --grow 0.01 --warmup 10, 0.035
            warm = [extra[k + 1] for k in range(len(extra) - 1) if extra[k] == "--warmup"]
            check_run_result(out, drift="--grow" not in extra or warm[-1:] in ([], ["0"]))


# ------------------------------------------------------- population files ---
POP_COUNT = st.one_of(*[st.integers(1, 40).map(str)] * 6,
                      st.sampled_from(INTS + JUNK + NAN_INF + ["1e3", "2.5", "100000001"]))


@st.composite
def population_file(draw):
    fields = set()

    def val(good):
        # mostly good values, so that the rest of the file gets its chance
        return draw(st.one_of(*[st.sampled_from(good)] * 8, number_token))

    lines = []
    box = val(["60", "60 40", "100", "1e3 1e3", "1e300", "1e-300", "20 1e-300"])
    if draw(st.integers(0, 9)):
        lines.append(f"box = {box}")
    for k, good in (("name", ["fz", "a+b", "x y", "\u00e9", "a" * 300]), ("temperature_K", ["300", "1"]),
                    ("density_kg_m3", ["1000", "1e-300"]), ("unit_length_m", ["1e-8", "1e300", "1e-300"])):
        if draw(st.integers(0, 5)) == 0:
            lines.append(f"{k} = {val(good) if k != 'name' else draw(st.sampled_from(good + [draw(garbage)]))}")
    for _ in range(draw(st.integers(1, 3))):
        sec = draw(st.sampled_from(["fixed"] * 3 + ["linear"] * 2 + ["lognormal"] * 2 + ["bogus", "fixed]", ""]))
        lines.append(f"[{sec}]")
        lines.append(f"count = {draw(POP_COUNT)}")
        if sec == "fixed":
            lines.append(f"diameter = {val(['1', '0.5', '3', '1e-300', '1e300', '29.9', '30'])}")
        elif sec == "linear":
            lines.append(f"dmin = {val(['0.5', '1', '2'])}")
            lines.append(f"dmax = {val(['1', '2', '5'])}")
        elif sec == "lognormal":
            lines.append(f"median = {val(['1', '0.5'])}")
            lines.append(f"sigma_g = {val(['1', '1.45', '1e300', '0.5'])}")
            if draw(st.booleans()):
                lines.append(f"dmin = {val(['0.2', '1'])}")
                lines.append(f"dmax = {val(['3', '1'])}")
            if draw(st.booleans()):
                lines.append(f"sampling = {draw(st.sampled_from(['random', 'stratified', 'x', '']))}")
    if draw(st.integers(0, 5)) == 0:
        lines.insert(draw(st.integers(0, len(lines))), draw(garbage).replace("\n", " "))
    if draw(st.integers(0, 5)) == 0 and lines:
        lines.append(lines[draw(st.integers(0, len(lines) - 1))])   # a repeated key
    fields |= {"line ", "box", "count", "diameter", "dmin", "dmax", "median", "sigma_g", "sampling",
               "section", "disks", "area fraction", "temperature_K", "density_kg_m3", "unit_length_m",
               "name", "key", "velocities", "mass", "radius", "NUL", "population file"}
    return "\n".join(lines) + "\n", sorted(fields)


@budget(100)
@given(case=population_file(),
       seed=st.sampled_from(["1", "0", "18446744073709551615"]),   # bad seeds: the command-line test
       placement=st.sampled_from([[], ["--placement", "insert"], ["--placement", "compress"]]))
def test_fuzz_population_files(hdmd, case, seed, placement):
    text, fields = case
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        (d / "pop.txt").write_text(text, errors="surrogateescape")
        out = d / "out"
        out.mkdir()
        args = ["generate", "--population", d / "pop.txt", "--seed", seed, "--out", out / "s.xyz",
                "--report", out / "r.json", "--quiet", "--max-insertion-attempts", 2000,
                "--max-compression-collisions", 200000, *placement]
        proc = call(hdmd, args, out)
        if os.environ.get("HDMD_FUZZ_VERBOSE"):
            print(proc.returncode, proc.stderr.strip()[:200])
        what = check_outcome(proc, out, ["s.xyz", "r.json"], fields + ["--seed", "--placement"],
                             allow1=("could not reach", "could not place", "cannot place"))
        if what == "ok":
            _strict_json(out / "r.json")
            s = formats.read_xyz(out / "s.xyz")
            for k in ("x", "y", "vx", "vy", "radius", "mass"):
                assert np.all(np.isfinite(s[k])), k
            assert np.all(s["radius"] > 0) and np.all(s["mass"] > 0)
            # what generate writes, run accepts
            res = out / "run"
            res.mkdir()
            proc = call(hdmd, ["run", "--state", out / "s.xyz", "--method", "generalized", "--collisions", 20,
                               "--summary", res / "s.json", "--dump", res / "d.xyz", "--event-log", res / "e.csv",
                               "--max-wall", "0.3", "--quiet"], res)
            if check_outcome(proc, res, ["s.json", "d.xyz", "e.csv"]) == "ok":
                check_run_result(res)


# ------------------------------------------------- generate / geometry CLI ---
@budget(40)
@given(extra=st.lists(st.one_of(st.sampled_from(["--population", "--seed", "--out", "--placement",
                                                 "--max-insertion-attempts", "--max-compression-collisions",
                                                 "--progress", "--report", "--verify-growth", "--quiet",
                                                 "--bogus", "mono", "lognormal"]),
                                number_token, garbage), max_size=6))
def test_fuzz_generate_command_line(hdmd, extra):
    pop = "count = 30\n"
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        (d / "p.txt").write_text("box = 40\n[fixed]\n" + pop + "diameter = 1\n")
        out = d / "out"
        out.mkdir()
        # a small population by default; a built-in one named by the fuzzer is
        # 10^4 disks, fine; --out always inside out/
        extra = [e if not e.startswith("/") else "x" for e in extra]
        args = ["generate", "--population", d / "p.txt", "--seed", "3", *extra, "--out", out / "s.xyz"]
        proc = call(hdmd, args, out)
        if proc.returncode == 0 and not list(out.iterdir()):
            assert proc.stdout, "exit 0, no state and nothing printed"
            return
        check_outcome(proc, out, ["s.xyz"], ["--", "line ", "box", "count", "population", "unknown", "seed"],
                      allow1=("could not reach", "could not place", "cannot place"))


@budget(60)
@given(args=st.lists(st.tuples(st.sampled_from(["--diameter", "--r0", "--cell", "--cell-y", "--hosts", "--bogus"]),
                               st.one_of(number_token, st.sampled_from(["1", "3", "0.5", "25", "dense", "sparse"]))),
                     max_size=4))
def test_fuzz_geometry_command_line(hdmd, args):
    """(Disks of more than ~2000 cells are legal but take seconds and hundreds
    of MB, growing as (D/h)^2 up to the geometry's limit of 20000 cells of
    radius: left out, not a bug of input handling.)"""
    flat = [x for a in args for x in a]
    last = {f: v for f, v in args}

    def num(f, default):
        try:
            return float(last.get(f, default))
        except ValueError:
            return math.nan
    for cell in ("--cell", "--cell-y"):
        with np.errstate(all="ignore"):
            ratio = np.float64(num("--diameter", "nan")) / np.float64(num(cell, last.get("--cell", 1)))
        assume(not (ratio > 2000 and ratio <= 4e4))
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        out = pathlib.Path(d) / "out"
        out.mkdir()
        proc = call(hdmd, ["geometry", *flat, "--out", out / "g.json"], out)
        if check_outcome(proc, out, ["g.json"], ["--", "diameter", "cell", "r0", "unknown"]) == "ok":
            _strict_json(out / "g.json")


# ------------------------------------------------------------ checkpoints ---
# A checkpoint's checksum catches accidental damage; this fuzzes what it cannot
# see (a wrong writer, a hand edit): sections changed and the checksum made right
# again, so that the resume's own checks are what stands between the bytes and
# the event loop.  The contract is the one above (exit 0 with valid output, or
# exit 2 naming the checkpoint and writing nothing; never exit 1: a state the
# restore lets through must run), and the checkpoint itself left as it was on
# exit 2.
CK_SCENES = {
    # name: (state, run arguments); 1200 of 3300 collisions, a coagulation's 310 of 340
    "allpairs": ("mono", ["--method", "allpairs"]),
    "standard": ("mono", ["--method", "standard"]),
    "generalized-huge": ("huge", ["--method", "generalized", "--scale", "1"]),
    "generalized-heap4": ("mono", ["--method", "generalized", "--queue", "heap4", "--multiplicity", "recheck"]),
    "hgrid-huge": ("huge", ["--method", "hgrid"]),
    "grow": ("mono", ["--method", "generalized", "--grow", "0.02"]),
    "grow-standard": ("mono", ["--method", "standard", "--grow", "0.02"]),
    "coagulate": ("mono", ["--method", "generalized", "--coagulate"]),
}
CK_RUNTIME = ()  # no exit 1 at all: 10^4 examples of session 15 had none (a refusal is exit 2)


class _Seeds(dict):
    def __repr__(self):  # Hypothesis prints the fixtures of a failing example
        return f"<seed checkpoints {sorted(self)}>"


@pytest.fixture(scope="module")
def seed_checkpoints(hdmd, tmp_path_factory):
    """name -> bytes of a checkpoint in the measurement (no event log, no
    observable files: a resume continues those files in place)."""
    from hdmdpy import states
    d = tmp_path_factory.mktemp("ck_seeds")
    st_files = {"mono": states.write(d / "mono.xyz", states.mono(60, 0.4, seed=5)),
                "huge": states.write(d / "huge.xyz", states.huge(seed=8, L=30.0, big=12.0, small=0.49, eta=0.25))}
    out = _Seeds()
    for name, (state, args) in CK_SCENES.items():
        ck = d / f"{name}.ck"
        coag = "--coagulate" in args
        p = subprocess.run([hdmd, "run", "--state", st_files[state], *args, "--warmup", "300", "--collisions",
                            str(40 if coag else 3000), "--checkpoint", ck, "--stop-after", str(310 if coag else 1200),
                            "--quiet"],
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 3, (name, p.stderr)
        out[name] = ck.read_bytes()
    return out


HOSTILE_WORDS = [v.to_bytes(4, "little", signed=True) for v in (-1, -2, 0, 1, 2, 59, 60, 61, 2 ** 31 - 1, -2 ** 31)] + \
    [v.to_bytes(8, "little", signed=True) for v in (-1, 0, 1, 60, 2 ** 62, -2 ** 63)] + \
    [np.float64(v).tobytes() for v in (np.nan, np.inf, -np.inf, 0.0, -0.0, 1e308, -1e308, 5e-324, 1e-300, 1e300,
                                        0.5, 30.0, 29.999999)]


@st.composite
def checkpoint_damage(draw):
    """(scene, [(section index or name, operation, offset fraction, value)], header kept?)"""
    scene = draw(st.sampled_from(sorted(CK_SCENES)))
    ops = draw(st.lists(st.tuples(
        st.sampled_from(["sim"] * 6 + ["run", "state", "observe", "any"]),
        st.sampled_from(["word"] * 6 + ["flip", "truncate", "extend", "drop", "dup", "rename", "swap"]),
        st.floats(0, 1, exclude_max=True),
        st.sampled_from(HOSTILE_WORDS),
        st.integers(0, 7)), min_size=1, max_size=3))
    return scene, ops, draw(st.integers(0, 9)) > 0


def _ck_damage(raw, ops, fix_header):
    head, secs = ckfile.split(raw)
    for where, op, frac, word, bit in ops:
        if not secs:
            break
        names = [n.decode(errors="replace") for n, _ in secs]
        k = names.index(where) if where in names else int(frac * len(secs))
        name, b = secs[k]
        at = int(frac * len(b))
        if op == "word" and b:
            align = 4 if bit % 2 else len(word)  # (the run section's doubles sit at 4 mod 8)
            at -= at % align
            b = b[:at] + word + b[at + len(word):]
        elif op == "flip" and b:
            b = b[:at] + bytes([b[at] ^ (1 << bit)]) + b[at + 1:]
        elif op == "truncate":
            b = b[:at]
        elif op == "extend":
            b = b + word
        elif op == "drop":
            del secs[k]
            continue
        elif op == "dup":
            secs.insert(k, [name, b])
        elif op == "rename":
            name = (b"sim", b"run", b"state", b"observe", b"bogus", b"")[bit % 6]
        elif op == "swap" and len(secs) > 1:
            j = (k + 1) % len(secs)
            secs[k], secs[j] = secs[j], secs[k]
            continue
        secs[k] = [name, b]
    return ckfile.join(head, secs, fix_header)


@budget(150)
@given(case=checkpoint_damage())
def test_fuzz_checkpoints(hdmd, seed_checkpoints, case):
    scene, ops, fix_header = case
    raw = _ck_damage(seed_checkpoints[scene], ops, fix_header)
    with tempfile.TemporaryDirectory(prefix="hdmd-fuzz-") as d:
        d = pathlib.Path(d)
        ck = d / "c.ck"
        ck.write_bytes(raw)
        out = d / "out"
        out.mkdir()
        args = ["run", "--resume", ck, "--summary", out / "s.json", "--dump", out / "d.xyz", "--checkpoint",
                out / "again.ck", "--max-wall", "0.3", "--quiet"]
        proc = call(hdmd, args, out)
        what = check_outcome(proc, out, ["s.json", "d.xyz"], ["--resume"], allow1=CK_RUNTIME)
        if what != "ok":
            assert ck.read_bytes() == raw, "a refused checkpoint was changed"
            return
        s = _strict_json(out / "s.json")
        for k in ("kinetic_energy_final", "max_overlap", "sim_time"):
            assert isinstance(s[k], (int, float)) and math.isfinite(s[k]), (k, s[k])
        dump = formats.read_xyz(out / "d.xyz")
        for k in ("x", "y", "vx", "vy", "radius", "mass"):
            assert np.all(np.isfinite(dump[k])), k


# ------------------------------------------------- regression tests -------
# Each failed before the fix named in its docstring.
def _run_text(hdmd, tmp_path, text, *flags):
    (tmp_path / "in.xyz").write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["run", "--state", tmp_path / "in.xyz", "--method", "generalized", "--collisions", 10,
                       "--summary", out / "s.json", "--dump", out / "d.xyz", *flags], out)
    return proc, sorted(p.name for p in out.iterdir())


def _two(vx, m=1.0, r=0.5, L=10.0, v2=None):
    v2 = -vx if v2 is None else v2
    return ("2\n" + HEADER_TMPL.format(lx=L, ly=L, time=0) + "\n"
            f"0 2 2 0 {vx!r} 0 0 {r!r} {m!r}\n1 7 2 0 {v2!r} 0 0 {r!r} {m!r}\n")


@pytest.mark.parametrize("text,words", [
    # kinetic energy overflows (was: exit 1 "endless loop ... without time advancing")
    (_two(1e200, m=1e200), ["velo", "1e+200"]),
    (_two(1e300), ["velo", "1e+300"]),
    (_two(1e5, m=1e300), ["kinetic energy", "1e+300"]),
    # radius below what the positions resolve (was: exit 1 "produced NaN velocities")
    (_two(1.0, r=5e-324), ["radius", "4.94066e-324"]),
    # box of 1e-300 (disks scaled with it)
    (_two(1.0, r=5e-302, L=1e-300), ["box", "1e-300"]),
    # everything at rest, or moving together (was: exit 1 "no further events")
    (_two(0.0), ["velo", "nothing can collide"]),
    (_two(0.5, v2=0.5), ["velo", "centre-of-mass"]),
    # speeds so small that collision times leave the double range (was: a hang)
    (_two(1e-300), ["velo", "collision times"]),
    # no disk, one disk (was: exit 1 "no further events", or never ending)
    ("0\n" + HEADER_TMPL.format(lx=10, ly=10, time=0) + "\n", ["number of disks 0"]),
    ("1\n" + HEADER_TMPL.format(lx=10, ly=10, time=0) + "\n0 2 2 0 1 0 0 0.5 1\n", ["number of disks 1"]),
    # a count past int64's half with two lines (was: exit 1 with the message "hdmd run: " -- empty)
    ("9223372036854775807\n" + HEADER_TMPL.format(lx=10, ly=10, time=0) + "\n0 2 2 0 1 0 0 0.5 1\n"
     "1 7 2 0 -1 0 0 0.5 1\n", ["line 1", "9223372036854775807", "room for at most"]),
    ("4000000000\n" + HEADER_TMPL.format(lx=10, ly=10, time=0) + "\n0 2 2 0 1 0 0 0.5 1\n",
     ["line 1", "4000000000"]),
    ("2\n" + HEADER_TMPL.format(lx=10, ly=10, time=1e300) + "\n0 2 2 0 1 0 0 0.5 1\n1 7 2 0 -1 0 0 0.5 1\n",
     ["Time", "1e+300"]),
    # found by `make fuzz` (2026-12-24): masses 1e-300 in a box of 1.2e-29 passed the checks and
    # the first collision's impulse underflowed to NaN velocities (exit 1)
    ('2\nLattice="1.2e-29 0 0 0 1.2e-29 0 0 0 1" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=0\n'
     "10 2e-30 2e-30 0 0.0 0.0 0 5e-31 1e-300\n13 6e-30 2e-30 0 1.0 0.0 0 5e-31 1e-300\n",
     ["mass = 1e-300 (disk id 10)", "radius = 5e-31", "impulse would underflow"]),
    # the other end: masses 1e300 with a contact distance of 2e5 ((m_i + m_j) |dr|^2 overflows)
    ("2\n" + HEADER_TMPL.format(lx=1e6, ly=1e6, time=0) + "\n0 2e5 2e5 0 0 0 0 1e5 1e300\n"
     "1 6e5 2e5 0 0 0 0 1e5 1e300\n", ["mass = 1e+300", "radius = 100000", "impulse would overflow"]),
    # found by `make fuzz` (session 14): a quoted value closed too early left a bare word, and the
    # message named only that word ("key '0' has no '=value'"), not the key it belonged to
    ('2\nLattice="" 0 0 0 12.0 0 0 0 1" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=0\n'
     "10 2.0 2.0 0 0.0 0.0 0 0.5 1.0\n13 6.0 2.0 0 0.0 0.0 0 0.5 1.0\n",
     ["header", "'0' after Lattice=\"\"", "double quotes"]),
    # make fuzz (session 14): masses 5e-301 and 1e-300 at speeds 1e-9: a kinetic energy of 1e-318
    # (subnormal) drifted by 3e-6
    ('2\nLattice="12.0 0 0 0 12.0 0 0 0 1" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=0\n'
     "10 2.0 2.0 0 2.5e-09 0.0 0 0.5 5e-301\n13 6.0 2.0 0 0.0 6.25e-10 0 0.5 1e-300\n",
     ["velo, mass", "below the smallest normal number"]),
    # (session 14) two disks of one id: the message said "id: 13", not which field
    ("2\n" + HEADER_TMPL.format(lx=12, ly=12, time=0) + "\n13 6 2 0 0 0 0 0.5 1\n13 6 2 0 0 0 0 0.5 1\n",
     ["disk id 13 appears more than once"]),
    # (session 14) control characters echoed into the message split it into four lines
    ("\x0b\x0b\x1c", ["number of disks '\\x0b\\x0b\\x1c'"]),
], ids=["ke-overflow", "speed-1e300", "ke-overflow-mass", "radius-subnormal", "box-1e-300", "at-rest",
        "moving-together", "speed-1e-300", "no-disk", "one-disk", "count-int64", "count-4e9", "time-1e300",
        "mass-1e-300-box-1e-29", "mass-1e300-radius-1e5", "header-quote-closed-early", "ke-subnormal", "id-twice",
        "control-characters"])
def test_hostile_state_regressions(hdmd, tmp_path, text, words):
    proc, left = _run_text(hdmd, tmp_path, text)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert not left, left
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    for w in words:
        assert w in proc.stderr, (w, proc.stderr)


@pytest.mark.parametrize("text,args,words", [
    (GOOD_STATE, ["--method", "generalized", "--scale", "1.7976931348623157e308"],
     ["--scale = 1.79769e+308", "more than 1e9"]),
    ("2\n" + HEADER_TMPL.format(lx=100, ly=100, time=0) + "\n0 2 2 0 1 0 0 1e-9 1\n1 6 2 0 -1 0 0 1e-9 1\n",
     ["--method", "standard"], ["--cell-factor = 1 with the largest diameter 2e-09", "more than 1e9"]),
], ids=["scale-huge", "standard-tiny-disks"])
def test_too_many_cells_names_the_flag(hdmd, tmp_path, text, args, words):
    """Found by make fuzz (session 14): the message said "scale = ..." (not the flag),
    and blamed the scale for the standard method's cells too."""
    (tmp_path / "in.xyz").write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["run", "--state", tmp_path / "in.xyz", "--collisions", 5, "--summary", out / "s.json", *args],
                out)
    assert proc.returncode == 2 and not list(out.iterdir()), (proc.returncode, proc.stderr)
    for w in words:
        assert w in proc.stderr, (w, proc.stderr)


def test_a_count_past_int64_is_named(hdmd, tmp_path):
    """Found by make fuzz (session 14): --max-compression-collisions 2^63 exited 2 with
    no message (its range check after the parse printed nothing)."""
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["generate", "--population", "mono", "--seed", 1, "--out", out / "s.xyz",
                       "--max-compression-collisions", "9223372036854775808"], out)
    assert proc.returncode == 2 and not list(out.iterdir()), (proc.returncode, proc.stderr)
    assert "--max-compression-collisions = '9223372036854775808' must be an integer in 1 .. 2^63-1" in proc.stderr


@pytest.mark.parametrize("cmd,args,flag", [
    ("generate", ["--population", "mono", "--seed", "1", "--out", "s.xyz"], "--report"),
    ("generate", ["--population", "mono", "--seed", "1"], "--out"),
    ("run", ["--state", "in.xyz", "--method", "allpairs", "--collisions", "3"], "--summary"),
    ("run", ["--state", "in.xyz", "--method", "allpairs", "--collisions", "3"], "--dump"),
    ("run", ["--state", "in.xyz", "--method", "allpairs", "--collisions", "3"], "--event-log"),
    ("run", ["--state", "in.xyz", "--method", "allpairs", "--collisions", "3"], "--checkpoint"),
    ("run", ["--method", "allpairs", "--collisions", "3"], "--state"),
    ("geometry", ["--diameter", "3"], "--out"),
])
def test_an_empty_file_name_is_refused_up_front(hdmd, tmp_path, cmd, args, flag):
    """Found by make fuzz (session 14): generate --report '' wrote the state, then
    failed to rename the report into place (exit 1, the state left behind)."""
    (tmp_path / "in.xyz").write_text(GOOD_STATE)
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, [cmd, *args, flag, ""], out)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert f"{flag} needs a file name" in proc.stderr, proc.stderr
    assert not list(out.iterdir()) and not (tmp_path / "s.xyz").exists()


@pytest.mark.parametrize("cmd,args", [
    ("run", ["--state", "in.xyz", "--method", "generalized", "--collisions", "5", "--cell-factor"]),
    ("generate", ["--population", "mono", "--out", "s.xyz", "--seed"]),
    ("geometry", ["--diameter"]),
])
def test_control_characters_in_a_value_stay_on_one_line(hdmd, tmp_path, cmd, args):
    """Found by make fuzz (session 14): --cell-factor $'\\x1e\\r\\x85' printed its value raw,
    and the message took four lines (a carriage return overwrites it on a terminal).
    Every command writes stderr through one sink (cli/args.c hdmd_cli_err) that shows
    C0 and C1 controls as escapes."""
    (tmp_path / "in.xyz").write_text(GOOD_STATE)
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, [cmd, *args, "1\x1e\r\x85\u2028x"], out)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert len(proc.stderr.strip().splitlines()) == 1, repr(proc.stderr)
    assert "1\\x1e\\x0d\\u0085\\u2028x" in proc.stderr, repr(proc.stderr)


@pytest.mark.parametrize("text,words", [
    # box = 1e300: was exit 1 (the state validation's message, after placement)
    ("box = 1e300\n[fixed]\ncount = 2\ndiameter = 1\n", ["box", "1e+300"]),
    # found by `make fuzz` (session 14): a diameter of 1e-300 gave masses D^3 = 0 (exit 1, "no kinetic
    # energy left"); 1.2e-38 gave speeds of 1e57, refused naming a disk of the state never written
    ("box = 60\n[fixed]\ncount = 2\ndiameter = 1e-300\n", ["p.txt:2: [fixed] diameter 1e-300", "box side"]),
    ("box = 60\n[fixed]\ncount = 2\ndiameter = 1.1754943508222875e-38\n", ["[fixed] diameter 1.17549", "box side"]),
    ("box = 1e-40\n[fixed]\ncount = 2\ndiameter = 1e-45\n", ["diameter 1e-45", "temperature_K = 300"]),
    ("box = 60\ntemperature_K = 1e300\n[fixed]\ncount = 2\ndiameter = 1\n", ["temperature_K = 1e+300",
                                                                             "diameter 1"]),
], ids=["box-1e300", "diameter-1e-300", "diameter-1e-38", "diameter-1e-45-box-1e-40", "temperature-1e300"])
def test_population_outside_the_engine_range_is_bad_input(hdmd, tmp_path, text, words):
    (tmp_path / "p.txt").write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["generate", "--population", tmp_path / "p.txt", "--seed", 1, "--out", out / "s.xyz",
                       "--quiet"], out)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    for w in words:
        assert w in proc.stderr, (w, proc.stderr)
    assert not list(out.iterdir())


@pytest.mark.parametrize("box", [47383, 63246])
def test_compress_of_two_disks_in_a_huge_box(hdmd, tmp_path, box):
    """Found by make fuzz (session 14): the compression's cells followed the disk size
    alone, so two disks of D = 1 in a box of 47,383 had 5.6e8 cells, rebuilt at every
    growth step (44 s), and in a box of 63,246 more than the engine's 1e9 (exit 1).
    Now at most 64 n + 4096 cells (compress.c cell_side)."""
    (tmp_path / "p.txt").write_text(f"box = {box}\n[fixed]\ncount = 2\ndiameter = 1\n")
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["generate", "--population", tmp_path / "p.txt", "--seed", 1, "--out", out / "s.xyz",
                       "--report", out / "r.json", "--placement", "compress", "--quiet"], out)
    assert proc.returncode == 0, proc.stderr
    rep = json.loads((out / "r.json").read_text())
    cells = (box * rep["compression"]["scale"]) ** 2
    assert cells <= 64 * 2 + 4096, cells
    assert rep["compression"]["area_fraction_reached"] == pytest.approx(rep["compression"]["area_fraction_target"])


def test_compress_of_a_dilute_population(engine_build, tmp_path):
    """Found by the fuzzer: 24 disks of diameter 1 in a 60 x 60 box, --placement compress, seed 1:
    exit 1 "disk 10: new radius ... would overlap disk 0 by 0" (ASan: heap-buffer-overflow,
    sim.c resize_one read the radius of disk -1 when the grown disk had no neighbour; fixed).  The normal build fails or not depending on what lies before the array,
    so this runs the sanitizer build, which always catches it."""
    hdmd = engine_build("hdmd-sanitize")
    (tmp_path / "p.txt").write_text("box = 60\n[fixed]\ncount = 24\ndiameter = 1\n")
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["generate", "--population", tmp_path / "p.txt", "--seed", 1, "--out", out / "s.xyz",
                       "--report", out / "r.json", "--quiet", "--max-insertion-attempts", 2000,
                       "--max-compression-collisions", 200000, "--placement", "compress"], out)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("binary", ["hdmd", "hdmd-float", "hdmd-longdouble"])
def test_compress_of_two_disks(hdmd, engine_build, tmp_path, binary, seed):
    """Found by `make fuzz` (random examples): 2 disks of diameter 1 in a 60 x 60 box, --placement
    compress, seed 1: was exit 1 "compression stalled" (the same on the issue-9 engines 7c6b3eb
    and b794f17).  Compression measured the gaps where the engine stopped, at a collision, whose
    pair is in contact; with two disks that pair is all of them.  Now a step in which nothing
    can grow measures again halfway to the next event (hdmd_sim_run's t_stop brings the clock
    there; tests/c/test_clock.c), and the packing must hold its target sizes.  In every
    precision: float's failed twice more on the way (its clock rounds by 1e-3 after the
    thousands of time units between two such disks' collisions: runs are now cut at L / v and
    the clock restarted; and a growth rounded up to the next float was dropped, so that equal
    disks far apart never grew)."""
    exe = hdmd if binary == "hdmd" else engine_build(binary)
    (tmp_path / "p.txt").write_text("box = 60\n[fixed]\ncount = 2\ndiameter = 1\n")
    out = tmp_path / "out"
    out.mkdir()
    proc = call(exe, ["generate", "--population", tmp_path / "p.txt", "--seed", seed, "--out", out / "s.xyz",
                      "--quiet", "--placement", "compress"], out)
    assert proc.returncode == 0, proc.stderr
    s = formats.read_xyz(out / "s.xyz")
    assert s["n"] == 2 and list(s["radius"]) == [0.5, 0.5]
    assert s["header"]["placement"] == "compression"
    assert formats.max_overlap(s) <= 0


@pytest.mark.parametrize("args", [["--diameter", "1.7976931348623157e308"], ["--diameter", "1", "--cell", "1e-300"],
                                  ["--diameter", "3", "--cell", "1", "--cell-y", "1e-300"]])
def test_geometry_of_a_huge_disk_is_refused(engine_build, tmp_path, args):
    """Found by the fuzzer on the sanitizer build: geometry/cells.c converted
    (R + rs) / h to int before its 20000-cell limit (UBSan: float-cast-overflow);
    cli/geometry.c now refuses a ratio past 1e6 first."""
    exe = engine_build("hdmd-sanitize")
    proc = subprocess.run([exe, "geometry", *args], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "too large" in proc.stderr, proc.stderr
    assert "runtime error" not in proc.stderr


def _first_body(sim):
    """Offset in a sim section (double build) of the first disk body x, y, vx,
    vy, t, r, 1/vx, 1/vy of a moving disk: found by its bits (1/vx and 1/vy
    stored beside vx and vy), not by the section's layout."""
    for s in range(8):  # the section's fields are not all 8 bytes: try each alignment of the array
        w = np.frombuffer(sim[s:s + (len(sim) - s) // 8 * 8], dtype="<f8")
        with np.errstate(all="ignore"):
            for k in range(len(w) - 8):
                b = w[k:k + 8]
                if b[2] != 0 and b[3] != 0 and b[6] == 1 / b[2] and b[7] == 1 / b[3] and 0 < b[5] < 1:
                    return s + 8 * k
    raise AssertionError("no body found")


def _resume_is_refused(hdmd, head, secs, tmp_path, words):
    """The checkpoint of these sections (the checksum made right) is refused: exit 2, one
    line naming the file and `words`, nothing written."""
    ck = tmp_path / "c.ck"
    ck.write_bytes(ckfile.join(head, secs))
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["run", "--resume", ck, "--summary", out / "s.json", "--max-wall", "0.3", "--quiet"], out)
    assert proc.returncode == 2, proc.stderr
    assert words in proc.stderr and str(ck) in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not list(out.iterdir())


@pytest.mark.parametrize("scene", ["allpairs", "generalized-huge", "grow"])
@pytest.mark.parametrize("clock", [np.inf, -np.inf, -1e300, np.nan])
def test_a_checkpoint_whose_clock_is_off_is_refused(hdmd, seed_checkpoints, tmp_path, scene, clock):
    """make fuzz (session 15, the checkpoint fuzzer's first round): a disk's
    clock (its body's t) of inf in a checkpoint whose checksum was made right
    again hung the resume: hdmd_sim_advance wrapped an infinite position into
    the box for ever, and SIGTERM only sets a flag the loop never reached.  A
    restore now checks sim.h's invariants of every disk (dynamics/invariants.c,
    the debug build's checker) and refuses the file by the first it breaks."""
    raw = seed_checkpoints[scene]
    head, secs = ckfile.split(raw)
    for sec in secs:
        if sec[0] == b"sim":
            at = _first_body(sec[1]) + 4 * 8
            sec[1] = sec[1][:at] + np.float64(clock).tobytes() + sec[1][at + 8:]
    _resume_is_refused(hdmd, head, secs, tmp_path, "invariant 1 (clock)")


def _calendar_at(sim, n):
    """Offset in a sim section (double build) of the calendar's scalars (dynamics/checkpoint.c
    put_queue: kind i32, m u64, nb u64, w, 1/w, cur i64, year_end i64, nlist u64, nover u64):
    found by their bits (nb a power of two >= n, 1/w beside w), not by the section's layout."""
    for at in range(len(sim) - 76):
        nb = int.from_bytes(sim[at + 12:at + 20], "little")
        if nb < 16 or nb < n or nb & (nb - 1) or nb > 1 << 40:
            continue
        w, iw = (float(x) for x in np.frombuffer(sim[at + 20:at + 36], dtype="<f8"))
        m = int.from_bytes(sim[at + 4:at + 12], "little")
        cur, year_end = (int.from_bytes(sim[at + k:at + k + 8], "little", signed=True) for k in (36, 44))
        if (int.from_bytes(sim[at:at + 4], "little") == 0 and m <= n + 1 and 1e-300 < w < 1e300
                and iw == 1 / w and cur < year_end <= cur + nb):  # HDMD_QUEUE_CALENDAR, a width and 1/w
            return at
    raise AssertionError("no calendar found")


def _i64(b, at, change):
    v = change(int.from_bytes(b[at:at + 8], "little", signed=True))
    return b[:at] + (v % (1 << 64)).to_bytes(8, "little") + b[at + 8:]


CALENDAR_DAMAGE = {  # field: (offset after the calendar's start, change), the checker's words for it
    "current-bucket": (36, lambda v: v + 3, "the calendar is inconsistent: calendar: disk"),
    "sorted-out-to": (44, lambda v: v - 10**6, "sorted out to"),
    "list-count": (52, lambda v: v + 1, "events in the lists"),
    "overflow-count": (60, lambda v: v + 1, "finite in overflow"),
}


@pytest.mark.parametrize("field", sorted(CALENDAR_DAMAGE))
@pytest.mark.parametrize("scene", ["generalized-huge", "standard", "grow"])
def test_a_checkpoint_whose_calendar_is_off_is_refused(hdmd, seed_checkpoints, tmp_path, scene, field):
    """The calendar's scalars (its current bucket, the bucket its overflow is sorted out to,
    the counts of its lists and overflow) were read and trusted (session 15's note): a
    current bucket 3 ahead, or a count off by one, resumed with exit 0 and not a word (bab8d48).
    The restore now asks queue.h's invariants of the calendar it read by the calendar's own
    checker (queue/calendar.c hdmd_queue_broken, the debug build's too) and refuses the file
    by the first it breaks, exit 2, nothing written."""
    at, change, words = CALENDAR_DAMAGE[field]
    head, secs = ckfile.split(seed_checkpoints[scene])
    n = int(re.search(rb" n=(\d+)", head).group(1))
    for sec in secs:
        if sec[0] == b"sim":
            sec[1] = _i64(sec[1], _calendar_at(sec[1], n) + at, change)
    _resume_is_refused(hdmd, head, secs, tmp_path, words)


@pytest.mark.parametrize("where", ["path", "header"])
def test_a_summary_stays_json_for_bytes_that_are_not_utf8(hdmd, tmp_path, where):
    """The checkpoint fuzzer (session 15) wrote 0xff into the state path a
    checkpoint records, and the resumed run's summary was not UTF-8, so not
    JSON.  A file name is bytes on Linux, and a state's header value is what
    its file says: io/json.c writes a byte outside well-formed UTF-8 as U+FFFD
    and keeps well-formed sequences (here an e-acute) as they are."""
    name = b"a\xffb\xc3\xa9.xyz" if where == "path" else b"in.xyz"
    header = b"" if where == "path" else b' population="x\xffy\xc3\xa9"'
    lines = GOOD_STATE.encode().split(b"\n")
    lines[1] += header
    path = os.path.join(os.fsencode(tmp_path), name)
    with open(path, "wb") as f:
        f.write(b"\n".join(lines))
    out = tmp_path / "out"
    out.mkdir()
    p = subprocess.run([os.fsencode(hdmd), b"run", b"--state", path, b"--method", b"generalized", b"--collisions",
                        b"20", b"--summary", os.fsencode(out / "s.json"), b"--quiet"], capture_output=True,
                       timeout=60)
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "s.json").read_bytes().decode("utf-8"))
    if where == "path":
        assert s["state"].endswith("a\ufffdb\u00e9.xyz"), s["state"]
    else:
        assert s["population"] == "x\ufffdy\u00e9", s["population"]


# the checkpoint fuzzer's findings, each the damage it found (on the seeds above)
CK_FINDINGS = [
    # a bucket list whose next id is past n: the walk that checks the calendar read
    # nd[id] of it before its own test stopped it (SIGSEGV; dynamics/checkpoint.c get_queue)
    ("coagulate", [("sim", "flip", 0.875, b"", 0)], "the calendar is inconsistent"),
    # a NaN in the run section's start of the measurement: exit 0 with "sim_time": null
    ("allpairs", [("run", "word", 0.5625, b"\xff" * 8, 0)], "measurement start is not valid"),
    # a NaN radius at the growth's start (the block's r0[]): exit 0 with "max_overlap": null
    ("grow-standard", [("sim", "word", 0.78125, b"\xff" * 4, 0)], "the growth block is invalid: its radius at the start"),
    # a body's x of 5e19 (one bit of its exponent): hdmd_sim_advance's wrap loop never ended
    ("allpairs", [("sim", "flip", 0.33153941822266453, b"", 2)], "invariant 4 (box)"),
]


@pytest.mark.parametrize("scene,ops,words", CK_FINDINGS)
def test_checkpoint_fuzz_findings(hdmd, seed_checkpoints, tmp_path, scene, ops, words):
    """make fuzz, session 15: each of these crashed or hung the resume."""
    ck = tmp_path / "c.ck"
    ck.write_bytes(_ck_damage(seed_checkpoints[scene], ops, False))
    before = ck.read_bytes()
    out = tmp_path / "out"
    out.mkdir()
    proc = call(hdmd, ["run", "--resume", ck, "--summary", out / "s.json", "--max-wall", "0.3", "--quiet"], out)
    assert proc.returncode == 2 and words in proc.stderr, proc.stderr
    assert not list(out.iterdir()) and ck.read_bytes() == before
