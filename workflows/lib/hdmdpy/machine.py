"""What the machine is: the one /proc/cpuinfo parser and the load average."""
import math
import os
import platform


def cpu_info():
    """model, mhz, logical and usable cores, avx2/avx512f of the first CPU in /proc/cpuinfo
    (platform's answer when there is no /proc/cpuinfo)."""
    model, mhz, flags = None, None, ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                k, _, v = line.partition(":")
                k, v = k.strip(), v.strip()
                if k == "model name" and model is None:
                    model = v
                elif k == "cpu MHz" and mhz is None:
                    mhz = float(v)
                elif k == "flags" and not flags:
                    flags = v
    except OSError:
        pass
    return {
        "model": model or platform.processor() or platform.machine() or "unknown CPU",
        "mhz": mhz,
        "logical_cores": os.cpu_count(),
        "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "avx2": "avx2" in flags.split(),
        "avx512f": "avx512f" in flags.split(),
    }


def load_average():
    """The 1-minute load average, NaN where the system has none."""
    try:
        return os.getloadavg()[0]
    except OSError:
        return math.nan
