"""The methods side by side (issue 12): which wins on which scene, by how much, and why.

Everything here is computed from results/summary.csv (aggregate.py), so the report's
conclusion is generated from the numbers, never written by hand.  Rates are the
engine's collisions per CPU-minute (`mean_per_cpu_min`), which other load on the
machine does not dilute; "why" is the work per collision the engine counts: events,
cell crossings and pair checks.
"""
import math


# the methods compared, in the report's order: (variant, label)
def method_variants(primary="dedup"):
    return [("standard", "standard"), (f"generalized-{primary}", "generalized (swept s)"),
            ("generalized-auto", "generalized (auto s)"), ("hgrid", "hgrid")]


def _finite(x):
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def _rate(r):
    """CPU-time rate, else wall-clock rate (per minute)."""
    v = r.get("mean_per_cpu_min")
    return float(v) if _finite(v) else float(r["mean_per_min"])


def setting(r):
    """A summary row's setting as (knob, value): the swept knob at its optimum, hgrid's the
    levels of the engine's recipe (it has no knob); ("", None) where there is none."""
    if r.get("variant") == "hgrid" and _finite(r.get("levels")):
        return "levels", float(r["levels"])
    knob = r.get("knob") if isinstance(r.get("knob"), str) else ""
    return knob, float(r["optimum"]) if _finite(r.get("optimum")) else None


def side_by_side(summary, primary="dedup"):
    """One entry per population (Table 1 rows first, then the scenes): every method's
    rate, knob and work per collision, the winner and its margin over the runner-up."""
    out = []
    variants = method_variants(primary)
    pops = list(dict.fromkeys(summary["population"]))
    for pop in pops:
        g = summary[summary["population"] == pop]
        entry = {"population": pop, "row": None, "methods": []}
        for variant, label in variants:
            m = g[g["variant"] == variant]
            if not len(m):
                continue
            r = m.iloc[0].to_dict()
            if _finite(r.get("row")):
                entry["row"] = int(r["row"])
            knob, value = setting(r)
            entry["methods"].append({
                "variant": variant, "label": label, "rate": _rate(r),
                "knob": knob, "value": value,
                "events": float(r["events_per_collision"]),
                "crossings": float(r["crossings_per_collision"]),
                "pair_checks": float(r["pair_checks_per_collision"]),
                "area_fraction": float(r["area_fraction"]),
                # the repeats' relative spread (of the wall-clock rate: the one summary.csv
                # keeps a spread of), NaN where there is none
                "spread": float(r["rel_sd"]) if _finite(r.get("rel_sd")) else float("nan"),
            })
        if not entry["methods"]:
            continue
        ranked = sorted(entry["methods"], key=lambda x: -x["rate"])
        entry["winner"] = ranked[0]
        entry["runner_up"] = ranked[1] if len(ranked) > 1 else None
        entry["margin"] = ranked[0]["rate"] / ranked[1]["rate"] if len(ranked) > 1 else float("nan")
        best = ranked[0]["rate"]
        for x in entry["methods"]:
            x["of_best"] = x["rate"] / best
        by = {x["variant"]: x for x in entry["methods"]}
        swept, auto = by.get(f"generalized-{primary}"), by.get("generalized-auto")
        entry["auto_over_swept"] = auto["rate"] / swept["rate"] if auto and swept else float("nan")
        out.append(entry)
    out.sort(key=lambda e: (e["row"] is None, e["row"] or 0, e["population"]))
    return out


def _why(w, r):
    """The work per collision that differs by more than 10 % between the winner w and the
    runner-up r, in words ("fewer pair checks (6.8 against 13.7 per collision)")."""
    parts = []
    for key, name in (("pair_checks", "pair checks"), ("events", "events"), ("crossings", "crossings")):
        a, b = w[key], r[key]
        if b > 0 and (a / b < 0.9 or a / b > 1.1):
            parts.append(f"{'fewer' if a < b else 'more'} {name} ({a:.3g} against {b:.3g} per collision)")
    return ", ".join(parts) if parts else "about the same work per collision (the difference is in the cost of each step)"


def conclusion(summary, primary="dedup"):
    """Sentences computed from the numbers: per population the winner, its margin and
    why; then how often each method wins and how close auto comes to the sweep."""
    entries = side_by_side(summary, primary)
    lines = []
    wins = {}
    for e in entries:
        w, r = e["winner"], e["runner_up"]
        name = f"row {e['row']} ({e['population']})" if e["row"] else e["population"]
        wins.setdefault(w["label"], []).append(name)
        if r is None:
            lines.append(f"{name}: only {w['label']} ran ({w['rate'] / 1e6:.3g} M collisions per CPU-minute).")
            continue
        knob = f" at {w['knob']} = {w['value']:.3g}" if w["knob"] and w["value"] else ""
        spread = max((x for x in (w["spread"], r["spread"]) if _finite(x)), default=float("nan"))
        close = (f" (a margin within the repeats' spread of {100 * spread:.2g} %: not a clear winner)"
                 if _finite(spread) and e["margin"] - 1 < spread else "")
        lines.append(f"{name} (area fraction {w['area_fraction']:.3g}): {w['label']}{knob} wins, "
                     f"{e['margin']:.2f}x the runner-up {r['label']}{close} "
                     f"({w['rate'] / 1e6:.3g} against {r['rate'] / 1e6:.3g} M/CPU-min): {_why(w, r)}.")
    summary_lines = []
    for label, where in wins.items():
        summary_lines.append(f"{label} is fastest on {len(where)} of {len(entries)} scenes ({', '.join(where)}).")
    ratios = [(e["population"], e["auto_over_swept"]) for e in entries if _finite(e["auto_over_swept"])]
    if ratios:
        lo = min(ratios, key=lambda x: x[1])
        within = sum(1 for _, q in ratios if q >= 0.9)
        summary_lines.append(
            f"The cost model's scale (generalized-auto) reaches {within} of {len(ratios)} times within 10 % "
            f"of the swept optimum's rate; its worst is {lo[0]} at {lo[1]:.2f} of the swept rate.")
    return summary_lines + lines
