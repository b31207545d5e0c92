"""Small helpers shared by the workflow scripts, the benchmarks and the tests: the one
atomic writer (text, JSON, figures), input errors, number formatting."""
import json
import math
import os
import sys
import tempfile


class InputError(Exception):
    """Bad input to a workflow script: the message names the field and the value."""


def die(msg, code=2):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(code)


def atomic_write_text(path, text):
    """Write text to PATH.tmp-XXXX in the same folder, then rename over PATH."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_json(path, obj):
    """JSON through atomic_write_text.  NaN and infinities are written as null (JSON has
    neither; Python's `NaN` would make the file unreadable to other tools)."""
    text = json.dumps(json_clean(obj), indent=2, allow_nan=False)
    atomic_write_text(path, text + "\n")


def json_clean(o):
    """o with numpy scalars as Python numbers and non-finite floats as None."""
    if isinstance(o, dict):
        return {k: json_clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [json_clean(v) for v in o]
    if type(o).__module__ == "numpy" and getattr(o, "ndim", 1) == 0:
        o = o.item()  # numpy scalar -> int, float or bool
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def atomic_save_figure(fig, path, **kw):
    """matplotlib savefig through a temporary file (same folder, same suffix)."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    root, ext = os.path.splitext(path)
    tmp = f"{root}.tmp{os.getpid()}{ext}"
    try:
        fig.savefig(tmp, **kw)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not valid JSON ({e})") from None


def si(x, digits=3):
    """1234567 -> '1.23 M'."""
    if x is None:
        return "n/a"
    for div, suf in ((1e9, " G"), (1e6, " M"), (1e3, " k")):
        if abs(x) >= div:
            return f"{x / div:.{digits}g}{suf}"
    return f"{x:.{digits}g}"


def round_sig(x, sig=2):
    """Round to `sig` significant digits (for collision counts)."""
    if x <= 0:
        return 0
    from math import floor, log10

    p = sig - 1 - int(floor(log10(x)))
    return int(round(x, p)) if p < 0 else int(round(x))


def state_count(path):
    """Number of disks: line 1 of an extended XYZ file."""
    try:
        with open(path) as f:
            first = f.readline()
        return int(first.strip())
    except (OSError, ValueError) as e:
        raise InputError(f"state file {path}: cannot read the number of disks ({e})") from None


# The engine's progress lines (`hdmd run --progress`, `hdmd generate --progress`): copied
# to the console as well as the log, so a long run shows how far it is.
PROGRESS_PREFIXES = ("hdmd run: ", "generate: compression step")


def run_logged(cmd, log_path, label, append=False):
    """Run cmd with stdout and stderr in log_path (a `$ command` line first; append: after
    what the log holds); the engine's progress lines also go to our stderr, prefixed with
    label.  SIGTERM and SIGINT (a job's end, Ctrl-C) are passed on to cmd, which may then
    stop cleanly (a checkpointed engine run: exit 3), and waited for.  Returns the exit
    status (127 when cmd cannot be started)."""
    import shlex
    import signal
    import subprocess

    os.makedirs(os.path.dirname(os.path.abspath(log_path)), exist_ok=True)
    with open(log_path, "a" if append else "w") as log:
        log.write("$ " + shlex.join(cmd) + "\n")
        log.flush()
        try:
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                    text=True, bufsize=1)
        except OSError as e:
            log.write(f"cannot run: {e}\n")
            return 127
        old = {sig: signal.signal(sig, lambda sig, _frame: proc.send_signal(sig))
               for sig in (signal.SIGTERM, signal.SIGINT)}
        try:
            with proc.stdout:
                for line in proc.stdout:
                    log.write(line)
                    if line.startswith(PROGRESS_PREFIXES):
                        log.flush()
                        print(f"{label} {line.rstrip()}", file=sys.stderr, flush=True)
            return proc.wait()
        finally:
            for sig, h in old.items():
                signal.signal(sig, h)
