#!/usr/bin/env python3
"""Compare one setting's event log with the reference's (both from the same start state).

A collision of the test run *matches* a reference collision when it is the same pair
(file ids) at a time within tol = tol_tau * tau, tau = N T / (2 C) the reference's mean
free time per disk.  Reported (JSON):

  identical_prefix   leading collisions with the same pairs in the same order
  agree_collisions   reference collisions before the first one with no match: how long the
                     two histories stay physically the same (`agree_censored`: no mismatch
                     within the window; the number is then a lower bound)
  out_of_order       matched collisions before that point that the test run processed in
                     another order (near-simultaneous independent collisions swapped)
  diverged_at        first reference collision from which fewer than half of the next
                     `window` collisions match: the histories have parted (chaos)
  missed, extra      unmatched reference / test collisions before `diverged_at`: isolated
                     misses (an algorithm that skips a collision) as opposed to divergence
  dt_max_agree       largest |t_test - t_ref| over the agreeing prefix
  dt_before_mismatch largest |dt| over the 50 matches before the first mismatch: tiny for
                     a genuine miss, near tol for chaotic growth of rounding differences
"""
import argparse
import bisect
import math
import sys
from collections import defaultdict

from hdmdpy.common import atomic_write_json, read_json
from hdmdpy.formats import read_events


def compare(ref, test, tol, window):
    rt, ri, rj = ref
    tt, ti, tj = test
    nr, nt = len(rt), len(tt)
    out = {"ref_collisions": nr, "test_collisions": nt, "tol": tol}
    k = 0
    m = min(nr, nt)
    while k < m and ri[k] == ti[k] and rj[k] == tj[k]:
        k += 1
    out["identical_prefix"] = k
    out["identical_censored"] = k == m
    out["identical_prefix_bitwise"] = next(
        (q for q in range(m) if not (ri[q] == ti[q] and rj[q] == tj[q] and rt[q] == tt[q])), m)
    if nr == 0 or nt == 0:
        out.update(agree_collisions=0, agree_censored=False, out_of_order=0, diverged_at=0,
                   missed=0, extra=0, dt_max_agree=None, dt_before_mismatch=None, considered=0)
        return out
    tmax = min(rt[-1], tt[-1])
    by_pair = defaultdict(list)
    for q in range(nt):
        by_pair[(ti[q], tj[q])].append(q)
    used = bytearray(nt)
    match = []
    dts = []
    considered = bisect.bisect_right(rt, tmax)
    for q in range(considered):
        best, bdt = -1, math.inf
        for c in by_pair.get((ri[q], rj[q]), ()):
            if used[c]:
                continue
            d = abs(tt[c] - rt[q])
            if d < bdt:
                best, bdt = c, d
        if best >= 0 and bdt <= tol:
            used[best] = 1
            match.append(best)
            dts.append(bdt)
        else:
            match.append(-1)
            dts.append(math.nan)
    out["considered"] = considered
    agree = next((q for q in range(considered) if match[q] < 0), considered)
    out["agree_collisions"] = agree
    out["agree_censored"] = agree == considered
    out["agree_time"] = rt[agree] if agree < considered else rt[considered - 1]
    ooo, hi = 0, -1
    for q in range(agree):
        if match[q] < hi:
            ooo += 1
        hi = max(hi, match[q])
    out["out_of_order"] = ooo
    out["dt_max_agree"] = max(dts[:agree]) if agree else 0.0
    last = [d for d in dts[max(0, agree - 50):agree]]
    out["dt_before_mismatch"] = max(last) if last else None
    # divergence: the first q from which fewer than half of the next `window` match
    good = [1 if x >= 0 else 0 for x in match]
    pref = [0]
    for g in good:
        pref.append(pref[-1] + g)
    div = considered
    for q in range(agree, considered):
        hi_q = min(considered, q + window)
        if hi_q - q < window and q > agree:
            break  # not enough left to judge
        if (pref[hi_q] - pref[q]) * 2 < (hi_q - q):
            div = q
            break
    out["diverged_at"] = div
    out["diverged_censored"] = div == considered
    out["missed"] = div - (pref[div] - pref[0])
    t_div = rt[div] if div < considered else tmax
    n_test_before = bisect.bisect_left(tt, t_div)
    out["extra"] = sum(1 for q in range(n_test_before) if not used[q])
    return out


def event_lists(path):
    """An event log as lists (times, i, j): compare() indexes them element by element."""
    t, p = read_events(path)
    return t.tolist(), p[:, 0].tolist(), p[:, 1].tolist()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ref", required=True)
    ap.add_argument("--ref-summary", required=True)
    ap.add_argument("--test", required=True)
    ap.add_argument("--test-summary", required=True)
    ap.add_argument("--tol-tau", type=float, default=1e-3)
    ap.add_argument("--window", type=int, default=100)
    ap.add_argument("--reference-is-test", action="store_true",
                    help="(allpairs check) compare only over the shorter log's length")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    rs, ts = read_json(a.ref_summary), read_json(a.test_summary)
    out = {"ref_failed": bool(rs.get("failed")), "test_failed": bool(ts.get("failed")),
           "test_error": ts.get("error")}
    if rs.get("failed"):
        out["error"] = f"the reference run failed: {rs.get('error')}"
        atomic_write_json(a.out, out)
        return 0
    tau = rs["n"] * rs["sim_time"] / (2.0 * rs["collisions"]) if rs.get("collisions") else math.nan
    ref, test = event_lists(a.ref), event_lists(a.test)
    if a.reference_is_test:
        m = min(len(ref[0]), len(test[0]))
        ref = tuple(x[:m] for x in ref)
        test = tuple(x[:m] for x in test)
    out["tau"] = tau
    out["tol_tau"] = a.tol_tau
    out.update(compare(ref, test, a.tol_tau * tau, a.window))
    atomic_write_json(a.out, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
