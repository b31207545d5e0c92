#!/usr/bin/env python3
"""The trade-off study's report: report/tradeoff.md, report/tradeoff.html (self-contained,
figures embedded) and the figures under report/tradeoff/.

Figure: one column per scene; top row agreement with the long double reference (collisions
before the first one without a counterpart; higher is better) against speed, bottom row the
worst error (deepest overlap relative to r_i + r_j, relative energy drift, relative momentum
drift: the largest) against speed.  One point per setting; the Pareto front (no other setting
both faster and better) is drawn and its points named.  A second figure shows the cost of
each observable.  The conclusion is computed from the table, so it follows the numbers.
"""
import argparse
import base64
import datetime
import io
import math
import os
import platform
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tradeoff_common import atomic_write_text  # noqa: E402

COLORS = {"double": "tab:blue", "float": "tab:orange", "longdouble": "tab:green"}
ERR_FLOOR = 1e-18


def pareto(df, xcol, ycol, higher_better):
    """Indices of the rows not dominated in (x higher, y higher or lower)."""
    pts = df[[xcol, ycol]].dropna()
    keep = []
    for i, (x, y) in pts.iterrows():
        dominated = False
        for j, (x2, y2) in pts.iterrows():
            if j == i:
                continue
            better_y = y2 >= y if higher_better else y2 <= y
            strictly = x2 > x or (y2 > y if higher_better else y2 < y)
            if x2 >= x and better_y and strictly:
                dominated = True
                break
        if not dominated:
            keep.append(i)
    return sorted(keep, key=lambda i: pts.loc[i, xcol])


def figure(df, scenes, path):
    n = len(scenes)
    fig, axes = plt.subplots(2, n, figsize=(5.2 * n, 8.4), squeeze=False)
    for c, sc in enumerate(scenes):
        d = df[(df.scene == sc) & (~df.failed)].copy()
        d["agree_plot"] = d["agree_collisions"].astype(float).clip(lower=1)
        d["err_plot"] = d["worst_error"].astype(float).clip(lower=ERR_FLOOR)
        for r, (ycol, hb, ylabel) in enumerate([
                ("agree_plot", True, "collisions agreeing with the long double reference"),
                ("err_plot", False, "worst error (overlap depth, |dE|/E, |dP|/P)")]):
            ax = axes[r][c]
            for _, row in d.iterrows():
                marker = {"stable": "o", "textbook": "s"}[row.root]
                if row.kind == "variation":
                    marker = "^"
                face = COLORS[row.precision] if row.reset_every == 0 else "white"
                ax.scatter(row.speed_rel, row[ycol], marker=marker, s=42, facecolors=face,
                           edgecolors=COLORS[row.precision], linewidths=1.4, zorder=3)
            front = pareto(d, "speed_rel", ycol, hb)
            if front:
                fd = d.loc[front]
                ax.plot(fd.speed_rel, fd[ycol], "-", color="0.35", lw=1, zorder=2)
                for _, row in fd.iterrows():
                    ax.annotate(row.setting, (row.speed_rel, row[ycol]), fontsize=6.5,
                                xytext=(4, 4 if hb else -9), textcoords="offset points", color="0.2")
            cens = d[d.agree_censored.astype(bool)] if r == 0 else d.iloc[0:0]
            for _, row in cens.iterrows():
                ax.annotate("", (row.speed_rel, row[ycol] * 1.6), (row.speed_rel, row[ycol]),
                            arrowprops=dict(arrowstyle="->", color="0.5", lw=0.8))
            ax.set_yscale("log")
            ax.set_xlabel("speed relative to the baseline (collisions per CPU second)")
            if c == 0:
                ax.set_ylabel(ylabel)
            ax.set_title(f"{sc}: " + ("agreement (higher is better)" if r == 0 else "error (lower is better)"),
                         fontsize=10)
            ax.grid(True, which="major", alpha=0.3)
    handles = [plt.Line2D([], [], ls="", marker="o", mfc=COLORS[p], mec=COLORS[p], label=p) for p in COLORS]
    handles += [plt.Line2D([], [], ls="", marker="o", mfc="none", mec="k", label="open: with resets"),
                plt.Line2D([], [], ls="", marker="s", mfc="none", mec="k", label="square: textbook root"),
                plt.Line2D([], [], ls="", marker="^", mfc="none", mec="k", label="triangle: speed knob / paper's economy"),
                plt.Line2D([], [], color="0.35", label="Pareto front"),
                plt.Line2D([], [], ls="", marker=r"$\uparrow$", color="0.5", label="agreement to the end of the window")]
    ncol = 4 if n >= 2 else 2
    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06 if n >= 2 else 0.12, 1, 1))
    save(fig, path)


def figure_observe(od, path):
    fig, ax = plt.subplots(figsize=(7, 3.4))
    d = od.dropna(subset=["rate_cpu"])
    ax.barh(d.observable, d.overhead_rel * 100, color="tab:blue")
    for y, (v, s) in enumerate(zip(d.overhead_rel, d.samples)):
        ax.text(max(v * 100, 0) + 0.5, y, f"{v * 100:+.1f}%" + (f" ({s} samples)" if s else ""),
                va="center", fontsize=8)
    ax.set_xlabel("extra CPU time per collision against --observe none (%)")
    ax.invert_yaxis()
    ax.axvline(0, color="k", lw=0.8)
    ax.set_title(f"cost of each observable ({d.scene.iloc[0] if len(d) else ''})", fontsize=10)
    fig.tight_layout()
    save(fig, path)


def save(fig, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    root, ext = os.path.splitext(path)
    tmp = f"{root}.tmp{os.getpid()}{ext}"
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    os.replace(tmp, path)


def g(x, digits=2):
    """A number for the text: 3 significant digits, '-' for none."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if isinstance(x, (bool,)):
        return "yes" if x else "no"
    if isinstance(x, int) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e9):
        return f"{int(x):,}"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}" if abs(x) < 1e-3 or abs(x) >= 1e5 else f"{x:.{digits + 1}g}"


def agree_text(row):
    s = g(row.agree_collisions)
    return ("≥ " + s) if bool(row.agree_censored) else s


def table_md(df, sc, scenes_row):
    d = df[df.scene == sc]
    mono = bool(scenes_row.monodisperse)
    cols = ["setting", "speed", "rate (M/s CPU)", "agree", "identical", "out of order",
            "overlap depth", "pairs > 1e-9", "dE/E per 1e6", "dP/P per 1e6"]
    if mono:
        cols.append("Z err")
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in d.sort_values("speed_rel", ascending=False).iterrows():
        if r.failed:
            lines.append(f"| {r.setting} | failed: {r.error} |" + " |" * (len(cols) - 2))
            continue
        vals = [r.setting, f"{r.speed_rel:.2f}", f"{r.rate_cpu / 1e6:.3f}", agree_text(r),
                g(r.identical_prefix), g(r.out_of_order), g(r.overlap_depth_rel),
                g(r["overlap_pairs_1e-9"]), g(r.energy_drift_per_1e6), g(r.momentum_drift_per_1e6)]
        if mono:
            vals.append(f"{r.pressure_err_rel * 100:+.2f}%")
        lines.append("| " + " | ".join(vals) + " |")
    return "\n".join(lines)


def pick(d, **kw):
    m = d
    for k, v in kw.items():
        m = m[m[k] == v]
    return m.iloc[0] if len(m) else None


def conclusion(df, scenes, sc_rows, baseline, reference):
    out = []
    ok = df[~df.failed]
    noise = float(ok.speed_spread.median()) if "speed_spread" in ok and ok.speed_spread.notna().any() else 0.0
    noise = max(noise, 0.05)  # a single run or a quiet machine still varies by a few per cent
    # the recommendation: the fastest setting whose worst error stays below 1e-9 on every
    # scene, leaving out the paper's economies (sparse hosts, forward-only crossing scans:
    # unsafe for some geometries even where this study saw no miss) and scaling factors
    # (a per-population choice: see the per-scene lines)
    by = ok.groupby("setting")
    cand = []
    for st, d in by:
        if len(d) < len(scenes):
            continue
        r0 = d.iloc[0]
        if r0.hosts != "dense" or r0.crossing_scan != "full" or float(r0.scale) != 1.0:
            continue
        if (d.worst_error > 1e-9).any() or (d["overlap_pairs_1e-9"] > 0).any():
            continue
        cand.append((float(d.speed_rel.min()), st))
    cand.sort(reverse=True)
    if cand:
        best_speed, best = cand[0]
        if best != baseline and best_speed < 1.0 + 2 * noise:
            close = ", ".join(f"`{c}`" for v, c in cand if v >= 1.0 - 2 * noise and c != baseline)
            out.append(f"* **Keep the baseline `{baseline}`**: no accurate setting is faster by more than the "
                       f"run-to-run noise ({noise * 100:.0f}% median spread of repeated speed runs); within noise "
                       f"of it: {close or 'none'}. Accurate = worst error (overlap depth, energy and momentum drift) "
                       "below 1e-9 on every scene.")
        else:
            out.append(f"* **Use `{best}`** when accuracy matters: the fastest setting whose worst error "
                       f"(overlap depth, energy and momentum drift) stays below 1e-9 on every scene; its slowest "
                       f"scene runs at {best_speed:.2f}x the baseline `{baseline}` (noise {noise * 100:.0f}%).")
    bad = ok[(ok.worst_error > 1e-9)].groupby("setting").worst_error.max().sort_values(ascending=False)
    if len(bad):
        out.append("* **Not for production** (worst error above 1e-9 somewhere): " +
                   ", ".join(f"`{st}` ({g(v)})" for st, v in bad.items()) + ".")
    if "first_mismatch" in ok:
        ab = ok[ok.first_mismatch == "abrupt"]
        if len(ab):
            out.append("* Histories that parted abruptly (the runs still agreed to under 1% of the matching "
                       "tolerance: a branch between near-simultaneous collisions of one disk, or a collision "
                       "skipped or found late): " + "; ".join(
                           f"`{r.setting}` on {r.scene} after {g(r.agree_collisions)} collisions (|dt| = "
                           f"{g(r.dt_before_mismatch)})" for r in ab.itertuples()) + ".")
    failed = df[df.failed]
    if len(failed):
        out.append("* Refused or broke down: " + "; ".join(
            f"`{r.setting}` on {r.scene}: {r.error}" for r in failed.itertuples()) + ".")
    for sc in scenes:
        d = ok[ok.scene == sc]
        b = pick(d, setting=baseline)
        ref = pick(d, setting=reference)
        if b is None:
            continue
        bits = [f"**{sc}** (n = {int(sc_rows[sc].n):,}, area fraction {sc_rows[sc].area_fraction:.3f}): "
                f"baseline {b.rate_cpu / 1e6:.2f} M collisions per CPU second"]
        if ref is not None:
            bits.append(f"long double costs {1 / ref.speed_rel:.1f}x")
        fl = pick(d, precision="float", root="stable", reset_every=0, kind="grid")
        if fl is not None:
            bits.append(f"float runs at {fl.speed_rel:.2f}x with overlaps up to {g(fl.overlap_depth_rel)} "
                        f"(relative), energy drift {g(fl.energy_drift_per_1e6)} per 10^6 collisions and agreement "
                        f"over {agree_text(fl)} collisions (double: {agree_text(b)})")
        tb = pick(d, precision="double", root="textbook", reset_every=0)
        if tb is not None:
            bits.append(f"the textbook root in double: overlaps {g(tb.overlap_depth_rel)}, agreement {agree_text(tb)}")
        resets = d[(d.precision == "float") & (d.root == "stable") & (d.reset_every > 0)]
        for _, r in resets.iterrows():
            bits.append(f"float with a reset every {r.reset_every:,} collisions: {r.speed_rel:.2f}x, overlaps "
                        f"{g(r.overlap_depth_rel)}")
        sp = pick(d, hosts="sparse")
        if sp is not None:
            bits.append(f"the paper's sparse hosts: {sp.speed_rel:.2f}x, overlaps {g(sp.overlap_depth_rel)}, "
                        f"{g(sp['overlap_pairs_1e-3'])} pairs deeper than 1e-3")
        fw = pick(d, crossing_scan="forward")
        if fw is not None:
            bits.append(f"forward-only crossing scans: {fw.speed_rel:.2f}x, overlaps {g(fw.overlap_depth_rel)}")
        speed_only = d[d.kind == "variation"]
        speed_only = speed_only[(speed_only.hosts == "dense") & (speed_only.crossing_scan == "full")]
        if len(speed_only):
            best = speed_only.sort_values("speed_rel", ascending=False).iloc[0]
            bits.append(f"of the speed-only knobs `{best.setting}` is fastest at {best.speed_rel:.2f}x "
                        f"(errors {g(best.worst_error)}: speed-only knobs change the order of arithmetic, not its precision)")
        if sc_rows[sc].monodisperse and b is not None and not math.isnan(b.pressure_err_rel):
            spread = sc_rows[sc].pressure_Z_spread
            bits.append(f"pressure Z = {b.pressure_Z:.4f} vs Henderson {sc_rows[sc].henderson_Z:.4f} "
                        f"({b.pressure_err_rel * 100:+.2f}%; spread over settings {g(spread)}: precision does not "
                        f"show in the pressure)")
        out.append("* " + "; ".join(bits) + ".")
    aps = [(sc, sc_rows[sc]) for sc in scenes]
    same = [sc for sc, r in aps if bool(r.allpairs_identical)]
    diff = [sc for sc, r in aps if not bool(r.allpairs_identical)]
    if same:
        out.append("* The reference is exact where checked: `allpairs` in long double produced the identical event "
                   "log (pairs and times to the last digit) on " +
                   ", ".join(f"{sc} ({int(sc_rows[sc].allpairs_collisions):,} collisions)" for sc in same) + ".")
    if diff:
        out.append("* **The all-pairs check failed** on " + ", ".join(
            f"{sc} (identical for {g(sc_rows[sc].allpairs_identical_prefix)} collisions)" for sc in diff) +
            ": the generalized method does not reproduce the all-pairs sequence there.")
    return "\n".join(out)


def machine_text():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = math.nan
    return f"{cpu}, {os.cpu_count()} cores, load average {load:.1f} when the report was written, {platform.system()}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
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
    df = pd.read_csv(a.table)
    od = pd.read_csv(a.observe)
    sdf = pd.read_csv(a.scenes)
    scenes = list(sdf.scene)
    sc_rows = {r.scene: r for r in sdf.itertuples()}
    figure(df, scenes, a.out_fig)
    figure_observe(od, a.out_fig_observe)
    md_dir = os.path.dirname(os.path.abspath(a.out_md))
    rel = lambda p: os.path.relpath(os.path.abspath(p), md_dir)  # noqa: E731
    try:
        rev = subprocess.run(["git", "-C", a.repo, "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True).stdout.strip() or "unknown"
    except OSError:
        rev = "unknown"
    n_set = df.setting.nunique()
    parts = [
        "# Speed against accuracy",
        "",
        f"Config `{a.config_name}` ({os.path.relpath(a.config_file, a.repo) if a.config_file else ''}), "
        f"repository {rev}, written {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')} on {machine_text()}. "
        f"{n_set} settings on {len(scenes)} scenes, all from one shared start state per scene; "
        "method: docs/TRADEOFF.md. Speed is collisions per CPU second of the event loop, relative to "
        f"the baseline `{a.baseline}` on the same scene; the reference is `{a.reference}`.",
        "",
        "## What to do",
        "",
        conclusion(df, scenes, sc_rows, a.baseline, a.reference),
        "",
        f"![accuracy against speed]({rel(a.out_fig)})",
        "",
        "## Settings",
        "",
        "Setting names: precision-root-r(reset interval), then any non-default speed knob (heap4, "
        "recheck, s = scaling factor) or paper's economy (sparse hosts, forward crossing scans). "
        "*agree*: collisions before the first reference collision without a counterpart (same pair, time within "
        "1e-3 mean free times); ≥: no mismatch in the window. *identical*: leading collisions with the same pairs "
        "in the same order. *overlap depth*: deepest overlap seen during the long run, relative to r_i + r_j. "
        "*Z err*: pressure against Henderson's equation of state.",
        "",
    ]
    for sc in scenes:
        r = sc_rows[sc]
        parts += [f"### {sc}", "",
                  f"n = {int(r.n):,}, box {r.box:g}, area fraction {r.area_fraction:.4f}, diameters "
                  f"{r.d_min:.3g} .. {r.d_max:.3g}; all-pairs check: "
                  f"{'identical' if bool(r.allpairs_identical) else 'DIFFERENT'} over "
                  f"{g(r.allpairs_collisions)} collisions (all-pairs long double: "
                  f"{r.allpairs_rate_cpu:,.0f} collisions per CPU second).", "",
                  table_md(df, sc, r), ""]
    parts += ["## What each observable costs", "",
              f"`hdmd run --observe X` on {od.scene.iloc[0] if len(od) else ''}, baseline setting; best of "
              f"{int(od.repeats.max()) if len(od) else 0} runs. A scene pays only for what it names.", "",
              f"![observable cost]({rel(a.out_fig_observe)})", "",
              "| observable | collisions per CPU second | extra time | samples |", "|---|---|---|---|"]
    for r in od.itertuples():
        parts.append(f"| {r.observable} | {r.rate_cpu:,.0f} | {r.overhead_rel * 100:+.1f}% | {r.samples} |")
    parts += ["", "Tables: `results/tradeoff/tradeoff.csv`, `results/tradeoff/observe_cost.csv`, "
              "`results/tradeoff/scenes.csv`.", ""]
    md = "\n".join(parts)
    atomic_write_text(a.out_md, md)
    # HTML: the same text, figures embedded
    try:
        import markdown

        body = markdown.markdown(md, extensions=["tables"])
    except ImportError:
        body = "<pre>" + md.replace("&", "&amp;").replace("<", "&lt;") + "</pre>"
    for fig in (a.out_fig, a.out_fig_observe):
        with open(fig, "rb") as f:
            data = base64.b64encode(f.read()).decode()
        body = body.replace(f'src="{rel(fig)}"', f'src="data:image/png;base64,{data}"')
    html = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>hdmd: speed against accuracy</title>"
            "<style>body{font-family:sans-serif;max-width:1300px;margin:2em auto;line-height:1.4}"
            "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:2px 6px}"
            "img{max-width:100%}</style></head><body>" + body + "</body></html>\n")
    atomic_write_text(a.out_html, html)
    return 0


if __name__ == "__main__":
    sys.exit(main())
