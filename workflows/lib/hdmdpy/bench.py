"""Shared pieces of the benchmark gate (docs/BENCHMARKS.md).

The scenes, the reference kernel, one measured round, and the comparison of a
result with the committed baseline.  Used by bench_rates.py (the
pytest-benchmark benchmarks), check.py (the gate), refresh.py (the baseline)
and tests/test_bench_gate.py.  Only the standard library: check.py and the
tests import this without the benchmark plugin.
"""
import copy
import hashlib
import json
import math
import os
import pathlib
import resource
import shutil
import subprocess
import sys
import time

from hdmdpy.common import die
from hdmdpy.machine import cpu_info, load_average
from hdmdpy.table1 import ROW

# the repository: this file is workflows/lib/hdmdpy/bench.py (installed editable)
ROOT = pathlib.Path(__file__).resolve().parents[3]
BENCH = ROOT / "benchmarks"
ENGINE = ROOT / "engine" / "bin" / "hdmd"
BASELINE = BENCH / "baseline.json"
KERNEL_SRC = BENCH / "reference" / "kernel.c"

# The reference kernel is always compiled with these flags, whatever the
# engine was built with (OPTFLAGS / EXTRA_CFLAGS of the environment are
# ignored on purpose): it is the yardstick, not the thing measured.
KERNEL_CC = os.environ.get("HDMD_BENCH_CC", "gcc")
KERNEL_FLAGS = ["-std=c11", "-O2", "-ffp-contract=off"]
KERNEL_STEPS = 400000

# Table 1 rows 1, 2 and 5 (the engine's built-in populations), seed 1; the
# generalized method at s = 1 (the paper's choice: one cell per small-disk
# diameter; no sweep result of ours says otherwise yet), the standard method
# at cell factor 1 (cell side = largest diameter).  Collisions per profile: each run measures
# about 0.2 s (ci) or 0.5 s (full) on the reference machine.
POPULATIONS = {p: ROW[p] for p in ("mono", "mono+1x50", "lognormal")}
SEED = 1
METHOD_ARGS = {"generalized": ["--scale", "1"], "standard": ["--cell-factor", "1"]}
PROFILES = {
    "ci": {
        "rounds": 3,
        "collisions": {
            ("mono", "generalized"): 200000, ("mono", "standard"): 200000,
            ("mono+1x50", "generalized"): 200000, ("mono+1x50", "standard"): 600,
            ("lognormal", "generalized"): 60000, ("lognormal", "standard"): 80000,
        },
    },
    "full": {
        "rounds": 7,
        "collisions": {
            ("mono", "generalized"): 500000, ("mono", "standard"): 500000,
            ("mono+1x50", "generalized"): 500000, ("mono+1x50", "standard"): 3000,
            ("lognormal", "generalized"): 150000, ("lognormal", "standard"): 200000,
        },
    },
}
COUNTERS = ("events", "cell_crossings", "pair_checks")

# Gate margins (the measured spread behind them: docs/BENCHMARKS.md).
COUNTER_MARGIN = 0.005   # a work counter per collision may rise by 0.5 %
RATE_MARGIN = 0.20       # one scene's score (rate relative to the kernel) may fall by 20 %
OVERALL_MARGIN = 0.10    # the geometric mean over all scenes may fall by 10 %


def scene_key(population, method):
    return f"{population}/{method}"


def scenes(profile):
    """[(key, population, method, collisions)] of a profile, in run order."""
    out = []
    for pop in POPULATIONS:
        for method in ("generalized", "standard"):
            n = PROFILES[profile]["collisions"][(pop, method)]
            out.append((scene_key(pop, method), pop, method, n))
    return out


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _run(cmd, **kw):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n"
                           f"{proc.stderr.strip()}")
    return proc


def engine_path():
    """The engine as it is currently built; never (re)built here."""
    exe = pathlib.Path(os.environ.get("HDMD_BENCH_ENGINE", ENGINE))
    if not exe.is_file():
        raise RuntimeError(f"{exe} is missing: build the engine first (make -C engine); "
                           "the benchmarks measure the engine as built and never build it")
    return exe


def build_variant(macro, dest):
    """The engine of this tree built with -D{macro} in a copy of engine/ at dest
    (made anew; its build/ and bin/ left out), for a measurement build
    (-DHDMD_PHASE_TICKS: benchmarks/phases.py) or a deliberate bug a test must
    catch (tests/conftest.py engine_mutant); engine/bin/hdmd is not touched.
    Returns the variant's hdmd."""
    dest = pathlib.Path(dest)
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(ROOT / "engine", dest, ignore=shutil.ignore_patterns("build", "bin"))
    _run(["make", "-C", dest, "-j2", f"EXTRA_CFLAGS=-D{macro}", "bin/hdmd"])
    return dest / "bin" / "hdmd"


def compile_reference(src, workdir, name):
    """Compile one of benchmarks/reference/*.c into workdir/name with the
    reference flags (never the engine's); returns the program's path."""
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    exe = workdir / name
    _run([KERNEL_CC, *KERNEL_FLAGS, "-o", exe, src, "-lm"])
    return exe


def run_reference(exe, *args, what):
    """One run of a program compile_reference made: its one JSON line as a
    dict.  A failed run ends the calling script (`what`, e.g. "latency",
    names it) with the program's own message."""
    proc = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
    if proc.returncode != 0:
        die(f"{what}: {exe} {' '.join(map(str, args))} failed ({proc.returncode}): {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def build_kernel(workdir):
    """Compile the reference kernel into workdir; returns (path, info)."""
    exe = compile_reference(KERNEL_SRC, workdir, "hdmd-bench-kernel")
    version = _run([KERNEL_CC, "--version"]).stdout.splitlines()[0]
    return exe, {"compiler": version, "flags": " ".join(KERNEL_FLAGS), "steps": KERNEL_STEPS,
                 "source_sha256": sha256(KERNEL_SRC)}


def run_kernel(exe, steps=KERNEL_STEPS):
    """One run of the reference kernel: its JSON line as a dict."""
    out = json.loads(_run([exe, steps], timeout=300).stdout)
    return out


# A round starts only when the machine looks undisturbed: the kernel must run
# at QUIET x the best rate it has shown in this session, else the round waits
# (WAIT_SECONDS) and measures again, at most WAIT_TRIES times, then proceeds
# anyway.  Time-sharing does not slow CPU-time rates; what does (a busy
# sibling hardware thread on the host, frequency) comes in episodes of a few
# seconds, and it slows the engine more than the kernel (docs/BENCHMARKS.md).
QUIET = 0.93
WAIT_TRIES = 4
WAIT_SECONDS = 0.5


class Kernel:
    """The reference kernel of one session: compiled once, with the best
    CPU-time rate seen so far (3 calibration runs at the start)."""

    def __init__(self, workdir, calibrate=3):
        self.exe, self.info = build_kernel(workdir)
        self.best = 0.0
        self.waits = 0
        for _ in range(calibrate):
            self.run()

    def run(self):
        out = run_kernel(self.exe)
        self.best = max(self.best, out["checks_per_cpu_second"])
        return out

    def run_when_quiet(self):
        """Run until the rate is within QUIET of the session's best (or the
        tries are used up); returns the last run."""
        out = self.run()
        for _ in range(WAIT_TRIES):
            if out["checks_per_cpu_second"] >= QUIET * self.best:
                break
            self.waits += 1
            time.sleep(WAIT_SECONDS)
            out = self.run()
        return out


def prepare_scene(hdmd, population, workdir):
    """Generate the population (seed 1) and warm it up by N + 1 collisions of
    the generalized method (the paper's warm-up; the fast method, so that the
    slow standard runs of row 2 need no warm-up of their own).  Both methods
    start from the same warmed state.  Returns (state path, info)."""
    workdir = pathlib.Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    gen = workdir / f"{population}.gen.xyz"
    warm = workdir / f"{population}.warm.xyz"
    _run([hdmd, "generate", "--population", population, "--seed", SEED, "--out", gen,
          "--quiet"], timeout=600)
    n = int(gen.read_text().split("\n", 1)[0])
    _run([hdmd, "run", "--state", gen, "--method", "generalized", "--scale", "1",
          "--collisions", n + 1, "--observe", "none", "--dump", warm, "--quiet"], timeout=600)
    return warm, {"n": n, "seed": SEED, "warmup_collisions": n + 1,
                  "generated_sha256": sha256(gen), "warmed_sha256": sha256(warm)}


def _children_cpu():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_engine(hdmd, state, method, collisions, summary):
    """One measured run: the engine's own JSON summary (docs/INTERFACE.md),
    plus "process_cpu_seconds", the CPU time of the whole `hdmd run` process
    (start-up included), from the children's rusage of this process (runs are
    sequential, so the difference is this child's)."""
    c0 = _children_cpu()
    _run([hdmd, "run", "--state", state, "--method", method, *METHOD_ARGS[method],
          "--collisions", collisions, "--observe", "none", "--summary", summary, "--quiet"],
         timeout=600)
    cpu = _children_cpu() - c0
    with open(summary) as f:
        out = json.load(f)
    out["process_cpu_seconds"] = cpu
    return out


def per_collision(summary):
    c = summary["collisions"]
    return {k: summary[k] / c for k in COUNTERS}


# --------------------------------------------------------------------------
# Results and the comparison with the baseline

def load_result(path):
    """Scene records from a pytest-benchmark JSON file (its extra_info), keyed
    by scene; plus the profile they were measured with."""
    with open(path) as f:
        return records(json.load(f), path)


def records(data, path):
    """load_result's records and profile from pytest-benchmark-shaped data read from path."""
    recs, profiles = {}, set()
    for b in data.get("benchmarks", []):
        info = b.get("extra_info", {})
        if "scene" in info:
            recs[info["scene"]] = info
            profiles.add(info["profile"])
    if len(profiles) > 1:
        raise ValueError(f"{path}: mixes profiles {sorted(profiles)}")
    return recs, (profiles.pop() if profiles else None)


def best_of_sessions(paths):
    """Several sessions' pytest-benchmark JSON files as one: per scene the whole entry of the
    session whose score (its own best rate over its own best kernel rate) is highest, so that
    a scene slowed by the machine in one session is judged by another; the counters are
    deterministic, so a scene whose counters differ between sessions is named in the
    problems.  Returns (data, problems); data has the pytest-benchmark shape load_result
    reads, with `sessions` = len(paths) and each entry's extra_info["session"] (1-based)."""
    best, counters, problems = {}, {}, []
    for k, path in enumerate(paths, 1):
        with open(path) as f:
            data = json.load(f)
        for b in data.get("benchmarks", []):
            info = b.get("extra_info", {})
            key = info.get("scene")
            if key is None:
                continue
            pc = info.get("per_collision")
            if key in counters and pc != counters[key]:
                problems.append(f"scene {key}: work counters differ between sessions "
                                f"({counters[key]} against {pc}): the run is not deterministic")
            counters.setdefault(key, pc)
            if key not in best or info.get("score", 0) > best[key]["extra_info"].get("score", 0):
                entry = copy.deepcopy(b)
                entry["extra_info"]["session"] = k
                best[key] = entry
    return {"sessions": len(paths), "benchmarks": list(best.values())}, problems


def margins(baseline, counter_margin=None, rate_margin=None, overall_margin=None):
    """(counter, per-scene rate, overall rate) margins: the arguments when
    given, else the constants above (the baseline records the ones it was
    made with, for information only: the code is the one source)."""
    pick = lambda arg, dflt: dflt if arg is None else arg  # noqa: E731
    return (pick(counter_margin, COUNTER_MARGIN), pick(rate_margin, RATE_MARGIN),
            pick(overall_margin, OVERALL_MARGIN))


def compare(result, baseline, profile, counter_margin=None, rate_margin=None,
            overall_margin=None):
    """Compare scene records with baseline[profile].  Returns (rows, overall,
    problems): one row per scene, dict(scene, counters={name: (base, now,
    rel)}, score=(base, now, rel), problems=[...], notes=[...]); overall =
    (geometric mean of now/base scores - 1) or None; problems = global ones."""
    cm, rm, om = margins(baseline, counter_margin, rate_margin, overall_margin)
    base = baseline.get("profiles", {}).get(profile)
    rows, problems = [], []
    if base is None:
        return rows, [f"the baseline has no profile '{profile}' (benchmarks/refresh.py)"]
    for key, b in base["scenes"].items():
        row = {"scene": key, "counters": {}, "score": None, "problems": [], "notes": []}
        rows.append(row)
        r = result.get(key)
        if r is None:
            row["problems"].append("not measured")
            continue
        if r.get("collisions") != b["collisions"]:
            row["problems"].append(f"measured {r.get('collisions')} collisions, "
                                   f"baseline {b['collisions']}: not comparable")
            continue
        if r.get("generated_sha256") != b["generated_sha256"]:
            row["problems"].append("initial state differs from the baseline's (hdmd generate "
                                   "changed?): counters not comparable; refresh on purpose")
        elif r.get("warmed_sha256") != b["warmed_sha256"]:
            row["notes"].append("warmed state differs (the dynamics changed)")
        for name in COUNTERS:
            bv, nv = b["per_collision"][name], r["per_collision"][name]
            rel = nv / bv - 1 if bv else (0.0 if nv == 0 else float("inf"))
            row["counters"][name] = (bv, nv, rel)
            if rel > cm:
                row["problems"].append(f"{name}/collision +{100 * rel:.2f}% "
                                       f"(> +{100 * cm:.1f}%)")
            elif rel < -cm:
                row["notes"].append(f"{name}/collision {100 * rel:.2f}%: less work, "
                                    "refresh the baseline to keep the gain")
        bs, ns = b["score"], r["score"]
        rel = ns / bs - 1
        row["score"] = (bs, ns, rel)
        if rel < -rm:
            row["problems"].append(f"rate/kernel {100 * rel:.1f}% (< -{100 * rm:.0f}%)")
        elif rel > rm:
            row["notes"].append(f"rate/kernel +{100 * rel:.0f}%: faster, refresh to keep it")
    for key in result:
        if key not in base["scenes"]:
            problems.append(f"scene {key} is not in the baseline")
    bk = baseline.get("kernel", {}).get("source_sha256")
    rk = {r.get("kernel", {}).get("source_sha256") for r in result.values()} - {None}
    if bk and rk and rk != {bk}:
        problems.append("the reference kernel (benchmarks/reference/kernel.c) is not the "
                        "baseline's: scores are not comparable; refresh on purpose")
    rels = [row["score"][2] for row in rows if row["score"] is not None]
    overall = None
    if rels:
        overall = math.exp(sum(math.log1p(r) for r in rels) / len(rels)) - 1
        if overall < -om:
            problems.append(f"overall rate/kernel (geometric mean of {len(rels)} scenes) "
                            f"{100 * overall:.1f}% (< -{100 * om:.0f}%)")
    return rows, overall, problems


def _fmt(v):
    if v >= 1000:
        return f"{v:,.0f}"
    if v >= 10:
        return f"{v:.2f}"
    return f"{v:.4f}"


def table(rows, overall, result, baseline, profile, counter_margin=None, rate_margin=None,
          overall_margin=None):
    """The readable report (a list of lines)."""
    cm, rm, om = margins(baseline, counter_margin, rate_margin, overall_margin)
    lines = []
    short = {"events": "events", "cell_crossings": "crossings", "pair_checks": "pair checks"}
    lines.append(f"Work per collision, profile {profile} (deterministic; a scene fails above "
                 f"+{100 * cm:.1f}%)")
    lines.append(f"  {'scene':<24}" + "".join(f"{short[c] + ' base':>17}{'now':>10}{'change':>9}"
                                             for c in COUNTERS))
    for row in rows:
        if not row["counters"]:
            lines.append(f"  {row['scene']:<24}  --")
            continue
        cells = "".join(f"{_fmt(b):>17}{_fmt(n):>10}{100 * r:>+8.2f}%"
                        for b, n, r in (row["counters"][c] for c in COUNTERS))
        lines.append(f"  {row['scene']:<24}{cells}")
    lines.append("")
    nr = {r.get("rounds") for r in result.values()}
    lines.append(f"Score = best collisions per CPU second / best kernel checks per CPU second, "
                 f"{'/'.join(map(str, sorted(nr)))} rounds")
    lines.append(f"(a scene fails below -{100 * rm:.0f}%, the geometric mean of all scenes below "
                 f"-{100 * om:.0f}%; wall coll/s = the engine's own rate, for information)")
    lines.append(f"  {'scene':<24}{'wall coll/s':>12}{'cpu coll/s':>12}{'kernel':>9}{'score base':>12}"
                 f"{'now':>10}{'change':>9}{'rounds':>8}  verdict")
    for row in rows:
        r = result.get(row["scene"], {})
        verdict = ("FAIL: " + "; ".join(row["problems"])) if row["problems"] else "ok"
        if row["notes"]:
            verdict += "  (" + "; ".join(row["notes"]) + ")"
        if row["score"] is None:
            lines.append(f"  {row['scene']:<24}{'--':>11}  {verdict}")
            continue
        bs, ns, rel = row["score"]
        cr = r.get("cpu_rates") or [1]
        spread = max(cr) / min(cr) - 1 if min(cr) > 0 else float("nan")
        lines.append(f"  {row['scene']:<24}{r.get('best_rate', 0):>12.4g}{r.get('best_cpu_rate', 0):>12.4g}"
                     f"{r['best_kernel_rate']:>9.3g}{bs:>12.4g}{ns:>10.4g}{100 * rel:>+8.1f}%"
                     f"{100 * spread:>7.0f}%  {verdict}")
    if overall is not None:
        verdict = "FAIL" if overall < -om else "ok"
        lines.append(f"  {'all scenes (geom. mean)':<24}{'':>12}{'':>12}{'':>9}{'':>12}{'':>10}"
                     f"{100 * overall:>+8.1f}%{'':>8}  {verdict}")
    # generalized against standard, measured in the same run: information only
    pairs = []
    for p in POPULATIONS:
        g, s = result.get(f"{p}/generalized"), result.get(f"{p}/standard")
        if g and s:
            pairs.append(f"{p} {g.get('best_cpu_rate', 0) / max(s.get('best_cpu_rate', 1), 1e-300):.3g}")
    if pairs:
        lines.append("")
        lines.append("generalized / standard collisions per CPU second (same run, information only): " + ", ".join(pairs))
    builds = {json.dumps(r.get("build", {}), sort_keys=True) for r in result.values()}
    for bj in sorted(builds):
        bd = json.loads(bj)
        lines.append(f"engine measured: flags '{bd.get('flags', '?').strip()}', "
                     f"revision {bd.get('revision', '?')}, {bd.get('precision', '?')}")
    bb = baseline.get("engine_build", {})
    if bb:
        lines.append(f"baseline engine: flags '{bb.get('flags', '?').strip()}', "
                     f"revision {bb.get('revision', '?')} ({baseline.get('created', '?')})")
    loads = [r.get("machine", {}).get("loadavg_1min") for r in result.values()]
    loads = [x for x in loads if isinstance(x, (int, float))]
    if loads:
        lines.append(f"load average during the run: {min(loads):.1f} .. {max(loads):.1f} "
                     f"on {os.cpu_count()} cores")
    return lines


def machine_note():
    """CPU model and load average, for the record."""
    return {"cpu": cpu_info()["model"], "cores": os.cpu_count(), "loadavg_1min": load_average()}


def which_python():
    venv = ROOT / ".venv" / "bin" / "python"
    return str(venv) if venv.exists() else shutil.which("python3")


# ---- the speed table's states and runs (benchmarks/speed_table.py, benchmarks/ab.py) ----

def _sh(cmd, **kw):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit(f"{pathlib.Path(sys.argv[0]).stem}: {' '.join(map(str, cmd))} failed ({p.returncode}):\n{p.stderr}")
    return p


def speed_state(engine, work, population, n=None):
    """The seed-1 state of a built-in population, or of `population` grown to n disks."""
    name = population if n is None else f"{population}-{n}"
    out = work / f"{name}.xyz"
    if out.exists():
        return out
    spec = population
    if n is not None:
        spec = work / f"{name}.pop"
        _sh([sys.executable, ROOT / "workflows" / "scripts" / "population_file.py", "--engine", engine,
             "--like", population, "--n", n, "--name", name, "--out", spec])
    _sh([engine, "generate", "--population", spec, "--seed", 1, "--out", out, "--quiet"], timeout=1800)
    return out


def add_scene_options(ap, n=None, collisions=2000000, repeats=5, repeats_help="rounds"):
    """The options of a script that runs engines on one speed-table scene (benchmarks/ab.py,
    benchmarks/phases.py): --population, --n, --args, --collisions, --repeats, --work, with
    the script's defaults."""
    ap.add_argument("--population", default="mono", help="a built-in population (hdmd generate --population)")
    ap.add_argument("--n", type=int, default=n,
                    help="grow the population to n disks at the same density (N-scaling)"
                    + (f"; default {n}" if n else ""))
    ap.add_argument("--args", default="--method generalized --scale 1", help="the `hdmd run` options")
    ap.add_argument("--collisions", type=int, default=collisions,
                    help=f"collisions measured a run, after the warm-up of N + 1 (default {collisions})")
    ap.add_argument("--repeats", type=int, default=repeats, help=f"{repeats_help} (default {repeats})")
    ap.add_argument("--work", default=str(ROOT / "results" / "bench" / "states"),
                    help="where the states and the runs' summaries go (default: results/bench/states)")


def speed_run(engine, path, args, collisions, n, extra, tag=""):
    """One timed run of the speed table: warmed up by n + 1 collisions, no observables; its summary.
    Runs at the same time on one state need their own `tag` (the summary's file name)."""
    summ = path.with_suffix(f".summary{tag}.json")
    _sh([engine, "run", "--state", path, *args, *extra, "--collisions", collisions, "--warmup", n + 1,
         "--observe", "none", "--summary", summ, "--quiet"], timeout=3600)
    with open(summ) as f:
        return json.load(f)
