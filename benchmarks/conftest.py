"""Fixtures of the benchmark gate (docs/BENCHMARKS.md).

Options (or environment variables):
  --bench-profile ci|full   (HDMD_BENCH_PROFILE, default full)
  --bench-rounds R          (HDMD_BENCH_ROUNDS, default: the profile's)
The engine measured is engine/bin/hdmd as built (HDMD_BENCH_ENGINE overrides
the path); it is never built here.
"""
import os

import pytest

from hdmdpy import bench


def pytest_addoption(parser):
    g = parser.getgroup("hdmd benchmark gate")
    g.addoption("--bench-profile", default=os.environ.get("HDMD_BENCH_PROFILE", "full"),
                choices=sorted(bench.PROFILES), help="scene sizes and rounds")
    g.addoption("--bench-rounds", type=int, default=int(os.environ.get("HDMD_BENCH_ROUNDS", 0)),
                help="rounds per scene (default: the profile's)")


@pytest.fixture(scope="session")
def bench_profile(request):
    return request.config.getoption("--bench-profile")


@pytest.fixture(scope="session")
def bench_rounds(request, bench_profile):
    r = request.config.getoption("--bench-rounds")
    return r if r > 0 else bench.PROFILES[bench_profile]["rounds"]


@pytest.fixture(scope="session")
def engine():
    return bench.engine_path()


@pytest.fixture(scope="session")
def kernel(tmp_path_factory):
    """The reference kernel, compiled in this session with fixed flags, and
    the best rate it has shown in this session (bench.Kernel)."""
    return bench.Kernel(tmp_path_factory.mktemp("kernel"))


@pytest.fixture(scope="session")
def scene_state(engine, tmp_path_factory):
    """scene_state(population) -> (warmed state path, info); made once per session."""
    cache = {}
    workdir = tmp_path_factory.mktemp("scenes")

    def get(population):
        if population not in cache:
            cache[population] = bench.prepare_scene(engine, population, workdir)
        return cache[population]
    return get
