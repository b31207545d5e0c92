"""A tiny, slow, independent event-driven hard-disk MD in numpy: the oracle
for the engine's collision prediction.

It shares nothing with the engine: every disk is kept at the current time,
every pair is predicted again after every event, against the nine periodic
images around the minimum image, with the textbook root and a time horizon
short enough that no image outside those nine can be reached within it (when
nothing collides within the horizon, every disk is advanced by it and the
search starts again).  O(N^2) per collision: for tens of disks.

simulate(st, ncoll) -> (times, pairs, final state) with pairs as file ids,
i < j, like the engine's event log.
"""
import numpy as np


def simulate(st, ncoll, t0=None):
    L = np.array([st["lx"], st["ly"]], dtype=np.float64)
    x = np.column_stack([np.mod(st["x"], L[0]), np.mod(st["y"], L[1])]).astype(np.float64)
    v = np.column_stack([st["vx"], st["vy"]]).astype(np.float64)
    r = np.asarray(st["radius"], dtype=np.float64)
    m = np.asarray(st["mass"], dtype=np.float64)
    ids = np.asarray(st["id"], dtype=np.int64)
    n = len(r)
    I, J = np.triu_indices(n, 1)
    sig = r[I] + r[J]
    images = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=np.float64) * L
    t = float(st.get("time", 0.0)) if t0 is None else t0
    times, pairs = [], []
    while len(times) < ncoll:
        dr = x[J] - x[I]
        dr -= L * np.round(dr / L)
        dv = v[J] - v[I]
        a = np.einsum("ij,ij->i", dv, dv)
        vrel = np.sqrt(a.max()) if len(a) else 0.0
        # within this horizon only the 3x3 images around the minimum image
        # can be reached (others start >= 1.5 L - ... away)
        horizon = (1.5 * L.min() - 2 * r.max()) / max(vrel, 1e-300) * 0.5
        best_t = np.full(len(I), np.inf)
        best_k = np.zeros(len(I), dtype=np.int64)
        for k, img in enumerate(images):
            d = dr + img
            b = np.einsum("ij,ij->i", d, dv)
            c = np.einsum("ij,ij->i", d, d) - sig * sig
            disc = b * b - a * c
            ok = (b < 0) & (disc >= 0)
            tt = np.full(len(I), np.inf)
            with np.errstate(invalid="ignore", divide="ignore"):
                tt[ok] = (-b[ok] - np.sqrt(disc[ok])) / a[ok]
            tt[ok & (c <= 0)] = 0.0
            tt = np.maximum(tt, 0.0)
            better = tt < best_t
            best_t[better] = tt[better]
            best_k[better] = k
        q = int(np.argmin(best_t)) if len(best_t) else 0
        dt = best_t[q] if len(best_t) else np.inf
        if not dt <= horizon:
            if not np.isfinite(horizon):
                raise RuntimeError("refmd: nothing moves")
            x = np.mod(x + v * horizon, L)
            t += horizon
            continue
        x = x + v * dt
        t += dt
        i, j = I[q], J[q]
        d = x[j] - x[i]
        d -= L * np.round(d / L)
        dvv = v[j] - v[i]
        f = 2.0 * (d @ dvv) / ((m[i] + m[j]) * (d @ d))
        v[i] += m[j] * f * d
        v[j] -= m[i] * f * d
        x = np.mod(x, L)
        times.append(t)
        a_, b_ = ids[i], ids[j]
        pairs.append((min(a_, b_), max(a_, b_)))
    out = dict(st)
    out.update(x=x[:, 0].copy(), y=x[:, 1].copy(), vx=v[:, 0].copy(), vy=v[:, 1].copy(), time=t)
    return np.array(times), np.array(pairs, dtype=np.int64).reshape(-1, 2), out
