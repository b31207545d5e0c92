#!/usr/bin/env python3
"""Render report/index.html (self-contained: figures inlined) and report/index.md
(figures copied to report/figures/) from the result tables, with the Jinja2
templates under report/templates/.

    render_report.py --templates DIR --machine M --geometry G ... --out-html H --out-md MD
    render_report.py tradeoff --templates DIR --table T ... (the trade-off study's
        report/tradeoff.md and .html, figures in report/tradeoff/; hdmdpy.tradeoff)"""
import argparse
import base64
import datetime
import math
import os
import shutil
import subprocess
import sys

import jinja2
import markdown
import pandas as pd

from hdmdpy.common import InputError, atomic_write_text, die, read_json
from hdmdpy.methods import conclusion, setting, side_by_side
from hdmdpy.table1 import ROW_NAME

ROW_AREA_FRACTION = {1: 0.159, 2: 0.200, 3: 0.266, 4: 0.865, 5: 0.213}  # REPLICATION.md sec. 2


def finite(x):
    try:
        return x is not None and not isinstance(x, (str, bool)) and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def f_mega(x, digits=4):
    return f"{x / 1e6:.{digits}g}" if finite(x) else "–"


def f_pm(mean, sd, scale=1e6, digits=4):
    if not finite(mean):
        return "–"
    s = f"{mean / scale:.{digits}g}"
    if finite(sd):
        s += f" ± {sd / scale:.2g}"
    return s


def f_num(x, digits=3):
    return f"{x:.{digits}g}" if finite(x) else "–"


def f_pct(x):
    return f"{100 * x:.2g} %" if finite(x) else "–"


def f_bytes(b):
    if not finite(b):
        return "–"
    for div, suf in ((2**30, "GiB"), (2**20, "MiB"), (2**10, "KiB")):
        if b >= div:
            return f"{b / div:.3g} {suf}"
    return f"{b:.0f} B"


# ---- Table 1 --------------------------------------------------------------------
def table1_context(summary, paper):
    s = summary
    t1 = s[s["in_table1"].astype(bool)]
    rows = []
    for r in sorted(t1["row"].dropna().unique()):
        g = t1[t1["row"] == r]
        std = g[g["method"] == "standard"]
        gen = g[g["method"] == "generalized"]
        std = std.iloc[0] if len(std) else None
        gen = gen.iloc[0] if len(gen) else None
        pop = ROW_NAME.get(int(r), "")
        p = paper.loc[pop] if paper is not None and pop in paper.index else None
        rows.append({
            "row": int(r),
            "population": pop,
            "paper_std": f_mega(p["standard_per_min"]) if p is not None else "–",
            "paper_gen": f_mega(p["generalized_per_min"]) if p is not None else "–",
            "paper_ratio": f_num(float(p["performance_ratio"])) if p is not None else "–",
            "ours_std": f_pm(std["mean_per_min"], std["sd_per_min"]) if std is not None else "–",
            "ours_gen": f_pm(gen["mean_per_min"], gen["sd_per_min"]) if gen is not None else "–",
            "ours_ratio": f_pm(gen["ratio_to_standard"], gen["ratio_to_standard_sd"], 1, 3)
            if gen is not None else "–",
            "ratio_over_paper": f_num(gen["ratio_over_paper_ratio"]) if gen is not None else "–",
            "paper_gen_norm": f_num(gen["paper_normalised_to_row1"]) if gen is not None else "–",
            "ours_gen_norm": f_pm(gen["normalised_to_row1"], gen["normalised_to_row1_sd"], 1, 3)
            if gen is not None else "–",
            "paper_std_norm": f_num(std["paper_normalised_to_row1"]) if std is not None else "–",
            "ours_std_norm": f_pm(std["normalised_to_row1"], std["normalised_to_row1_sd"], 1, 3)
            if std is not None else "–",
            "opt_s": f_num(gen["optimum"]) if gen is not None else "–",
            "opt_f": f_num(std["optimum"]) if std is not None else "–",
            "spread_std": f_pct(std["rel_sd"]) if std is not None else "–",
            "spread_gen": f_pct(gen["rel_sd"]) if gen is not None else "–",
            "repeats": int(gen["repeats"]) if gen is not None else (int(std["repeats"]) if std is not None else 0),
            "area_fraction": f_num((gen if gen is not None else std)["area_fraction"], 4),
        })
    # every variant, with its work counters
    variants = []
    for _, r in s.iterrows():
        knob, value = setting(r)  # as the methods side by side names it (hgrid: its levels)
        variants.append({
            "row": int(r["row"]) if finite(r["row"]) else "",
            "population": r["population"], "variant": r["variant"],
            "knob": knob, "optimum": f_num(value),
            "repeats": int(r["repeats"]), "collisions": f"{int(r['collisions_per_run']):,}",
            "rate": f_pm(r["mean_per_min"], r["sd_per_min"]), "spread": f_pct(r["rel_sd"]),
            "per_sec": f_mega(r["mean_per_sec"], 3),
            "per_cpu_min": f_mega(r.get("mean_per_cpu_min"), 4),
            "ratio_cpu": f_num(r.get("ratio_to_standard_cpu"), 3),
            "checks": f_num(r["pair_checks_per_collision"]),
            "events": f_num(r["events_per_collision"]),
            "crossings": f_num(r["crossings_per_collision"]),
            "rss": f_bytes(r["peak_rss_bytes"]),
            "cells": r["cells_per_side"] if not pd.isna(r["cells_per_side"]) else "–",
        })
    # the two multiplicity policies side by side
    mult = []
    d = s[s["variant"] == "generalized-dedup"].set_index("population")
    c = s[s["variant"] == "generalized-recheck"].set_index("population")
    for pop in [p for p in d.index if p in c.index]:
        cd, cc = d.loc[pop, "pair_checks_per_collision"], c.loc[pop, "pair_checks_per_collision"]
        mult.append({
            "population": pop, "row": int(d.loc[pop, "row"]) if finite(d.loc[pop, "row"]) else "",
            "dedup": f_pm(d.loc[pop, "mean_per_min"], d.loc[pop, "sd_per_min"]),
            "recheck": f_pm(c.loc[pop, "mean_per_min"], c.loc[pop, "sd_per_min"]),
            "ratio": f_num(c.loc[pop, "mean_per_min"] / d.loc[pop, "mean_per_min"], 3),
            "ratio_cpu": f_num(c.loc[pop].get("mean_per_cpu_min", float("nan"))
                               / d.loc[pop].get("mean_per_cpu_min", float("nan")), 3),
            "checks_dedup": f_num(cd),
            "checks_recheck": f_num(cc),
            # both policies did the same work (no large disk met twice at these optima): what
            # their ratio shows is the timing's noise, not a policy's cost
            "same_work": bool(finite(cd) and finite(cc) and cd > 0 and abs(cc - cd) <= 0.01 * cd),
        })
    return rows, variants, mult


def same_work_note(mult):
    """The sentence under the multiplicity table naming the populations whose two policies did
    the same pair checks a collision (within 1 %), so that their ratio reads as the spread of
    the timing; "" when there are none."""
    same = [m for m in mult if m["same_work"]]
    if not same:
        return ""
    names = ", ".join(f"{m['population']} ({m['ratio']})" for m in same)
    return (f"Both policies did the same pair checks a collision (within 1 %) in {len(same)} of "
            f"{len(mult)} populations: {names}. There their wall-clock ratio is the spread of the "
            f"timing, not a policy's cost; it says how far the other ratios can be trusted.")


def methods_context(summary, primary):
    """The methods side by side (issue 12), formatted: one row per population and method."""
    rows = []
    for e in side_by_side(summary, primary):
        for m in e["methods"]:
            rows.append({
                "population": e["population"], "row": e["row"] or "", "method": m["label"],
                "knob": f"{m['knob']} {m['value']:.3g}" if m["knob"] and m["value"] else "–",
                "rate": f_mega(m["rate"], 4), "of_best": f_num(m["of_best"], 3),
                "winner": m is e["winner"],
                "events": f_num(m["events"]), "crossings": f_num(m["crossings"]),
                "checks": f_num(m["pair_checks"]),
                "auto_over_swept": f_num(e["auto_over_swept"], 3) if m["variant"] == "generalized-auto" else "",
            })
    return rows


def has_cpu_fractions(table1):
    """Whether the repeat runs' table says how much of a core each run got."""
    return bool(table1 is not None and len(table1) and "cpu_fraction" in table1
                and table1["cpu_fraction"].notna().any())


def shared_cores(table1):
    """How many of the repeat runs got less than 90 % of a core while timed: None when the
    table has no CPU fractions or every run had its core, else {busy, total, lowest} (the
    caveat Table 1 carries beside it and in the findings)."""
    if not has_cpu_fractions(table1):
        return None
    busy = table1[table1["cpu_fraction"] < 0.9]
    if not len(busy):
        return None
    # "mostly": more than a tenth of the runs disturbed (two timed runs at once on two cores made
    # 179 of 200 in the run of 2026-12-24); below that (TIMING=1 on a quiet VM: 4 of 200) the few
    # are named, with no advice to rerun
    return {"busy": len(busy), "total": len(table1), "lowest": f"{table1['cpu_fraction'].min():.0%}",
            "mostly": len(busy) > 0.1 * len(table1)}


def findings(summary, sweep, table1):
    """What the numbers say where they differ from the paper, or need a caveat."""
    out = []
    s = summary
    sh = shared_cores(table1)
    t1 = s[s["in_table1"].astype(bool)]
    gen = t1[(t1["method"] == "generalized") & t1["row"].notna()].set_index("population")
    for pop, r in gen.iterrows():
        q = r["ratio_over_paper_ratio"]
        if finite(q) and r["row"] != 1 and (q > 1.5 or q < 1 / 1.5):
            word = "larger" if q > 1 else "smaller"
            out.append(f"Row {int(r['row'])} ({pop}): our performance ratio "
                       f"{r['ratio_to_standard']:.3g} is {q:.2g}x the paper's "
                       f"{r['paper_ratio']:.3g} ({word}).")
    for pop, r in gen.iterrows():
        if r["row"] != 1 and finite(r["normalised_to_row1"]) and finite(r["paper_normalised_to_row1"]):
            out.append(f"Row {int(r['row'])} ({pop}), generalized: rate / row 1 = "
                       f"{r['normalised_to_row1']:.3g} (paper {r['paper_normalised_to_row1']:.3g}).")
    # the baseline too: where the standard method's rate / row 1 is off the paper's by more than
    # x1.5, the performance ratio of that row moves the other way by as much
    std = t1[(t1["method"] == "standard") & t1["row"].notna()].set_index("population")
    for pop, r in std.iterrows():
        a, b = r["normalised_to_row1"], r["paper_normalised_to_row1"]
        if r["row"] != 1 and finite(a) and finite(b) and b > 0 and (a / b > 1.5 or a / b < 1 / 1.5):
            word = "faster" if a > b else "slower"
            out.append(f"Row {int(r['row'])} ({pop}), standard: rate / row 1 = {a:.3g} against the paper's "
                       f"{b:.3g} ({a / b:.2g}x): our baseline is relatively {word} on this population "
                       f"than the paper's, which moves this row's performance ratio by the inverse factor.")
    slow = [int(r["row"]) for _, r in gen.iterrows()
            if r["row"] != 1 and finite(r["ratio_to_standard"]) and r["ratio_to_standard"] <= 1]
    if slow:
        out.append(f"The generalized method is NOT faster than the standard one in row(s) "
                   f"{', '.join(map(str, slow))}: this contradicts the paper.")
    spread = s[s["rel_sd"] > 0.01]
    if len(spread):
        top = spread.sort_values("rel_sd", ascending=False)
        named = ", ".join(f"{r['population']} {r['variant']} ({100 * r['rel_sd']:.2g} %)"
                          for _, r in top.head(5).iterrows())
        more = f"; the largest: {named}" if len(top) > 5 else f": {named}"
        # with the runs on cores of their own, what is left is the host (other tenants of a VM)
        why = ("a quieter machine (`--resources timing=1`)" if not has_cpu_fractions(table1) or (sh and sh["mostly"]) else
               "a machine without other tenants (the repeats had their cores; on a shared VM the "
               "host's other guests move the rates)")
        out.append(f"Spread above the paper's 1 % in {len(spread)} of {len(s)} variants (median "
                   f"{100 * spread['rel_sd'].median():.2g} %){more}. More collisions per repeat "
                   f"(repeats.target_seconds) or {why} narrow it.")
    if sweep is not None and len(sweep):
        edge = []
        for (pop, var), g in sweep.groupby(["population", "variant"]):
            vals = sorted(g["value"].unique())
            opt = g[g["is_optimum"].astype(bool)]["value"]
            if len(vals) > 1 and len(opt) and float(opt.iloc[0]) in (vals[0], vals[-1]):
                if var == "standard" and float(opt.iloc[0]) == 1.0:
                    continue  # the standard method's own bound: the cell cannot be smaller
                edge.append(f"{pop} {var} ({float(opt.iloc[0]):g})")
        if "failed" in sweep.columns:
            bad = sweep[sweep["failed"].fillna(False).astype(bool)]
            if len(bad):
                out.append(f"{len(bad)} sweep run(s) failed (an engine error or a failed physics check) and were left out of the "
                           "optimum choice: " + "; ".join(
                               f"{r['population']} {r['variant']} {r['knob']}={r['value']:g}: {r['error']}"
                               for _, r in bad.drop_duplicates(["population", "variant", "value"]).head(12).iterrows()))
        if edge:
            out.append("Optimum at the edge of the swept range (the true optimum may lie "
                       "outside it): " + ", ".join(edge) + ".")
    for _, r in s.iterrows():
        row = int(r["row"]) if finite(r["row"]) else None
        if row == 4 and r["variant"] == "standard":
            target = ROW_AREA_FRACTION[4]
            out.append(f"Row 4 (mono+200lin): achieved area fraction {r['area_fraction']:.4f} "
                       f"(the paper's population at its stated sizes: {target}).")
    if table1 is not None and len(table1):
        if sh and sh["mostly"]:
            out.append(f"{sh['busy']} of {sh['total']} repeat runs got less than 90 % of a core "
                       f"(lowest {sh['lowest']}): the cores were shared while "
                       "they were timed (by the workflow's own timed runs side by side, its "
                       "`timing` resource, and Snakemake, or by other work), so their wall-clock "
                       "rates are too low, and their CPU-time rates too where the runs share a "
                       "cache; for numbers to quote, rerun on a quiet machine with one timed run "
                       "at a time (`make reproduce TIMING=1`).")
        cut = table1[table1["stopped_by_wall_limit"].fillna(False).astype(bool)]
        if len(cut):
            out.append(f"{len(cut)} repeat run(s) were cut by the wall-clock limit.")
        kt = table1["kT_kinetic"].dropna()
        if len(kt):
            out.append(f"Kinetic temperature kT_kin = KE/N = {kt.mean():.4g} (energy unit k_B*300 K): "
                       "the paper's speed sqrt(3kT/m) in 2D means a kinetic temperature of 1.5 T "
                       "(REPLICATION.md sec. 3); kept, not corrected.")
    return out


def generation_context(paths):
    """One row per population: how its initial states were made (hdmd generate --report)."""
    by_pop = {}
    for p in paths:
        g = read_json(p)
        pop = str(g.get("population", "?"))
        # a scene's population is its file (scene-x.pop): named as the other tables name it
        by_pop.setdefault(pop[:-4] if pop.endswith(".pop") else pop, []).append(g)
    rows = []
    for pop, gs in by_pop.items():
        phi = [g["area_fraction"] for g in gs if finite(g.get("area_fraction"))]
        comp = [g["compression"] for g in gs if g.get("compression")]
        secs = [g["seconds"] for g in gs if finite(g.get("seconds"))]
        d = gs[0].get("diameters") or {}
        rows.append({
            "population": pop, "states": len(gs), "n": gs[0].get("n"),
            "seeds": ", ".join(str(g.get("seed")) for g in gs),
            "area_fraction": (f"{min(phi):.4f}" if phi and max(phi) - min(phi) < 5e-5
                              else f"{min(phi):.4f} - {max(phi):.4f}") if phi else "–",
            "placement": ", ".join(sorted({str(g.get("placement")) for g in gs})),
            "dmin": f_num(d.get("min"), 3), "dmax": f_num(d.get("max"), 3),
            "compression": (f"{sum(c['collisions'] for c in comp) / len(comp):,.0f} collisions, "
                            f"{sum(c['growth_steps'] for c in comp) / len(comp):,.0f} growth steps"
                            if comp else "–"),
            "seconds": f"{sum(secs) / len(secs):.3g}" if secs else "–",
            "kT": f_num(gs[0].get("kT_kinetic"), 4),
        })
    order = {n: i for i, n in enumerate(ROW_NAME.values())}
    rows.sort(key=lambda r: order.get(r["population"], 99))
    return rows


# ---- scaling -----------------------------------------------------------------------
def scaling_context(df):
    rows = []
    for (fam, n, var), g in df.groupby(["family", "n", "variant"]):
        rate = g["collisions_per_second"].astype(float)
        rows.append({
            "family": fam, "n": f"{int(n):,}", "variant": var, "runs": len(g),
            "rate": f_pm(rate.mean() * 60, rate.std() * 60 if len(g) > 1 else float("nan")),
            "per_sec": f_mega(rate.mean(), 3),
            "bytes_per_disk": f_num(g["bytes_per_disk"].max(), 4),
            "state_bytes_per_disk": f_num(g["state_bytes_per_disk"].max(), 4),
            "area_fraction": f_num(g["area_fraction"].mean(), 4),
            "cut": int(g["stopped_by_wall_limit"].fillna(False).astype(bool).sum()),
        })
    # rate at the largest N relative to the smallest, per family and variant
    rel = []
    for (fam, var), g in df.groupby(["family", "variant"]):
        m = g.groupby("n")["collisions_per_second"].mean()
        if len(m) > 1:
            rel.append(f"{fam} {var}: rate at N = {int(m.index.max()):,} is "
                       f"{m.iloc[-1] / m.iloc[0]:.3g} x the rate at N = {int(m.index.min()):,}.")
    return rows, rel


# ---- "Table 2": growth and coagulation ----------------------------------------------
def table2_context(df):
    rows = []
    for _, r in df.iterrows():
        rows.append({
            "process": r["process"], "variant": r["variant"], "mode": r["mode"], "runs": int(r["runs"]),
            "collisions": f_num(r["collisions_mean"], 4),
            "cpu_rate": f_pm(r["cpu_rate_mean"], r["cpu_rate_sd"], digits=3),
            "per_min": f_pm(r["per_min_mean"], r["per_min_sd"]),
            "ratio": f_num(r["cpu_ratio_to_standard"], 3),
            "rebuilds": f_num(r.get("grid_rebuilds_mean"), 3),
            "d_max": f_num(r["d_max_final_mean"], 4),
            "area_fraction": f_num(r.get("area_fraction_final_mean"), 4),
            "disks": f_num(r["n_disks_final_mean"], 5),
            "merges": f_num(r.get("merges_mean"), 5),
        })
    return rows


def validation_context(df):
    """Table 2's validation (aggregate.py validation): the rows, and sentences computed from them."""
    rows = []
    for _, r in df.iterrows():
        p = r.get("passes")
        verdict = "" if pd.isna(p) else ("yes" if str(p) in ("True", "true", "1") else "**no**")
        rows.append({"check": r["check"], "quantity": r["quantity"], "simulation": r["simulation"],
                     "reference": r["reference"], "criterion": r["criterion"], "verdict": verdict})
    judged = [r for r in rows if r["verdict"]]
    text = [f"{sum(r['verdict'] == 'yes' for r in judged)} of {len(judged)} criteria met "
            "(the rows without a verdict are measured departures, explained below)."]
    by = {r["key"]: r for _, r in df.iterrows()}
    for k, r in by.items():
        if k.startswith("jam_phi_"):
            text.append(f"Jamming, {r['quantity']}: {r['simulation']} against {r['reference']}; {r['criterion']}.")
    for speed in ("slow", "fast"):
        r = by.get(f"crystal_{speed}")
        if r is not None:
            ok = str(r["passes"]) in ("True", "true", "1")
            text.append(f"{speed.capitalize()} growth of monodisperse disks: psi_6 local / global {r['simulation']}, "
                        f"{'as expected' if ok else 'NOT as expected'} ({r['reference']}).")
    if all(k in by for k in ("coag_dep_kT0", "coag_T_mono", "coag_dep_T", "coag_dep_Tk", "coag_sigma_g")):
        dep, tm, dep_t, tk, sg = (by[k] for k in ("coag_dep_kT0", "coag_T_mono", "coag_dep_T", "coag_dep_Tk",
                                                  "coag_sigma_g"))
        more = "more" if float(dep["value"]) >= 0 else "fewer"
        text.append(
            f"Coagulation: by the end the simulation has {dep['simulation'].lstrip('+-')} {more} disks than mean "
            f"field at kT0 ({dep['quantity'].split('(')[-1].rstrip(')')}). The unmerged monomers have cooled to "
            f"{float(tm['value']):.2f} kT0: contacts select fast disks and every contact merges, so no elastic "
            f"collision rethermalises the rest, while mean field's kernel assumes kT0. At the simulation's own "
            f"T(t) the departure is {dep_t['simulation']}; at the measured class temperatures at most "
            f"{tk['simulation']} over the run ({'within' if str(tk['passes']) == 'True' else 'outside'} "
            f"{tk['criterion'].replace('<= ', '')}): "
            + ("the departure is the cooling (docs/COAGULATION.md). " if str(tk["passes"]) == "True" else
               "the class temperatures leave part of the departure unexplained in this run. ")
            + f"sigma_g reaches {sg['simulation']} ({sg['reference']}).")
    return rows, text


# ---- figures -----------------------------------------------------------------------
def data_uri(path):
    with open(path, "rb") as f:
        return "data:image/png;base64," + base64.b64encode(f.read()).decode("ascii")


def figure_entry(path, out_figures, caption):
    name = os.path.basename(path)
    if "/initial/" in path.replace(os.sep, "/"):
        name = "initial_" + name
    shutil.copyfile(path, os.path.join(out_figures, name))
    return {"uri": data_uri(path), "md": f"figures/{name}", "caption": caption, "name": name}


CAPTIONS = {
    "fig2.png": "The paper's Fig. 2 redrawn from the engine's own offset lists "
                "(`hdmd geometry`), the paper's rule (left: sparse hosts, Eq. (1) neighbour cells) "
                "beside the engine's (right: the same hosts, neighbour cells = every cell within one "
                "cell of a host): centre, neighbour, host and interior cells, and the projection "
                "cells of a +x crossing (forward: join the neighbour set; backward: leave it). "
                "Counts below: the engine's rule.",
    "sweep.png": "Collision rate per CPU-minute (the rate the optimum is chosen by) against the "
                 "scaling factor s (generalized) and the cell factor (standard) for each "
                 "population; dots are single runs, lines the medians, stars the chosen optimum.",
    "ratios.png": "Performance ratio generalized / standard per Table 1 row: paper and ours.",
    "normalised.png": "Collision rates normalised to row 1 (same method, same machine): paper and ours.",
    "scaling.png": "Rate, peak memory per disk and state-file size per disk against N.",
    "dynamic.png": "Collisions per CPU second between consecutive rows of each run's series, "
                   "against simulated time (left) and against the largest diameter (right), during "
                   "growth and during coagulation: thin lines single seeds, thick the median over seeds.",
    "validation.png": "Table 2's validation: thermostatted coagulation from monomers against mean-field "
                      "Smoluchowski (2D kinetic kernel): N(t) of the simulation against mean field at kT0, at the "
                      "measured T(t) and at the measured class temperatures (left), the relative departure N / N_MF - 1 "
                      "(middle); the geometric standard "
                      "deviation sigma_g against the mean size, with mean field, the 2D kernel's self-preserving "
                      "value and the paper's 1.45 (right).",
    "methods.png": "Every method on every scene (Table 1 rows and the scenes beyond it): collisions per "
                   "CPU-minute (top, the cost model's chosen s written on its bar) and pair checks per "
                   "collision (bottom), means over the repeats.",
}


def templates(folder):
    """The Jinja2 environment of every report (report/templates/)."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(folder),
                              undefined=jinja2.StrictUndefined, autoescape=False,
                              trim_blocks=True, lstrip_blocks=True)


def repo_revision(repo):
    try:
        p = subprocess.run(["git", "-C", repo, "rev-parse", "--short=12", "HEAD"],
                           capture_output=True, text=True)
        return p.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def main_tradeoff(argv):
    """render_report.py tradeoff: the speed-against-accuracy study's report (tradeoff.smk)."""
    from hdmdpy import tradeoff

    ap = argparse.ArgumentParser(prog="render_report.py tradeoff", description=main_tradeoff.__doc__)
    ap.add_argument("--templates", required=True)
    ap.add_argument("--table", required=True)
    ap.add_argument("--observe", required=True)
    ap.add_argument("--scenes", required=True)
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--reference", required=True)
    ap.add_argument("--config-name", default="")
    ap.add_argument("--config-file", default="")
    ap.add_argument("--repo", default=".")
    ap.add_argument("--out-md", required=True)
    ap.add_argument("--out-html", required=True)
    ap.add_argument("--out-fig", required=True)
    ap.add_argument("--out-fig-observe", required=True)
    a = ap.parse_args(argv)
    md_dir = os.path.dirname(os.path.abspath(a.out_md))
    ctx = tradeoff.context(a.table, a.observe, a.scenes, a.baseline, a.reference,
                           a.out_fig, a.out_fig_observe, md_dir)
    ctx.update(config_name=a.config_name,
               config_file=os.path.relpath(a.config_file, a.repo) if a.config_file else "",
               revision=repo_revision(a.repo),
               generated=datetime.datetime.now().strftime("%Y-%m-%d %H:%M"))
    env = templates(a.templates)
    md = env.get_template("tradeoff.md.j2").render(**ctx)
    body = markdown.markdown(md, extensions=["tables"])
    for fig, rel in ((a.out_fig, ctx["fig"]), (a.out_fig_observe, ctx["fig_observe"])):
        body = body.replace(f'src="{rel}"', f'src="{data_uri(fig)}"')
    html = env.get_template("tradeoff.html.j2").render(body=body)
    atomic_write_text(a.out_md, md)
    atomic_write_text(a.out_html, html)
    print(f"[report] {a.out_html} and {a.out_md}", flush=True)
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "tradeoff":
        return main_tradeoff(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--templates", required=True)
    ap.add_argument("--machine", required=True)
    ap.add_argument("--geometry", required=True)
    ap.add_argument("--summary")
    ap.add_argument("--table1")
    ap.add_argument("--sweep")
    ap.add_argument("--build")
    ap.add_argument("--paper")
    ap.add_argument("--scaling")
    ap.add_argument("--build-scaling")
    ap.add_argument("--table2", help='results/table2.csv ("Table 2", workflows/dynamic.smk)')
    ap.add_argument("--build-dynamic")
    ap.add_argument("--validation", help="results/validation.csv (Table 2's validation, aggregate.py validation)")
    ap.add_argument("--replication")
    ap.add_argument("--notes")
    ap.add_argument("--config-name", default="")
    ap.add_argument("--smoke", action="store_true",
                    help="the config's smoke: true (a smoke test): the report opens with a banner")
    ap.add_argument("--primary", default="dedup", help="table1.primary_multiplicity")
    ap.add_argument("--repo", default=".")
    ap.add_argument("--figures", nargs="*", default=[])
    ap.add_argument("--initial", nargs="*", default=[])
    ap.add_argument("--generation", nargs="*", default=[], help="hdmd generate --report files")
    ap.add_argument("--out-html", required=True)
    ap.add_argument("--out-md", required=True)
    ap.add_argument("--out-figures", required=True)
    a = ap.parse_args(argv)
    try:
        ctx = build_context(a)
    except InputError as e:
        die(str(e))
    env = templates(a.templates)
    html = env.get_template("report.html.j2").render(**ctx)
    md = env.get_template("report.md.j2").render(**ctx)
    atomic_write_text(a.out_html, html)
    atomic_write_text(a.out_md, md)
    print(f"[report] {a.out_html} and {a.out_md}", flush=True)
    return 0


def notes_markdown(notes, full, repo):
    """The team's notes (report/notes.md) are written about the committed full report
    (`make report-full`: Table 1, N scaling and Table 2 in one run) and quote its numbers:
    verbatim in a report with all three sections that is not a smoke test (full), else one
    line that says where they are."""
    if not notes or not os.path.exists(notes):
        return ""
    if not full:
        return (f"The team's notes on the committed full report (`make report-full`: Table 1, "
                f"N scaling and Table 2) are in {os.path.relpath(notes, repo)}.")
    with open(notes) as f:
        return f.read()


def build_context(a):
    if os.path.isdir(a.out_figures):
        shutil.rmtree(a.out_figures)
    os.makedirs(a.out_figures)
    machine = read_json(a.machine)
    build = read_json(a.build)["build"] if a.build else None
    if build is None and a.build_scaling:
        build = read_json(a.build_scaling)["build"]
    if build is None and a.build_dynamic:
        build = read_json(a.build_dynamic)["build"]
    geometry = read_json(a.geometry)
    paper = None
    if a.paper:
        paper = pd.read_csv(a.paper).set_index("population")
    ctx = {
        "config_name": a.config_name,
        "smoke": a.smoke,
        "generated": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "machine": machine,
        "build": build or {},
        "mem": f_bytes(machine.get("memory_bytes")),
        "geometry_counts": {k: len(v) for k, v in geometry.items() if isinstance(v, list)},
        "has_table1": bool(a.summary),
        "has_scaling": bool(a.scaling),
        "has_table2": bool(a.table2),
    }
    figs = {}
    for p in a.figures:
        figs[os.path.basename(p).rsplit(".", 1)[0]] = figure_entry(
            p, a.out_figures, CAPTIONS.get(os.path.basename(p), ""))
    ctx["fig"] = figs
    initial = []
    for p in a.initial:
        base = os.path.basename(p).rsplit(".", 1)[0]
        pop, _, seed = base.rpartition("_seed")
        initial.append(figure_entry(p, a.out_figures,
                                    f"{pop}, seed {seed}: the starting configuration, "
                                    "disks to scale, coloured by diameter."))
    ctx["initial"] = initial
    ctx["generation"] = generation_context(a.generation)
    if a.summary:
        summary = pd.read_csv(a.summary)
        sweep = pd.read_csv(a.sweep) if a.sweep else None
        table1 = pd.read_csv(a.table1) if a.table1 else None
        rows, variants, mult = table1_context(summary, paper)
        ctx.update(methods=methods_context(summary, a.primary), conclusion=conclusion(summary, a.primary))
        ctx.update(t1_rows=rows, variants=variants, mult=mult, mult_note=same_work_note(mult),
                   findings=findings(summary, sweep, table1), shared=shared_cores(table1),
                   n_runs=len(table1) if table1 is not None else 0,
                   n_sweep=len(sweep) if sweep is not None else 0)
    else:
        ctx.update(t1_rows=[], variants=[], mult=[], mult_note="", findings=[], shared=None, n_runs=0, n_sweep=0, methods=[],
                   conclusion=[])
    if a.scaling:
        sc = pd.read_csv(a.scaling)
        srows, srel = scaling_context(sc)
        ctx.update(scaling_rows=srows, scaling_rel=srel)
    else:
        ctx.update(scaling_rows=[], scaling_rel=[])
    if a.table2:
        t2 = pd.read_csv(a.table2)
        static = sorted(set(t2.loc[t2["mode"] == "static", "process"])) if len(t2) else []
        ctx.update(table2_rows=table2_context(t2), table2_static=", ".join(static))
    else:
        ctx.update(table2_rows=[], table2_static="")
    if a.validation:
        vrows, vtext = validation_context(pd.read_csv(a.validation))
        ctx.update(validation_rows=vrows, validation_text=vtext)
    else:
        ctx.update(validation_rows=[], validation_text=[])
    # the decisions (REPLICATION.md) and the team's notes, Markdown
    rep_md, rep_src = "", None
    if a.replication and os.path.exists(a.replication):
        with open(a.replication) as f:
            rep_md, rep_src = f.read(), a.replication
    else:
        fallback = os.path.join(a.repo, "report", "paper", "REPLICATION.md")
        if os.path.exists(fallback):
            with open(fallback) as f:
                rep_md, rep_src = f.read(), fallback
    # demote headings by two levels so they sit under the report's own
    rep_md_demoted = "\n".join(("##" + l) if l.startswith("#") else l for l in rep_md.splitlines())
    # the notes quote the committed full report's numbers: a smoke run of every section has others
    notes_md = notes_markdown(a.notes, bool(a.summary and a.scaling and a.table2) and not a.smoke, a.repo)
    notes_md_demoted = "\n".join(("#" + l) if l.startswith("#") else l for l in notes_md.splitlines())
    mdconv = lambda t: markdown.markdown(t, extensions=["tables", "fenced_code"])  # noqa: E731
    ctx.update(replication_md=rep_md_demoted, replication_html=mdconv(rep_md_demoted),
               replication_src=os.path.relpath(rep_src, a.repo) if rep_src else None,
               notes_md=notes_md_demoted, notes_html=mdconv(notes_md_demoted))
    return ctx


if __name__ == "__main__":
    sys.exit(main())
