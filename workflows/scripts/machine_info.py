#!/usr/bin/env python3
"""Record the machine beside the numbers: CPU, cores, memory, OS, compiler, Python
packages, the engine's `version` output and the repository revision."""
import argparse
import os
import platform
import subprocess
import sys
from importlib import metadata

from hdmdpy.common import atomic_write_json
from hdmdpy.machine import cpu_info


def _run(cmd, cwd=None):
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=30, cwd=cwd)
        return p.stdout.strip() if p.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired):
        return None


def mem_total_bytes():
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def os_release():
    try:
        with open("/etc/os-release") as f:
            kv = dict(line.rstrip("\n").split("=", 1) for line in f if "=" in line)
        return kv.get("PRETTY_NAME", "").strip('"')
    except OSError:
        return platform.platform()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--engine", required=True)
    ap.add_argument("--repo", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    pkgs = {}
    for name in ("snakemake", "snakemake-executor-plugin-slurm", "pandas", "numpy", "scipy",
                 "matplotlib", "pytest", "jsonschema", "Jinja2"):
        try:
            pkgs[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pkgs[name] = None
    rev = _run(["git", "rev-parse", "HEAD"], cwd=a.repo)
    dirty = _run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=a.repo)
    info = {
        "hostname": platform.node(),
        "cpu": cpu_info(),
        "memory_bytes": mem_total_bytes(),
        "os": os_release(),
        "kernel": platform.release(),
        "python": platform.python_version(),
        "packages": pkgs,
        "cc": (_run(["cc", "--version"]) or "").splitlines()[0:1],
        "engine_version": _run([a.engine, "version"]),
        "repo_revision": rev,
        "repo_dirty": bool(dirty) if dirty is not None else None,
        "slurm_job_id": os.environ.get("SLURM_JOB_ID"),
    }
    info["cc"] = info["cc"][0] if info["cc"] else None
    atomic_write_json(a.out, info)
    print(f"[machine] {info['cpu']['model']}, {info['cpu']['logical_cores']} cores, "
          f"{info['os']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
