#!/usr/bin/env python3
"""Run `hdmd run` for the trade-off study and keep its summary, or record its failure.

usage: tradeoff_run.py --engine E --summary OUT --log LOG [options] -- run ENGINE_ARGS...

The engine writes its JSON summary (docs/INTERFACE.md); this wrapper adds the setting
(`setting`), the command line, `failed: false` and renames the result onto --summary.  A
setting the engine refuses or that breaks down (exit status non-zero: NaN, endless
zero-time loop, ...) is a result too: the summary then says `failed: true` with the
engine's last message, and every file named by --needs is created empty (a header-only
event log) so that the study goes on and reports it.
"""
import argparse
import glob
import json
import math
import os
import shlex
import subprocess
import sys
import time

from hdmdpy.common import atomic_write_json


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        sys.exit("error: give the engine's arguments after --")
    k = argv.index("--")
    own, engine_args = argv[:k], argv[k + 1:]
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 allow_abbrev=False)
    ap.add_argument("--engine", required=True)
    ap.add_argument("--summary", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--setting", default="{}", help="JSON object recorded as `setting`")
    ap.add_argument("--needs", action="append", default=[], help="file to create (empty event log) on failure")
    ap.add_argument("--remove-prefix", help="delete PREFIX* after the run (observable files)")
    ap.add_argument("--observe-every-per-disk", type=float,
                    help="--observe-every = ceil(x * n), n read from the --state file")
    ap.add_argument("--warmup-per-disk", type=float,
                    help="--warmup = ceil(x * n) + 1 collisions, n read from the --state file")
    a = ap.parse_args(own)
    setting = json.loads(a.setting)
    if a.observe_every_per_disk or a.warmup_per_disk:
        state = engine_args[engine_args.index("--state") + 1]
        with open(state) as f:
            n = int(f.readline())
        if a.observe_every_per_disk:
            engine_args += ["--observe-every", str(max(1, math.ceil(a.observe_every_per_disk * n)))]
        if a.warmup_per_disk:
            engine_args += ["--warmup", str(math.ceil(a.warmup_per_disk * n) + 1)]
    engine_summary = a.summary + ".engine.json"
    cmd = [a.engine, *engine_args, "--summary", engine_summary, "--quiet"]
    os.makedirs(os.path.dirname(os.path.abspath(a.log)), exist_ok=True)
    t0 = time.monotonic()
    with open(a.log, "w") as log:
        log.write("$ " + " ".join(map(shlex.quote, cmd)) + "\n")
        log.flush()
        proc = subprocess.run(cmd, stdout=log, stderr=subprocess.PIPE, text=True)
        log.write(proc.stderr)
    wall = time.monotonic() - t0
    if a.remove_prefix:
        for p in glob.glob(glob.escape(a.remove_prefix) + "*"):
            os.unlink(p)
    if proc.returncode == 0:
        with open(engine_summary) as f:
            out = json.load(f)
        os.unlink(engine_summary)
        out.update(failed=False, error=None)
    else:
        lines = [l for l in proc.stderr.splitlines() if l.strip()]
        out = {"failed": True, "exit_status": proc.returncode,
               "error": lines[-1] if lines else f"exit status {proc.returncode}"}
        for p in a.needs:
            with open(p, "w") as f:
                f.write("time,i,j\n")
        print(f"[tradeoff] {setting.get('name', '?')}: engine failed ({proc.returncode}): {out['error']}",
              file=sys.stderr)
    out["setting"] = setting
    out["command"] = " ".join(map(shlex.quote, cmd))
    out["process_wall_seconds"] = wall
    atomic_write_json(a.summary, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
