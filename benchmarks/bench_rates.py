"""pytest-benchmark benchmarks of the engine on fixed seeded scenes.

Each benchmark is one scene (population x method).  A round is: the
reference kernel (pytest-benchmark's untimed setup; it waits, boundedly, until
the kernel runs near its best speed of the session, i.e. the machine is not
in a disturbed episode), one `hdmd run` (timed), the reference kernel again
(untimed teardown).

What the gate judges, the scene's score, is

    best over rounds of (collisions / CPU seconds of the `hdmd run` process)
    ------------------------------------------------------------------------
    best over rounds of (kernel pair checks / kernel CPU seconds)

CPU time, not wall time: on a shared machine a runnable process waits for a
core, which stretches wall time but not CPU time; what is left (cache and
memory contention, frequency) only ever slows a run down, so the best round is
the least disturbed one, and the kernel, measured in the same rounds, scales
out the machine (docs/BENCHMARKS.md has the measured spreads).  The engine's
own wall-clock rate (collisions_per_second of its summary, measurement phase
only) is recorded beside it, with the work counters per collision, in
extra_info; pytest-benchmark's own statistics (wall time of the whole
process) are kept for the record.

Run it through benchmarks/check.py (the gate) or directly:
    .venv/bin/python -m pytest benchmarks/bench_rates.py --bench-profile ci
"""
import pytest

from hdmdpy import bench

SCENES = {p: bench.scenes(p) for p in bench.PROFILES}
KEYS = [k for k, *_ in SCENES["full"]]


@pytest.mark.parametrize("scene", KEYS)
def test_collision_rate(benchmark, scene, bench_profile, bench_rounds, engine, kernel,
                        scene_state, tmp_path):
    key, population, method, collisions = next(s for s in SCENES[bench_profile] if s[0] == scene)
    waits0 = kernel.waits
    state, sinfo = scene_state(population)
    summaries, kbefore, kafter = [], [], []

    def setup():
        kbefore.append(kernel.run_when_quiet())

    def teardown():
        kafter.append(kernel.run())

    def measure():
        s = bench.run_engine(engine, state, method, collisions,
                                 tmp_path / f"round{len(summaries)}.json")
        summaries.append(s)

    benchmark.pedantic(measure, setup=setup, teardown=teardown, rounds=bench_rounds, iterations=1,
                       warmup_rounds=0)

    first = summaries[0]
    counts = {k: first[k] for k in ("collisions", *bench.COUNTERS)}
    for s in summaries[1:]:
        again = {k: s[k] for k in counts}
        assert again == counts, f"{key}: counters differ between rounds: {counts} vs {again}"
    rates = [s["collisions_per_second"] for s in summaries]          # wall, engine's own
    cpu_rates = [collisions / s["process_cpu_seconds"] for s in summaries]
    kwall = [(a["checks_per_second"] + b["checks_per_second"]) / 2 for a, b in zip(kbefore, kafter)]
    kcpu = [(a["checks_per_cpu_second"] + b["checks_per_cpu_second"]) / 2
            for a, b in zip(kbefore, kafter)]
    round_scores = [r / k for r, k in zip(cpu_rates, kcpu)]
    benchmark.extra_info.update({
        "scene": key, "profile": bench_profile, "population": population, "method": method,
        "table1_row": bench.POPULATIONS[population],
        "options": bench.METHOD_ARGS[method], **sinfo,
        "collisions": collisions, "counts": counts,
        "per_collision": bench.per_collision(first),
        "rounds": bench_rounds,
        "rates": rates, "cpu_rates": cpu_rates,
        "kernel_rates": kwall, "kernel_cpu_rates": kcpu,
        "kernel_before": [k["checks_per_cpu_second"] for k in kbefore],
        "kernel_after": [k["checks_per_cpu_second"] for k in kafter],
        "round_scores": round_scores,
        "best_rate": max(rates), "best_cpu_rate": max(cpu_rates),
        "best_kernel_rate": max(kcpu),
        # what the gate judges (docs/BENCHMARKS.md): best of the rounds for each
        "score": max(cpu_rates) / max(kcpu),
        "kernel_waits": kernel.waits - waits0, "kernel_session_best": kernel.best,
        "build": first["build"], "kernel": kernel.info, "machine": bench.machine_note(),
    })
