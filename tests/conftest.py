"""Shared pytest fixtures: the engine binary is built once per session.

Every test that runs the engine takes the `hdmd` fixture (path to the binary).
`make test` builds the engine before pytest starts; the fixture only checks
that the binary is there, or builds it with the default flags when missing.
HDMD_EXE=PATH makes `hdmd` that binary instead (`make test` runs a selection
of the engine tests against engine/bin/hdmd-sanitize that way).

`engine_build(name)` (session) runs `make -C engine bin/NAME` once per session
and returns the path: a test that needs hdmd-float, hdmd-longdouble or
hdmd-sanitize builds it itself instead of skipping on a clean clone.
"""
import importlib.util
import os
import pathlib
import subprocess

import pytest

from hdmdpy import bench

ROOT = pathlib.Path(__file__).resolve().parent.parent
ENGINE = ROOT / "engine"


def script_module(name):
    """workflows/scripts/NAME.py imported as a module, for testing its functions on their
    own (the scripts are programs, not a package; what they share is in hdmdpy)."""
    path = ROOT / "workflows" / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"workflow_script_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def engine_build():
    """engine_build("hdmd-float") -> path of engine/bin/hdmd-float, made
    (`make -C engine bin/hdmd-float`, up to date) at most once per session."""
    done = {}

    def _build(name):
        if name not in done:
            subprocess.run(["make", "-s", "-C", str(ENGINE), f"bin/{name}"], check=True,
                           stdout=subprocess.DEVNULL)
            done[name] = str(ENGINE / "bin" / name)
        return done[name]
    return _build


@pytest.fixture(scope="session")
def engine_mutant(tmp_path_factory):
    """engine_mutant("HDMD_MUTANT_X") -> path of an engine built with
    -DHDMD_MUTANT_X in a copy of engine/ (a deliberate bug, for showing that
    a test catches it), made at most once per session."""
    done = {}

    def _build(macro):
        if macro not in done:
            done[macro] = str(bench.build_variant(macro, tmp_path_factory.mktemp(macro.lower()) / "engine"))
        return done[macro]
    return _build


@pytest.fixture(scope="session")
def c_unit(hdmd, tmp_path_factory):
    """c_unit("test_queue") -> (returncode, the `check NAME ok|FAIL ...` lines, all output):
    tests/c/NAME.c compiled against engine/build/double/libhdmd.a (which the `hdmd`
    fixture's build made) and run.  The C unit tests print one check line each."""
    def _run(name, timeout=120):
        exe = tmp_path_factory.mktemp(name) / name
        subprocess.run(["gcc", "-std=c11", "-O2", "-ffp-contract=off", f"-I{ENGINE}/include", f"-I{ENGINE}",
                        str(ROOT / "tests" / "c" / f"{name}.c"), str(ENGINE / "build" / "double" / "libhdmd.a"),
                        "-lm", "-o", str(exe)], check=True, capture_output=True, text=True)
        p = subprocess.run([str(exe)], capture_output=True, text=True, timeout=timeout)
        return p.returncode, [ln for ln in p.stdout.splitlines() if ln.startswith("check ")], p.stdout + p.stderr
    return _run


@pytest.fixture(scope="session")
def hdmd():
    """Path to engine/bin/hdmd (built with `make -C engine` if absent), or
    $HDMD_EXE when set."""
    if os.environ.get("HDMD_EXE"):
        exe = pathlib.Path(os.environ["HDMD_EXE"]).resolve()
        assert exe.exists(), f"HDMD_EXE={exe} does not exist"
        return str(exe)
    exe = ENGINE / "bin" / "hdmd"
    if not exe.exists():
        subprocess.run(["make", "-C", str(ENGINE)], check=True)
    return str(exe)


@pytest.fixture
def run_hdmd(hdmd):
    """run_hdmd(*args, check=True) -> CompletedProcess with text stdout/stderr."""
    def _run(*args, check=True, timeout=600):
        proc = subprocess.run([hdmd, *map(str, args)], capture_output=True,
                              text=True, timeout=timeout)
        if check and proc.returncode != 0:
            raise AssertionError(
                f"hdmd {' '.join(map(str, args))} failed ({proc.returncode}):\n"
                f"{proc.stderr}")
        return proc
    return _run


# ---- engine tests: the `slow` marker (tests/test_engine_*.py) ---------------
# Tests marked slow (minutes) are skipped unless pytest is given --runslow or
# selects them explicitly with -m slow.
def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run tests marked slow (long engine runs)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long engine runs, skipped unless --runslow or -m slow")
    # Refuse to test another checkout's package: hdmdpy is installed editable, so a venv
    # shared with a second clone (pip run there) imports that clone's workflows/lib, and the
    # tests would pass or fail on code that is not this tree's (`make venv` reinstalls it).
    import hdmdpy
    if ROOT not in pathlib.Path(hdmdpy.__file__).resolve().parents:
        raise pytest.UsageError(f"hdmdpy is imported from {hdmdpy.__file__}, not from this checkout "
                                f"({ROOT}): run `make venv` here to reinstall it")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow") or "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow (or -m slow)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
