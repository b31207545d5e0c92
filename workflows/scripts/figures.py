#!/usr/bin/env python3
"""The report's figures.

  figures.py initial --state S.xyz --out F.png      disks to scale, coloured by diameter
  figures.py sweep   --sweep sweep.csv --summary summary.csv --out F.png
  figures.py ratios  --summary summary.csv --out F.png --out-normalised G.png
  figures.py fig2    --geometry g.json [--paper p.json] --diameter 22 --out F.png
  figures.py scaling --scaling scaling.csv --out F.png
  figures.py dynamic --series dynamic_series.csv --out F.png   ("Table 2": rate against time
                                                                and against the largest diameter)
  figures.py methods --summary summary.csv --out F.png     every method on every scene (issue 12)
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import EllipseCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from hdmdpy.common import InputError, atomic_save_figure, die, read_json  # noqa: E402
from hdmdpy.formats import read_xyz  # noqa: E402
from hdmdpy.methods import side_by_side  # noqa: E402
from hdmdpy.table1 import ROW_NAME  # noqa: E402

VARIANT_STYLE = {
    "standard": dict(color="#c0392b", marker="s", label="standard"),
    "generalized-dedup": dict(color="#1f618d", marker="o", label="generalized (dedup)"),
    "generalized-recheck": dict(color="#48c9b0", marker="^", label="generalized (recheck)"),
    "generalized-auto": dict(color="#f39c12", marker="D", label="generalized (auto s)"),
    "hgrid": dict(color="#7d3c98", marker="v", label="hgrid"),
}


# ---- initial state --------------------------------------------------------------
def cmd_initial(a):
    st = read_xyz(a.state)
    lx, ly = st["lx"], st["ly"]
    x, y, r = np.mod(st["x"], lx), np.mod(st["y"], ly), st["radius"]
    d = 2 * r
    # periodic images of disks that cross an edge
    xs, ys, rs = [x], [y], [r]
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            m = np.ones_like(x, dtype=bool)
            if sx:
                m &= (x + sx * lx > -r) & (x + sx * lx < lx + r)
            if sy:
                m &= (y + sy * ly > -r) & (y + sy * ly < ly + r)
            xs.append(x[m] + sx * lx)
            ys.append(y[m] + sy * ly)
            rs.append(r[m])
    X, Y, R = np.concatenate(xs), np.concatenate(ys), np.concatenate(rs)
    fig, ax = plt.subplots(figsize=(7.2, 6.4))
    dmin, dmax = float(d.min()), float(d.max())
    norm = matplotlib.colors.LogNorm(dmin, dmax) if dmax > 1.05 * dmin else \
        matplotlib.colors.Normalize(dmin * 0.9, dmax * 1.1)
    ec = EllipseCollection(2 * R, 2 * R, np.zeros_like(R), units="xy",
                           offsets=np.column_stack([X, Y]), offset_transform=ax.transData,
                           cmap="viridis", norm=norm, linewidths=0)
    ec.set_array(2 * R)
    ax.add_collection(ec)
    ax.add_patch(Rectangle((0, 0), lx, ly, fill=False, lw=0.8, ec="k"))
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    phi = np.pi * np.sum(r * r) / (lx * ly)
    pop = st["header"].get("population", os.path.basename(a.state))
    seed = st["header"].get("seed", "?")
    ax.set_title(f"{pop} (seed {seed}): N = {st['n']}, box {lx:g} x {ly:g}, "
                 f"area fraction {phi:.3f}", fontsize=9)
    cb = fig.colorbar(ec, ax=ax, fraction=0.046, pad=0.03)
    cb.set_label("diameter")
    atomic_save_figure(fig, a.out, dpi=150, bbox_inches="tight")


# ---- sweep -----------------------------------------------------------------------
def cmd_sweep(a):
    sw = pd.read_csv(a.sweep)
    summ = pd.read_csv(a.summary)
    if sw.empty:
        raise InputError(f"{a.sweep}: no sweep runs")
    pops = list(dict.fromkeys(sw.sort_values("row")["population"]))
    # the rate the optimum is chosen by (choose_optimum.py: the median CPU-time rate, where
    # every run has one), so that each star sits on its line's highest point
    cpu = "collisions_per_cpu_second" in sw and sw["collisions_per_cpu_second"].notna().all()
    sw = sw.assign(rate=sw["collisions_per_cpu_second"] * 60.0 if cpu else sw["collisions_per_minute"])
    fig, axes = plt.subplots(len(pops), 2, figsize=(10, 2.6 * len(pops)), squeeze=False)
    for i, pop in enumerate(pops):
        for j, (kind, knob) in enumerate((("generalized", "scaling factor s"),
                                          ("standard", "cell side / largest diameter"))):
            ax = axes[i][j]
            sub = sw[(sw["population"] == pop) & (sw["method"] == kind)]
            for variant, g in sub.groupby("variant"):
                st = VARIANT_STYLE.get(variant, {})
                ax.plot(g["value"], g["rate"] / 1e6, ls="none", ms=3,
                        marker=st.get("marker", "o"), color=st.get("color"), alpha=0.35)
                med = g.groupby("value")["rate"].median() / 1e6
                bad = g[g["failed"].astype(bool)] if "failed" in g else g.iloc[:0]
                if len(bad):
                    ax.plot(bad["value"], np.zeros(len(bad)), ls="none", marker="x", ms=7,
                            color=st.get("color"), clip_on=False,
                            label=f"{st.get('label', variant)}: engine refused")
                ax.plot(med.index, med.values, "-", marker=st.get("marker", "o"), ms=4,
                        color=st.get("color"), label=st.get("label", variant))
                opt = summ[(summ["population"] == pop) & (summ["variant"] == variant)]
                if len(opt):
                    xo = float(opt["optimum"].iloc[0])
                    yo = float(med.get(xo, np.nan))
                    ax.plot([xo], [yo], marker="*", ms=15, color=st.get("color"), mec="k",
                            mew=0.7, zorder=5)
                    ax.annotate(f"opt {xo:.3g}", (xo, yo), textcoords="offset points",
                                xytext=(6, 6), fontsize=7)
            vals = sorted(sub["value"].unique())
            if len(vals) > 1 and vals[-1] / vals[0] > 3:
                ax.set_xscale("log")
                ticks = [v for k, v in enumerate(vals) if k == 0 or v > 1.25 * vals[k - 1]]
                ax.set_xticks(ticks, [f"{v:.2g}" for v in ticks])  # close values (auto s) share a tick
                ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel(knob, fontsize=8)
            ax.set_ylabel("M collisions / CPU-min" if cpu else "M collisions / min", fontsize=8)
            ax.set_title(f"{pop}: {kind}", fontsize=9)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if sub.empty:
                ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes)
            else:
                ax.set_ylim(0, ax.get_ylim()[1] * 1.18)
                ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Sweep: rate against the cell knob (dots: runs, line: median, star: optimum"
                 + (", chosen by the median CPU-time rate)" if cpu else ")"), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.985))
    atomic_save_figure(fig, a.out, dpi=130)


# ---- ratios ----------------------------------------------------------------------
def cmd_ratios(a):
    s = pd.read_csv(a.summary)
    s = s[s["in_table1"].astype(bool) & s["row"].notna()]  # the paper's rows, not the scenes
    gen = s[s["method"] == "generalized"].sort_values("row")
    std = s[s["method"] == "standard"].sort_values("row")
    rows = list(gen["row"])
    xs = np.arange(len(rows))
    labels = [f"{int(r)}\n{ROW_NAME.get(r, '')}" for r in rows]

    fig, ax = plt.subplots(figsize=(7, 4))
    w = 0.38
    ax.bar(xs - w / 2, gen["paper_ratio"], w, color="#aab7b8", label="paper")
    ax.bar(xs + w / 2, gen["ratio_to_standard"], w, yerr=gen["ratio_to_standard_sd"].fillna(0),
           color="#1f618d", capsize=3, label="ours")
    for x, p, o, sd in zip(xs, gen["paper_ratio"], gen["ratio_to_standard"], gen["ratio_to_standard_sd"].fillna(0)):
        ax.text(x - w / 2, p, f"{p:.3g}", ha="center", va="bottom", fontsize=7)
        ax.text(x + w / 2, o + sd, f"{o:.3g}", ha="center", va="bottom", fontsize=7)  # above its error bar
    ax.set_yscale("log")
    ax.set_ylim(bottom=0.5)
    ax.set_xticks(xs, labels, fontsize=8)
    ax.set_ylabel("performance ratio generalized / standard")
    ax.set_title("Table 1 performance ratio: paper and ours", fontsize=10)
    ax.axhline(1, color="k", lw=0.6)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, df, title in ((axes[0], gen, "generalized"), (axes[1], std, "standard")):
        xs2 = np.arange(len(df))
        ax.bar(xs2 - w / 2, df["paper_normalised_to_row1"], w, color="#aab7b8", label="paper")
        ax.bar(xs2 + w / 2, df["normalised_to_row1"], w,
               yerr=df["normalised_to_row1_sd"].fillna(0), capsize=3,
               color=VARIANT_STYLE["generalized-dedup" if title == "generalized" else "standard"]["color"],
               label="ours")
        ax.set_xticks(xs2, [f"{int(r)}\n{ROW_NAME.get(r, '')}" for r in df["row"]], fontsize=8)
        ax.set_yscale("log")
        ax.set_title(f"{title}: rate / row 1 rate", fontsize=10)
        ax.axhline(1, color="k", lw=0.6)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("collision rate normalised to row 1")
    fig.tight_layout()
    atomic_save_figure(fig, a.out_normalised, dpi=130)


# ---- methods side by side (issue 12) ------------------------------------------------
def cmd_methods(a):
    s = pd.read_csv(a.summary)
    entries = side_by_side(s, a.primary)
    if not entries:
        raise InputError(f"{a.summary}: no summary rows")
    variants = [v for v in VARIANT_STYLE if v != ("generalized-recheck" if a.primary == "dedup" else "generalized-dedup")]
    variants = [v for v in variants if any(m["variant"] == v for e in entries for m in e["methods"])]
    fig, axes = plt.subplots(2, 1, figsize=(max(7, 1.3 * len(entries)), 7.5), sharex=True)
    xs = np.arange(len(entries))
    w = 0.8 / max(1, len(variants))
    for k, v in enumerate(variants):
        st = VARIANT_STYLE[v]
        for ax, key in ((axes[0], "rate"), (axes[1], "pair_checks")):
            ys = [next((m[key] for m in e["methods"] if m["variant"] == v), np.nan) for e in entries]
            ys = [y / 1e6 if key == "rate" else y for y in ys]
            ax.bar(xs + (k - (len(variants) - 1) / 2) * w, ys, w, color=st["color"],
                   label=st["label"] if key == "rate" else None)
        if v == "generalized-auto":  # auto's choice beside the swept optimum's
            for x, e in zip(xs, entries):
                m = next((m for m in e["methods"] if m["variant"] == v), None)
                if m and m["value"]:
                    axes[0].text(x + (k - (len(variants) - 1) / 2) * w, m["rate"] / 1e6,
                                 f"s={m['value']:.2g}", ha="center", va="bottom", fontsize=6, rotation=90)
    labels = [f"{e['row']}\n{e['population']}" if e["row"] else e["population"].replace("scene-", "scene\n")
              for e in entries]
    axes[1].set_xticks(xs, labels, fontsize=7)
    axes[0].set_yscale("log")
    top = max(m["rate"] for e in entries for m in e["methods"]) / 1e6
    axes[0].set_ylim(top=top * 12)  # room for the legend and auto's labels above the bars
    axes[0].set_ylabel("M collisions per CPU-minute")
    axes[0].set_title("Every method on every scene (mean over the repeats; CPU-time rates)", fontsize=10)
    axes[0].legend(fontsize=7, ncol=len(variants), loc="upper left")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("pair checks per collision")
    for ax in axes:
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)


# ---- Fig. 2 ----------------------------------------------------------------------
FIG2_KEYS = ["neighbour", "host", "interior", "forward_px", "forward_mx", "forward_py", "forward_my"]


def _fig2_cells(path):
    g = read_json(path)
    missing = [k for k in FIG2_KEYS if k not in g]
    if missing:
        raise InputError(f"{path}: missing key(s) {', '.join(missing)}")
    cells = {k: [tuple(map(int, c)) for c in g[k]] for k in FIG2_KEYS}
    cells["backward_px"] = [tuple(map(int, c)) for c in g.get("backward_px", [])]
    return g.get("hosts", "?"), cells


def _fig2_panel(ax, cells, diameter, title, eq1=None):
    """One disk's cell roles.  eq1: the paper's (Eq. 1) neighbour set, to mark
    the cells this rule reads beyond it."""

    def squares(lst, **kw):
        ax.add_collection(PatchCollection([Rectangle((dx, dy), 1, 1) for dx, dy in lst], **kw))

    from matplotlib.patches import Patch

    extra = sorted(set(cells["neighbour"]) - set(eq1)) if eq1 is not None else []
    squares(cells["interior"], facecolor="#f2f3f4", edgecolor="#d5d8dc", lw=0.4)
    squares(cells["neighbour"], facecolor="#aed6f1", edgecolor="#5d6d7e", lw=0.4)
    if extra:
        squares(extra, facecolor="#f9e79f", edgecolor="#5d6d7e", lw=0.4)
    squares(cells["host"], facecolor="#1f618d", edgecolor="#5d6d7e", lw=0.4)
    # The engine gives forward[+x] in the frame of the NEW centre cell (after the crossing);
    # drawn here around the current centre, i.e. shifted by +1 in x: the cells that join the
    # neighbour set when the centre crosses into the cell at +x.  backward[+x] is already in
    # the old frame: the cells that leave it.
    gained = [(dx + 1, dy) for dx, dy in cells["forward_px"]]
    lost = cells["backward_px"]
    squares(gained, facecolor="none", edgecolor="#e67e22", lw=1.6, hatch="////")
    if lost:
        squares(lost, facecolor="none", edgecolor="#27ae60", lw=1.0, hatch="\\\\", linestyle="--")
    squares([(0, 0)], facecolor="#c0392b", edgecolor="k", lw=0.8)
    ax.add_patch(Circle((0.5, 0.5), diameter / 2.0, fill=False, lw=1.5, ec="k"))
    allc = np.array(cells["neighbour"] + cells["interior"] + gained + [(0, 0)])
    lo, hi = allc.min() - 1, allc.max() + 2
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_aspect("equal")
    n_label = "neighbour cells" + (" of Eq. (1)" if extra else "")
    handles = [
        Patch(facecolor="#c0392b", edgecolor="k", label="centre cell"),
        Patch(facecolor="#aed6f1", edgecolor="#5d6d7e", label=f"{n_label} ({len(cells['neighbour']) - len(extra)})"),
    ]
    if extra:
        handles.append(Patch(facecolor="#f9e79f", edgecolor="#5d6d7e",
                             label=f"interior cells next to a host, read too ({len(extra)})"))
    handles += [
        Patch(facecolor="#1f618d", label=f"host cells ({len(cells['host'])})"),
        Patch(facecolor="#f2f3f4", edgecolor="#d5d8dc", label=f"interior cells ({len(cells['interior'])})"),
        Patch(facecolor="none", edgecolor="#e67e22", hatch="////",
              label=f"forward projection +x: joins N on a +x crossing ({len(gained)})"),
    ]
    if lost:
        handles.append(Patch(facecolor="none", edgecolor="#27ae60", hatch="\\\\", linestyle="--",
                             label=f"backward projection +x: leaves N ({len(lost)})"))
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08),
              ncol=2, framealpha=0.95)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("cell offset x")
    ax.set_ylabel("cell offset y")


def cmd_fig2(a):
    """The engine's rule (--geometry), beside the paper's (--paper) when given."""
    rule, cells = _fig2_cells(a.geometry)
    paper = _fig2_cells(a.paper) if a.paper else None
    fig, axes = plt.subplots(1, 2 if paper else 1, figsize=(15, 8.6) if paper else (7.5, 8.4),
                             squeeze=False)
    axes = axes[0]
    if paper:
        _fig2_panel(axes[0], paper[1], a.diameter,
                    f"the paper's rule (`--hosts {paper[0]}`): hosts sparse, neighbour cells Eq. (1)")
        _fig2_panel(axes[1], cells, a.diameter,
                    f"the engine's rule (`--hosts {rule}`): the same hosts, neighbour cells = "
                    "every cell within one cell of a host", eq1=paper[1]["neighbour"])
    else:
        _fig2_panel(axes[0], cells, a.diameter, f"`--hosts {rule}`")
    fig.suptitle(f"Fig. 2 redrawn from `hdmd geometry`: disk of diameter {a.diameter:g} cells "
                 f"(centre drawn at the centre-cell middle)", fontsize=10)
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)


# ---- N scaling -----------------------------------------------------------------
def cmd_scaling(a):
    df = pd.read_csv(a.scaling)
    if df.empty:
        raise InputError(f"{a.scaling}: no scaling runs")
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    # CPU-time rates when the engine reports them: the wall-clock rates of runs
    # that shared the cores with other work are diluted at random
    col = "collisions_per_cpu_second" if df.get("collisions_per_cpu_second") is not None \
        and df["collisions_per_cpu_second"].notna().all() else "collisions_per_second"
    for (fam, variant), g in df.groupby(["family", "variant"]):
        st = VARIANT_STYLE.get(variant, {})
        agg = g.groupby("n").agg(rate=(col, "median"),
                                 lo=(col, "min"), hi=(col, "max"),
                                 mem=("bytes_per_disk", "max"),
                                 disk=("state_bytes_per_disk", "max")).reset_index()
        ls = "-" if fam == df["family"].iloc[0] else "--"
        lab = f"{fam}, {st.get('label', variant)}"
        yerr = [(agg["rate"] - agg["lo"]) / 1e6, (agg["hi"] - agg["rate"]) / 1e6]
        axes[0].errorbar(agg["n"], agg["rate"] / 1e6, yerr=yerr, ls=ls,
                         marker=st.get("marker", "o"), color=st.get("color"), capsize=3, label=lab)
        if variant.startswith("generalized"):
            # the paper's claim: rates "similar to those reported in Table 1" up to
            # N = 2 x 10^6, drawn as the smallest N's rate held flat
            r0 = agg["rate"].iloc[0] / 1e6
            axes[0].plot([agg["n"].min(), agg["n"].max()], [r0, r0], ls=":", lw=1, color=st.get("color"),
                         label=f"{fam}: the paper's claim (flat)")
        axes[1].plot(agg["n"], agg["mem"], ls=ls, marker=st.get("marker", "o"),
                     color=st.get("color"), label=lab)
        axes[2].plot(agg["n"], agg["disk"], ls=ls, marker=st.get("marker", "o"),
                     color=st.get("color"), label=lab)
    axes[0].set_ylabel("M collisions per CPU second" if col == "collisions_per_cpu_second"
                       else "M collisions / s")
    axes[0].set_ylim(bottom=0)
    axes[1].set_ylabel("peak resident memory / disk (bytes)")
    axes[1].axhline(300, color="grey", lw=0.8, ls=":")
    axes[1].text(df["n"].min(), 300, " 300 B target", fontsize=7, va="bottom", color="grey")
    axes[2].set_ylabel("state file size / disk (bytes)")
    for ax, t in zip(axes, ("rate", "memory", "disk")):
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("N (disks)")
        ax.set_title(f"{t} against N" + (" (median, min-max over seeds)" if t == "rate" else ""), fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[1].set_yscale("log")
    # bytes a disk span less than a decade (about 200-600), where a log axis has no major tick
    # of its own: label 1, 1.5, 2, 2.5, 3, 4, 5, 6 and 8 times each power of ten instead
    axes[1].yaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1, 1.5, 2, 2.5, 3, 4, 5, 6, 8)))
    axes[1].yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    axes[1].yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)


# ---- "Table 2": rates during growth and coagulation -------------------------------------
def cmd_dynamic(a):
    df = pd.read_csv(a.series)
    need = {"process", "variant", "seed", "collisions", "time", "d_max", "rate_cpu"}
    if df.empty or need - set(df.columns):
        raise InputError(f"{a.series}: not a dynamic series table (needs {', '.join(sorted(need))})")
    procs = [p for p in ("growth", "coagulation") if p in set(df["process"])] or sorted(set(df["process"]))
    fig, axes = plt.subplots(len(procs), 2, figsize=(11, 3.6 * len(procs)), squeeze=False)
    for row, proc in zip(axes, procs):
        d = df[df["process"] == proc]
        for variant, g in d.groupby("variant"):
            st = VARIANT_STYLE.get(variant, dict(label=variant))
            for _, gs in g.groupby("seed"):   # each seed, faint
                for ax, x in zip(row, ("time", "d_max")):
                    ax.plot(gs[x], gs["rate_cpu"] / 1e6, color=st.get("color"), lw=0.6, alpha=0.3)
            # the median over seeds of the rows taken at the same collision count
            m = g.groupby("collisions").agg(time=("time", "median"), d_max=("d_max", "median"),
                                            rate=("rate_cpu", "median")).dropna()
            for ax, x in zip(row, ("time", "d_max")):
                ax.plot(m[x], m["rate"] / 1e6, color=st.get("color"), lw=1.6, label=st.get("label", variant))
        for ax, x in zip(row, ("simulated time", "largest diameter d_max")):
            ax.set_xlabel(x)
            ax.set_ylabel("M collisions per CPU second")
            ax.set_ylim(bottom=0)
            ax.set_title(f"{proc}: rate against {x.split()[-1]}", fontsize=10)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)


def cmd_validation(a):
    """Table 2's validation: coagulation against mean-field Smoluchowski (aggregate.py validation)."""
    df = pd.read_csv(a.series)
    need = {"t", "N", "N_ode", "N_ode_T", "N_ode_Tk", "mean_size", "sigma_g", "sigma_g_ode", "sigma_g_ode_Tk",
            "sigma_g_self_preserving"}
    if df.empty or need - set(df.columns):
        raise InputError(f"{a.series}: not a validation series (needs {', '.join(sorted(need))})")
    fig, (ax1, ax3, ax2) = plt.subplots(1, 3, figsize=(15, 4))
    ax1.plot(df["t"], df["N"], "ko", ms=4, label="simulation")
    ax1.plot(df["t"], df["N_ode"], "-", color="tab:red", label="mean field at kT0")
    ax1.plot(df["t"], df["N_ode_T"], ":", color="tab:orange", label="mean field at T(t)")
    ax1.plot(df["t"], df["N_ode_Tk"], "--", color="tab:blue", label="mean field at the class temperatures T_k(t)")
    ax1.set_xlabel("time")
    ax1.set_ylabel("disks N(t)")
    ax1.set_yscale("log")
    ax1.set_title("coagulation: N(t), simulation against mean-field Smoluchowski", fontsize=10)
    for col, style, color, label in (("dep_kT0", "-", "tab:red", "mean field at kT0"),
                                     ("dep_T", ":", "tab:orange", "at T(t)"),
                                     ("dep_Tk", "--", "tab:blue", "at T_k(t)")):
        if col in df:
            ax3.plot(df["t"], 100 * df[col], style, marker="o", ms=3, color=color, label=label)
    ax3.axhline(0, color="k", lw=0.6)
    ax3.set_xlabel("time")
    ax3.set_ylabel("N / N_MF - 1 (%)")
    ax3.set_title("departure from mean field", fontsize=10)
    ax2.plot(df["mean_size"], df["sigma_g"], "ko", ms=4, label="simulation")
    ax2.plot(df["mean_size"], df["sigma_g_ode"], "-", color="tab:red", label="mean field at kT0")
    ax2.plot(df["mean_size"], df["sigma_g_ode_Tk"], "--", color="tab:blue", label="mean field at T_k(t)")
    ax2.axhline(float(df["sigma_g_self_preserving"].iloc[0]), color="0.4", lw=0.8,
                label=f"self-preserving, 2D kinetic kernel ({float(df['sigma_g_self_preserving'].iloc[0]):.3f})")
    ax2.axhline(1.45, color="tab:green", lw=0.8, ls="-.", label="paper: 1.45, typical of aerosols")
    ax2.set_xscale("log")
    ax2.set_xlabel("mean size (monomers per disk)")
    ax2.set_ylabel("geometric standard deviation sigma_g")
    ax2.set_title("size distribution's sigma_g", fontsize=10)
    for ax in (ax1, ax3, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    atomic_save_figure(fig, a.out, dpi=130)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("initial")
    p.add_argument("--state", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("sweep")
    p.add_argument("--sweep", required=True)
    p.add_argument("--summary", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("ratios")
    p.add_argument("--summary", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--out-normalised", required=True)
    p = sub.add_parser("fig2")
    p.add_argument("--geometry", required=True, help="hdmd geometry JSON of the rule drawn")
    p.add_argument("--paper", help="hdmd geometry JSON of the paper's rule (--hosts sparse), drawn beside it")
    p.add_argument("--diameter", type=float, required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("scaling")
    p.add_argument("--scaling", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("dynamic")
    p.add_argument("--series", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("validation")
    p.add_argument("--series", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("methods")
    p.add_argument("--summary", required=True)
    p.add_argument("--primary", default="dedup")
    p.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    try:
        {"initial": cmd_initial, "sweep": cmd_sweep, "ratios": cmd_ratios, "fig2": cmd_fig2,
         "scaling": cmd_scaling, "dynamic": cmd_dynamic, "methods": cmd_methods,
         "validation": cmd_validation}[a.cmd](a)
    except InputError as e:
        die(str(e))
    print(f"[figure] {a.cmd}: {a.out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
