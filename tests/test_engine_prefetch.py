"""The prefetches the look-ahead's source asks for are in the binary.

A prefetch changes no state, and gcc knows it: a static function made of loads
and `__builtin_prefetch` alone is free of side effects to gcc, so a call to it
whose result is unused is dead code and goes (cddce, before the inliner could
keep it).  The calls to `prefetch_soon`, `prefetch_partner` and
`hdmd_queue_prefetch_neighbours` went that way unseen from the commits that wrote
them (27e6142, daedcf6, f961da9) to issue 9's seventeenth pass, which found them
missing by counting the binary's prefetch instructions; such helpers are now
`always_inline` (engine/dynamics/events.c, engine/queue/queue.h).  The event logs
cannot see a missing prefetch (same bits), and a benchmark sees it only as a
few per cent of noise, so this test counts the prefetch instructions in the
functions that issue them (objdump, binutils: gcc's own dependency).  The
bounds are the prefetch statements each function reaches in the source (gcc may
unroll a loop and issue more); a change that adds or drops prefetches changes
them here, on purpose.
"""
import re
import shutil
import subprocess
from collections import Counter

# function -> the least number of prefetch instructions its source asks for
EXPECTED = {
    # a coming collision's partner: its records (2), its block's rows (prefetch_block_rows, 6);
    # the event after next's block rows (prefetch_rows: 6, and 1 at the grid's edges),
    # the bodies and records of the next event's inline disks (2), its partner's
    # records and node (prefetch_partner, 3), a walked disk's records (prefetch_walked, 3)
    "lookahead_deep": 23,
    # the next event's three cell rows (3), a walked disk's records (3)
    "lookahead": 6,
    # the partner's list neighbours before its update (hdmd_queue_prefetch_neighbours, 2),
    # the list head of a crossing's and a collision's new event (hdmd_queue_prefetch, 3)
    "hdmd_sim_run": 5,
    # a held-back link's list head (calendar.c pend_push)
    "hdmd_queue_update": 1,
}


def prefetches_by_function(exe):
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(exe)], capture_output=True, text=True,
                         check=True).stdout
    counts, fn = Counter(), None
    for ln in out.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", ln)
        if m:
            fn = m.group(1)
        elif fn and re.search(r"\tprefetch\w*\s", ln):
            counts[fn] += 1
    return counts


def test_the_look_aheads_prefetches_are_in_the_binary(hdmd):
    assert shutil.which("objdump"), "objdump (binutils, which gcc depends on) is not on PATH"
    got = prefetches_by_function(hdmd)
    short = {fn: (got.get(fn, 0), want) for fn, want in EXPECTED.items() if got.get(fn, 0) < want}
    assert not short, (f"prefetch instructions missing from {hdmd} (function: found, the source asks for): "
                       f"{short}; a helper made of prefetches alone must be always_inline, or gcc deletes its "
                       f"calls (this file's docstring)")
