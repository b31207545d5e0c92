#!/usr/bin/env python3
"""timed.py --label TEXT --log FILE -- COMMAND...

Run COMMAND with its output in FILE (its progress lines also on the console), then print
one line "TEXT: done in X s" (or the log's tail and COMMAND's exit status when it fails)."""
import argparse
import sys
import time

from hdmdpy.common import run_logged


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    if "--" not in argv:
        print("usage: timed.py --label TEXT --log FILE -- COMMAND...", file=sys.stderr)
        return 2
    k = argv.index("--")
    ap = argparse.ArgumentParser()
    ap.add_argument("--label", required=True)
    ap.add_argument("--log", required=True)
    a = ap.parse_args(argv[:k])
    cmd = argv[k + 1:]
    if not cmd:
        print("timed.py: no command after --", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    rc = run_logged(cmd, a.log, f"[{a.label}]")
    dt = time.monotonic() - t0
    if rc != 0:
        with open(a.log) as f:
            tail = f.read()[-3000:]
        print(f"[{a.label}] failed (exit {rc}) after {dt:.1f} s; log {a.log}:\n{tail}", file=sys.stderr)
        return rc
    print(f"[{a.label}] done in {dt:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
