"""Bad input: a clear error naming the field and the value, exit status 2,
and no output files left behind (docs/INTERFACE.md: outputs are written to
FILE.tmp and renamed when complete; on error none is left).

Every case runs `hdmd run` with --summary, --event-log and --dump pointing
into an empty directory and checks afterwards that the directory is still
empty (no result, no .tmp).
"""
import pathlib

import pytest

from hdmdpy import enginerun, states

HEADER = ('Lattice="10 0 0 0 10 0 0 0 1" '
          'Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=0')


def good_rows():
    """Four disks, valid: ids 17, 42, 7, 3."""
    return [
        "17 1.5 1.5 0 0.3 -0.2 0 0.5 1",
        "42 4.5 1.5 0 -0.1 0.4 0 0.5 1",
        "7 1.5 4.5 0 0.2 0.1 0 0.4 0.5",
        "3 4.5 4.5 0 -0.4 -0.3 0 0.45 0.8",
    ]


def state_text(rows=None, header=HEADER, count=None):
    rows = good_rows() if rows is None else rows
    n = len(rows) if count is None else count
    return f"{n}\n{header}\n" + "".join(r + "\n" for r in rows)


def with_row(k, field, value):
    """good_rows() with one column of row k replaced (fields: id x y z vx vy
    vz radius mass)."""
    names = ["id", "x", "y", "z", "vx", "vy", "vz", "radius", "mass"]
    rows = good_rows()
    cols = rows[k].split()
    cols[names.index(field)] = value
    rows[k] = " ".join(cols)
    return rows


def run_bad(run_hdmd, tmp_path, text_or_path, flags=None, outputs=True):
    if isinstance(text_or_path, pathlib.Path) or text_or_path is None:
        state = text_or_path
    else:
        state = tmp_path / "in.xyz"
        state.write_text(text_or_path)
    out = tmp_path / "out"
    out.mkdir()
    args = ["run"]
    if state is not None:
        args += ["--state", state]
    args += flags if flags is not None else ["--method", "generalized", "--collisions", 0]
    if outputs:
        args += ["--summary", out / "s.json", "--event-log", out / "e.csv", "--dump", out / "d.xyz"]
    proc = run_hdmd(*args, check=False)
    left = sorted(p.name for p in out.iterdir())
    return proc, left


def assert_clear(proc, left, *words, rc=2):
    msg = proc.stderr
    assert proc.returncode == rc, f"exit {proc.returncode}, expected {rc}: {msg}"
    assert not left, f"files left behind: {left}"
    for w in words:
        assert w in msg, f"message does not name {w!r}: {msg!r}"
    assert "Traceback" not in msg and len(msg.strip().splitlines()) <= 3, msg
    assert proc.stdout == ""


# ----------------------------------------------------------- bad states ---
STATE_CASES = {
    "overlap": (state_text(with_row(1, "x", "2.2")), ["overlap", "id 17", "id 42"]),
    "wider-than-half-box": (state_text(with_row(2, "radius", "2.6")), ["id 7", "radius = 2.6", "half the box"]),
    "nan-pos": (state_text(with_row(0, "x", "nan")), ["id 17", "pos x", "nan"]),
    "nan-velo": (state_text(with_row(3, "vy", "NaN")), ["id 3", "velo y", "nan"]),
    "inf-mass": (state_text(with_row(1, "mass", "inf")), ["id 42", "mass", "inf"]),
    "nan-radius": (state_text(with_row(1, "radius", "nan")), ["id 42", "radius", "nan"]),
    "negative-radius": (state_text(with_row(2, "radius", "-0.4")), ["id 7", "radius = -0.4"]),
    "zero-radius": (state_text(with_row(2, "radius", "0")), ["id 7", "radius = 0"]),
    "negative-mass": (state_text(with_row(3, "mass", "-0.8")), ["id 3", "mass = -0.8"]),
    "zero-mass": (state_text(with_row(3, "mass", "0")), ["id 3", "mass = 0"]),
    "duplicate-id": (state_text(with_row(3, "id", "7")), ["id", "7", "more than once"]),
    "non-integer-id": (state_text(with_row(0, "id", "1.5")), ["id", "1.5"]),
    "count-too-large": (state_text(count=5), ["4 of 5"]),
    "count-too-small": (state_text(count=3), ["more lines", "3"]),
    "count-not-a-number": (state_text(count="four"), ["line 1", "four"]),
    "empty-file": ("", ["empty"]),
    "bad-number": (state_text(with_row(1, "vx", "0.5x")), ["line 4", "0.5x", "not a number"]),
    "too-few-columns": (state_text(good_rows()[:3] + ["3 4.5 4.5 0 -0.4 -0.3 0 0.45"]), ["line 6", "columns"]),
    "too-many-columns": (state_text(good_rows()[:3] + ["3 4.5 4.5 0 -0.4 -0.3 0 0.45 0.8 9"]), ["line 6", "columns"]),
    "missing-lattice": (state_text(header=HEADER[HEADER.index("Properties"):]), ["Lattice"]),
    "missing-properties": (state_text(header='Lattice="10 0 0 0 10 0 0 0 1" Time=0'), ["Properties"]),
    "unknown-column": (state_text([r + " 1" for r in good_rows()], header=HEADER.replace(
        "mass:R:1", "mass:R:1:charge:R:1")), ["charge"]),
    "missing-column": (state_text([r.rsplit(" ", 1)[0] for r in good_rows()], header=HEADER.replace(
        ":mass:R:1", "")), ["mass"]),
    "non-rectangular-box": (state_text(header=HEADER.replace('"10 0 0 0 10', '"10 1 0 0 10')), ["Lattice"]),
    "negative-box": (state_text(header=HEADER.replace('"10 0 0 0 10', '"10 0 0 0 -10')), ["Ly", "-10"]),
    "bad-time": (state_text(header=HEADER.replace("Time=0", "Time=soon")), ["Time", "soon"]),
    "unclosed-quote": (state_text(header=HEADER.replace('0 0 1"', "0 0 1")), ["quote"]),
}


@pytest.mark.parametrize("case", list(STATE_CASES))
def test_bad_state(case, run_hdmd, tmp_path):
    text, words = STATE_CASES[case]
    proc, left = run_bad(run_hdmd, tmp_path, text)
    assert_clear(proc, left, *words)


def test_good_state_runs(run_hdmd, tmp_path):
    """The base of the cases above is itself valid (so each case tests one
    defect), and its outputs do appear."""
    proc, left = run_bad(run_hdmd, tmp_path, state_text())
    assert proc.returncode == 0, proc.stderr
    assert left == ["d.xyz", "e.csv", "s.json"]


def test_nonexistent_state_file(run_hdmd, tmp_path):
    missing = tmp_path / "no-such-state.xyz"
    proc, left = run_bad(run_hdmd, tmp_path, missing)
    assert proc.returncode != 0 and str(missing) in proc.stderr and not left
    assert_clear(proc, left, str(missing))


# ------------------------------------------------------------- bad flags ---
BASE = ["--method", "generalized", "--collisions", 0]
FLAG_CASES = {
    "unknown-flag": (BASE + ["--bogus", 1], ["--bogus"]),
    "positional": (BASE + ["extra"], ["extra"]),
    "missing-value": (BASE + ["--scale"], ["--scale"]),
    "value-forgotten": (["--method", "generalized", "--collisions", "--warmup", 5], ["--collisions", "needs a value",
                                                                                      "--warmup"]),
    "no-method": (["--collisions", 10], ["--method"]),
    "no-collisions": (["--method", "generalized"], ["--collisions"]),
    "bad-method": (["--method", "fastest", "--collisions", 10], ["--method", "fastest"]),
    "scale-0": (BASE + ["--scale", 0], ["--scale", "0"]),
    "scale-negative": (BASE + ["--scale", -2], ["--scale", "-2"]),
    "scale-nan": (BASE + ["--scale", "nan"], ["--scale", "nan"]),
    "cell-factor-0.5": (BASE + ["--cell-factor", 0.5], ["--cell-factor", "0.5"]),
    "collisions-negative": (["--method", "generalized", "--collisions", -1], ["--collisions", "-1"]),
    "collisions-not-integer": (["--method", "generalized", "--collisions", "1e3"], ["--collisions", "1e3"]),
    "warmup-bad": (BASE + ["--warmup", "ten"], ["--warmup", "ten"]),
    "multiplicity-bad": (BASE + ["--multiplicity", "twice"], ["--multiplicity", "twice"]),
    "queue-bad": (BASE + ["--queue", "fifo"], ["--queue", "fifo"]),
    "hosts-bad": (BASE + ["--hosts", "many"], ["--hosts", "many"]),
    "root-bad": (BASE + ["--root", "cubic"], ["--root", "cubic"]),
    "crossing-scan-bad": (BASE + ["--crossing-scan", "half"], ["--crossing-scan", "half"]),
    "small-scan-bad": (BASE + ["--small-scan", "vector"], ["--small-scan", "vector"]),
    "observe-bad": (BASE + ["--observe", "pressure,entropy"], ["entropy"]),
    "reset-every-negative": (BASE + ["--reset-every", -5], ["--reset-every", "-5"]),
    "progress-negative": (BASE + ["--progress", -1], ["--progress", "-1"]),
    "max-wall-negative": (BASE + ["--max-wall", -1], ["--max-wall", "-1"]),
}


@pytest.mark.parametrize("case", list(FLAG_CASES))
def test_bad_flag(case, run_hdmd, tmp_path):
    flags, words = FLAG_CASES[case]
    state = tmp_path / "ok.xyz"
    state.write_text(state_text())
    proc, left = run_bad(run_hdmd, tmp_path, state, flags=flags)
    assert_clear(proc, left, *words)


def test_no_state_flag(run_hdmd, tmp_path):
    proc, left = run_bad(run_hdmd, tmp_path, None)
    assert_clear(proc, left, "--state")


def test_standard_refuses_nothing_it_can_do(hdmd, tmp_path):
    """Not an error: a disk wider than a third of the box leaves the
    standard method fewer than 3 cells per side (here 2, and 1 with
    --cell-factor 1.5); it must still run, and agree with allpairs."""
    st = states.huge(seed=3, L=10.0, big=4.8, small=0.5, eta=0.4)
    p = states.write(tmp_path / "s.xyz", st)
    ref = enginerun.run(hdmd, p, tmp_path, "ref", "allpairs", 500, timeout=60)
    for cf, cells in ((1, 2), (1.5, 1)):
        r = enginerun.run(hdmd, p, tmp_path, f"cf{cf}", "standard", 500, "--cell-factor", cf, timeout=60)
        assert r.summary["cells_x"] == cells
        enginerun.compare_logs(ref.log, r.log)


# ------------------------------------------ outputs that cannot be written ---
# Every output's directory is checked before the state is read (cli/run.c
# check_outputs): the summary, the dump and the observables are written only
# at the end of a run that may take hours, so a typo in a directory must cost
# nothing.  What cannot be foreseen (the temporary file itself cannot be
# made) fails when the output is written, with exit status 1.
OUTPUT_FLAGS = {
    "--summary": [],
    "--dump": [],
    "--event-log": [],
    "--checkpoint": ["--checkpoint-every", 10],
    "--observe-out": ["--observe", "velocity"],
    "--merge-log": ["--coagulate"],
}


def _state_and_out(tmp_path):
    """A good state, and an empty directory for the outputs that must not appear."""
    state = tmp_path / "ok.xyz"
    state.write_text(state_text())
    out = tmp_path / "out"
    out.mkdir()
    return state, out


@pytest.mark.parametrize("which", list(OUTPUT_FLAGS))
def test_an_output_in_a_missing_directory_is_refused_before_the_run(which, run_hdmd, tmp_path):
    state, out = _state_and_out(tmp_path)
    paths = {"--dump": out / "d.xyz", "--event-log": out / "e.csv", "--summary": out / "s.json"}
    bad = tmp_path / "no-such-dir" / "x"
    paths[which] = bad
    args = [a for k, v in paths.items() for a in (k, v)] + OUTPUT_FLAGS[which]
    proc = run_hdmd("run", "--state", state, "--method", "generalized", "--collisions", 50, *args,
                    check=False)
    # before the run: exit 2 (bad input), and the outputs that would have
    # been written (the event log at the start, the rest at the end) are not
    assert_clear(proc, sorted(p.name for p in out.iterdir()), which, str(bad), "no-such-dir")
    assert not (tmp_path / "no-such-dir").exists()


def test_an_output_that_is_a_directory_is_refused_before_the_run(run_hdmd, tmp_path):
    state, out = _state_and_out(tmp_path)
    proc = run_hdmd("run", "--state", state, "--method", "generalized", "--collisions", 50,
                    "--event-log", out / "e.csv", "--summary", tmp_path, check=False)
    assert_clear(proc, sorted(p.name for p in out.iterdir()), "--summary", "is a directory")


def _blocked(path):
    """path's temporary file cannot be made (a directory stands in its
    place), though path's directory is fine: the write fails when it comes."""
    (path.parent / (path.name + ".tmp")).mkdir(parents=True)
    return path


def test_a_summary_that_fails_when_written_leaves_nothing(run_hdmd, tmp_path):
    state, out = _state_and_out(tmp_path)
    summary = _blocked(tmp_path / "late" / "s.json")
    proc = run_hdmd("run", "--state", state, "--method", "generalized", "--collisions", 0,
                    "--dump", out / "d.xyz", "--event-log", out / "e.csv",
                    "--summary", summary, check=False)
    assert proc.returncode == 1, proc.stderr
    assert "--summary" in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == []


@pytest.mark.parametrize("which", ["--dump", "--event-log"])
def test_an_output_that_fails_when_written_leaves_nothing(which, run_hdmd, tmp_path):
    state, out = _state_and_out(tmp_path)
    paths = {"--dump": out / "d.xyz", "--event-log": out / "e.csv", "--summary": out / "s.json"}
    paths[which] = _blocked(tmp_path / "late" / "x")
    args = [a for k, v in paths.items() for a in (k, v)]
    proc = run_hdmd("run", "--state", state, "--method", "generalized", "--collisions", 0, *args,
                    check=False)
    assert proc.returncode == 1, proc.stderr
    assert which in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == []
