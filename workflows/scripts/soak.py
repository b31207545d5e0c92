#!/usr/bin/env python3
"""A soak run: one long `hdmd run`, cut into segments at its checkpoints, with
the physics checks at every checkpoint (docs/SOAK.md).

The run goes to --collisions in segments of --checkpoint-every collisions:
each segment is one engine process that resumes the checkpoint (the first
starts from --state), stops at the next multiple (--stop-after, exit 3) and
writes the checkpoint and a summary with the independent overlap grid's
max_overlap (engine/check/grid.c), the kinetic energy and its drift since the
start, and the momentum.  Every checkpoint is therefore also a resume, and a
killed soak is continued where its last checkpoint was (the rows found so far
are kept in CHECKPOINT.rows.jsonl beside it).

The job fails (exit 1) at the first checkpoint with an overlap deeper than
--max-overlap or an energy drift beyond --max-drift; the rows file and the
checkpoint stay for inspection.  At the end --out gets every row and the
worst values; --table FILE... OUT.csv instead collects soak outputs into one
CSV.
"""
import argparse
import csv
import io
import json
import os
import shlex
import subprocess
import sys

from hdmdpy.common import InputError, atomic_write_json, atomic_write_text, die, read_json

ROW_KEYS = ("run_collisions", "time", "max_overlap", "energy_drift_rel", "kinetic_energy", "momentum",
            "segment_seconds")


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine")
    ap.add_argument("--state")
    ap.add_argument("--method", default="generalized")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--collisions", type=int)
    ap.add_argument("--checkpoint-every", type=int)
    ap.add_argument("--checkpoint")
    ap.add_argument("--max-overlap", type=float, default=1e-9)
    ap.add_argument("--max-drift", type=float, default=1e-8)
    ap.add_argument("--population", default="")
    ap.add_argument("--out")
    ap.add_argument("--log")
    ap.add_argument("--table", nargs="+", metavar="FILE", help="soak outputs, then the CSV to write")
    a = ap.parse_args(argv)
    if a.table:
        if len(a.table) < 2:
            raise InputError("--table: give the soak outputs and then the CSV to write")
        return a
    for k in ("engine", "state", "collisions", "checkpoint_every", "checkpoint", "out", "log"):
        if getattr(a, k) is None:
            raise InputError(f"--{k.replace('_', '-')} is required")
    if a.collisions < 1:
        raise InputError(f"--collisions: '{a.collisions}' must be >= 1")
    if a.checkpoint_every < 1:
        raise InputError(f"--checkpoint-every: '{a.checkpoint_every}' must be >= 1")
    return a


def table(files, out):
    rows = []
    for f in files:
        s = read_json(f)
        rows.append({"population": s["population"], "n": s["n"], "method": s["method"], "scale": s["scale"],
                     "collisions": s["collisions"], "checkpoints": len(s["rows"]),
                     "worst_max_overlap": s["worst_max_overlap"],
                     "worst_abs_energy_drift_rel": s["worst_abs_energy_drift_rel"],
                     "final_energy_drift_rel": s["final"]["energy_drift_rel"],
                     "momentum_final": " ".join(f"{p:.3g}" for p in s["final"]["momentum_final"]),
                     "cpu_seconds": s["cpu_seconds"], "passed": s["passed"]})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(out, buf.getvalue())
    total = sum(r["collisions"] for r in rows)
    print(f"[soak] {len(rows)} rows, {total:.3g} collisions: worst overlap "
          f"{max(r['worst_max_overlap'] for r in rows):.3g}, worst |drift| "
          f"{max(r['worst_abs_energy_drift_rel'] for r in rows):.3g} -> {out}")
    return 0


def check(row, a):
    bad = []
    if not (isinstance(row["max_overlap"], (int, float)) and row["max_overlap"] <= a.max_overlap):
        bad.append(f"max_overlap = {row['max_overlap']} > {a.max_overlap:g}")
    d = row["energy_drift_rel"]
    if not (isinstance(d, (int, float)) and abs(d) <= a.max_drift):
        bad.append(f"energy_drift_rel = {d} beyond {a.max_drift:g}")
    return bad


def main(argv=None):
    try:
        a = parse(argv if argv is not None else sys.argv[1:])
    except InputError as e:
        die(str(e))
    if a.table:
        return table(a.table[:-1], a.table[-1])
    rows_path = a.checkpoint + ".rows.jsonl"
    seg_summary = a.checkpoint + ".segment.json"
    os.makedirs(os.path.dirname(os.path.abspath(a.checkpoint)), exist_ok=True)
    os.makedirs(os.path.dirname(os.path.abspath(a.log)), exist_ok=True)
    rows = []
    if os.path.exists(a.checkpoint) and os.path.exists(rows_path):   # a killed soak: go on
        with open(rows_path) as f:
            rows = [json.loads(line) for line in f if line.strip()]
    else:
        for p in (a.checkpoint, rows_path):
            if os.path.exists(p):
                os.unlink(p)
    done = rows[-1]["run_collisions"] if rows else 0
    cpu = sum(r["segment_seconds"] for r in rows)
    with open(a.log, "a") as log:
        while True:
            nxt = (done // a.checkpoint_every + 1) * a.checkpoint_every
            if os.path.exists(a.checkpoint):
                cmd = [a.engine, "run", "--resume", a.checkpoint]
            else:
                cmd = [a.engine, "run", "--state", a.state, "--method", a.method, "--scale", f"{a.scale:g}",
                       "--collisions", str(a.collisions), "--warmup", "0", "--observe", "pressure",
                       "--checkpoint", a.checkpoint]
            cmd += ["--summary", seg_summary, "--quiet"]
            if nxt < a.collisions:
                cmd += ["--stop-after", str(nxt)]
            log.write("$ " + shlex.join(cmd) + "\n")
            log.flush()
            t0 = os.times()
            proc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT)
            t1 = os.times()
            seconds = (t1.children_user - t0.children_user) + (t1.children_system - t0.children_system)
            if proc.returncode not in (0, 3):
                print(f"[soak] {a.population}: engine failed (exit {proc.returncode}); log {a.log}", file=sys.stderr)
                return 1
            s = read_json(seg_summary)
            os.unlink(seg_summary)
            if proc.returncode == 0:   # the run completed: its full summary
                row = {"run_collisions": s["collisions"], "time": s["time_final"], "max_overlap": s["max_overlap"],
                       "energy_drift_rel": s["energy_drift_rel"], "kinetic_energy": s["kinetic_energy_final"],
                       "momentum": s["momentum_final"], "segment_seconds": seconds}
            else:
                row = {k: s.get(k) for k in ROW_KEYS}
                row["segment_seconds"] = seconds
            rows.append(row)
            with open(rows_path, "a") as f:
                f.write(json.dumps(row) + "\n")
            cpu += seconds
            bad = check(row, a)
            print(f"[soak] {a.population}: {row['run_collisions']:.4g} collisions, max overlap "
                  f"{row['max_overlap']:.3g}, energy drift {row['energy_drift_rel']:.3g}", flush=True)
            if bad:
                print(f"[soak] {a.population}: FAILED at {row['run_collisions']} collisions: {'; '.join(bad)} "
                      f"(rows in {rows_path}, checkpoint {a.checkpoint})", file=sys.stderr)
                return 1
            done = row["run_collisions"]
            if proc.returncode == 0:
                break
    out = {"population": a.population, "n": s["n"], "method": a.method, "scale": a.scale,
           "collisions": a.collisions, "checkpoint_every": a.checkpoint_every,
           "rows": rows, "final": s, "cpu_seconds": cpu, "passed": True,
           "worst_max_overlap": max(r["max_overlap"] for r in rows),
           "worst_abs_energy_drift_rel": max(abs(r["energy_drift_rel"]) for r in rows),
           "limits": {"max_overlap": a.max_overlap, "max_drift": a.max_drift}}
    atomic_write_json(a.out, out)
    os.unlink(rows_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
