#!/usr/bin/python3
"""Figures from the tidy data `sarbench plot` writes (DIR/data/*.json), with matplotlib (Agg, headless).

    /usr/bin/python3 results/plots/sarbench_plots.py [--format pdf,png,svg] -o DIR DATA.json...

Edit this file to restyle a figure, then rerun it on the same data: `sarbench plot` only extracts data
from reports and calls this script. Output is deterministic (no dates in PDF/SVG metadata, a fixed SVG
hash salt), sized for a two-column paper (3.5 in single column, 7.2 in double), with the colour-blind-safe
Okabe-Ito palette and units on every axis.
"""
import argparse
import json
import math
import os
import sys

OKABE_ITO = ["#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442", "#000000"]
SINGLE, DOUBLE = 3.5, 7.2  # inches


def setup():
    try:
        import matplotlib
    except ImportError:
        sys.exit("sarbench_plots.py: matplotlib is missing for %s: install python3-matplotlib "
                 "(apt-get install python3-matplotlib)" % sys.executable)
    matplotlib.use("Agg")
    import warnings
    warnings.filterwarnings("ignore", category=RuntimeWarning)  # empty samples are drawn as NaN on purpose
    import matplotlib.pyplot as plt
    from cycler import cycler
    plt.rcParams.update({
        "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7,
        "xtick.labelsize": 7, "ytick.labelsize": 7, "axes.prop_cycle": cycler(color=OKABE_ITO),
        "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.5, "lines.linewidth": 1.2,
        "savefig.dpi": 300, "savefig.bbox": "tight", "pdf.fonttype": 42, "svg.hashsalt": "sarbench",
        "figure.constrained_layout.use": True,
    })
    return plt


def save(plt, fig, out_dir, name, formats):
    paths = []
    for fmt in formats:
        meta = {"png": {"Software": None}, "pdf": {"CreationDate": None, "ModDate": None, "Producer": None},
                "svg": {"Date": None}}[fmt]
        path = os.path.join(out_dir, "%s.%s" % (name, fmt))
        fig.savefig(path, format=fmt, metadata=meta)
        paths.append(path)
    plt.close(fig)
    return paths


def trajectory(plt, d):
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import ListedColormap
    m = d["map"]
    grid = np.array([[int(c) for c in row] for row in m["rows"]])
    x0, y0, res = m["origin"][0], m["origin"][1], m["resolution"]
    extent = [x0, x0 + m["width"] * res, y0, y0 + m["height"] * res]
    fig, ax = plt.subplots(figsize=(SINGLE, SINGLE * m["height"] / max(m["width"], 1) + 0.5))
    ax.imshow(grid, origin="lower", extent=extent, cmap=ListedColormap(["#FFFFFF", "#C8C8C8", "#404040"]),
              vmin=0, vmax=2, interpolation="nearest")
    if d["path"]:
        p = np.array(d["path"])
        ax.plot(p[:, 0], p[:, 1], "--", color="#000000", lw=0.8, label="front-end path")
    if d["samples"]:  # a plan without the optimizer has its front-end path only
        cp = np.array(d["control_points"])
        ax.plot(cp[:, 0], cp[:, 1], ".", color=OKABE_ITO[3], ms=2.5, label="control points")
        pts = np.array([s["p"] for s in d["samples"]])
        speed = np.array([s["speed"] for s in d["samples"]])
        segs = np.stack([pts[:-1, :2], pts[1:, :2]], axis=1)
        lc = LineCollection(segs, cmap="viridis", norm=plt.Normalize(0, max(d["max_vel"], speed.max())), lw=1.6)
        lc.set_array(0.5 * (speed[:-1] + speed[1:]))
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="speed (m/s)", shrink=0.8)
    ax.plot(*d["start"][:2], "^", color=OKABE_ITO[2], ms=6, label="start")
    ax.plot(*d["goal"][:2], "*", color=OKABE_ITO[1], ms=8, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.grid(False)
    wide = m["width"] > 2 * m["height"]  # the legend fits on one line above the map
    ax.set_title("%s\nobstacles at z %.1f-%.1f m, grey: inflated %.2f m" % (d["title"], m["z_range"][0], m["z_range"][1],
                                                                            m["inflation_m"]), pad=16 if wide else 28)
    # Above the map, not on it: a legend inside the axes hid the start marker and tick labels.
    ax.legend(ncol=4 if wide else 2, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False, handlelength=1.5,
              columnspacing=1.0)
    return fig


def profiles(plt, d):
    import numpy as np
    t = np.array([s["t"] for s in d["samples"]])
    fig, axes = plt.subplots(2, 1, figsize=(SINGLE, 3.6), sharex=True)
    for ax, key, limit, unit, name in ((axes[0], "v", d["max_vel"], "m/s", "velocity"),
                                       (axes[1], "a", d["max_acc"], "m/s$^2$", "acceleration")):
        x = np.array([s[key] for s in d["samples"]])
        ax.plot(t, np.linalg.norm(x, axis=1), color="#000000", label="norm")
        for i, axis in enumerate("xyz"):
            ax.plot(t, x[:, i], color=OKABE_ITO[i], lw=0.9, label=axis)
        ax.axhline(limit, color=OKABE_ITO[3], ls=":", lw=1, label="limit per axis")
        ax.axhline(-limit, color=OKABE_ITO[3], ls=":", lw=1)
        ax.set_ylabel("%s (%s)" % (name, unit))
    axes[1].set_xlabel("time (s)")
    axes[0].legend(ncol=5, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.suptitle(d["title"], fontsize=8)
    return fig


def planners(plt, d):
    cs = d["configs"]
    labels = [c["label"] for c in cs]
    second = "duration_s" if any(c["duration_s"] for c in cs) else "length_m"
    # Missions: planning time summed over the mission's replans, and the mission's duration.
    modes = {c.get("mode", "plan") for c in cs}
    plans, missions = modes == {"plan"}, modes == {"mission"}
    fig, axes = plt.subplots(1, 3, figsize=(DOUBLE, 2.4))
    data = [[1e3 * t for t in c["time_s"]] or [math.nan] for c in cs]
    axes[0].boxplot(data, labels=labels, showfliers=True, flierprops={"markersize": 2})
    axes[0].set_yscale("log")
    axes[0].set_ylabel("planning time (ms, log)" if plans else "planning per mission (ms, log)" if missions
                       else "planning time (ms, log;\nmissions: per mission)")
    axes[1].boxplot([c[second] or [math.nan] for c in cs], labels=labels, flierprops={"markersize": 2})
    if second == "length_m":
        axes[1].set_ylabel("path length (m)" if plans else "distance flown (m)" if missions
                           else "path length or distance flown (m)")
    else:
        axes[1].set_ylabel("trajectory duration (s)" if plans else "mission duration (s)" if missions
                           else "trajectory or mission duration (s)")
    rates = [c["success_rate"] for c in cs]
    # Clamped at 0: a Wilson bound computed in floating point can lie a rounding error inside the rate.
    err = [[max(0.0, r - c["success_ci95"][0]) for r, c in zip(rates, cs)],
           [max(0.0, c["success_ci95"][1] - r) for r, c in zip(rates, cs)]]
    axes[2].bar(range(len(cs)), rates, yerr=err, color=OKABE_ITO[0], capsize=2)
    axes[2].set_xticks(range(len(cs)), labels)
    axes[2].set_ylim(0, 1.05)
    axes[2].set_ylabel("success rate (Wilson 95 %)")
    for ax in axes:
        ax.tick_params(axis="x", labelrotation=45)
        for lab in ax.get_xticklabels():
            lab.set_horizontalalignment("right")
    fig.suptitle(d["title"], fontsize=8)
    return fig


def table2(plt, d):
    import numpy as np
    rows = d["rows"]
    labels = [r["label"] for r in rows]
    x = np.arange(len(rows))
    fig, axes = plt.subplots(1, 2, figsize=(DOUBLE, 2.5))

    def bars(ax, series, width):
        for i, (key, name, colour) in enumerate(series):
            med = [r[key]["median"] if r.get(key) else math.nan for r in rows]
            lo = [max(0.0, m - r[key]["ci95"][0]) if r.get(key) else 0 for m, r in zip(med, rows)]
            hi = [max(0.0, r[key]["ci95"][1] - m) if r.get(key) else 0 for m, r in zip(med, rows)]
            ax.bar(x + (i - (len(series) - 1) / 2) * width, med, width, yerr=[lo, hi], capsize=2, color=colour, label=name)

    def present(series):  # only the series some row has: plan rows and closed-loop mission rows differ
        return [s for s in series if any(r.get(s[0]) for r in rows)]

    times = present([("plan_time_s", "planning", OKABE_ITO[5]), ("kinematic_mission_time_s", "planning + L/v_max", OKABE_ITO[0]),
                     ("mission_time_s", "planning + flight", OKABE_ITO[2]),
                     ("wall_planning_seconds", "mission: planning", OKABE_ITO[6]),
                     ("hover_before_motion_s", "mission: hover at start", OKABE_ITO[4]),
                     ("mission_duration_s", "mission: duration", OKABE_ITO[1])])
    bars(axes[0], times, 0.8 / max(len(times), 1))
    paper_t = [r["paper"]["time_s"] if r["paper"] else math.nan for r in rows]
    axes[0].scatter(x, paper_t, marker="D", color=OKABE_ITO[3], zorder=3, s=14, label="paper (time)")
    axes[0].set_ylabel("time (s)")
    speeds = present([("mean_speed_mps", "sarbench: length / duration", OKABE_ITO[0]),
                      ("average_speed_mps", "mission: distance / duration", OKABE_ITO[1])])
    bars(axes[1], speeds, 0.5 if len(speeds) == 1 else 0.35)
    paper_v = [r["paper"]["speed_mps"] if r["paper"] else math.nan for r in rows]
    axes[1].scatter(x, paper_v, marker="D", color=OKABE_ITO[3], zorder=3, s=14, label="paper (speed)")
    axes[1].set_ylabel("mean speed (m/s)")
    for ax in axes:
        ax.set_xticks(x, labels, rotation=45, ha="right")
        ax.set_ylim(0, 1.7 * ax.get_ylim()[1])  # headroom for the legend
        ax.legend(loc="upper right", ncol=2 if len(ax.get_legend_handles_labels()[0]) > 3 else 1)
    fig.suptitle("Table II: %s (medians, bootstrap 95 %% intervals)" % d["title"], fontsize=8)
    return fig


def bidir(plt, d):
    fig, axes = plt.subplots(1, 2, figsize=(DOUBLE, 3.0))
    worlds = sorted({p["world"] for p in d["points"]})
    for ax, key, scale, unit in ((axes[0], "expansions", 1.0, "expansions"), (axes[1], "time_s", 1e3, "search time (ms)")):
        lo, hi = math.inf, 0
        for i, w in enumerate(worlds):
            xs = [max(scale * p["astar_" + key], 1e-6) for p in d["points"] if p["world"] == w]
            ys = [max(scale * p["bidir_" + key], 1e-6) for p in d["points"] if p["world"] == w]
            ax.scatter(xs, ys, s=5, alpha=0.7, color=OKABE_ITO[i % len(OKABE_ITO)], label=w, linewidths=0)
            lo, hi = min(lo, *xs, *ys), max(hi, *xs, *ys)
        ax.plot([lo, hi], [lo, hi], color="#000000", lw=0.8, label="equal")
        ax.plot([lo, hi], [0.5 * lo, 0.5 * hi], ":", color=OKABE_ITO[3], lw=0.8, label="50 % less (paper)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("%s: %s" % (d["astar"], unit))
        ax.set_ylabel("%s: %s" % (d["bidir"], unit))
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(loc="upper left", markerscale=2)
    fig.suptitle("Bidirectional A* against A*, per query", fontsize=8)
    return fig


def bidir_bound(plt, d):
    """Expansions relative to A*'s per query (left), and their distribution (right)."""
    fig, axes = plt.subplots(1, 2, figsize=(DOUBLE, 3.0))
    pts = [p for p in d["points"] if p["astar"] > 0]
    series = [("lower bound (any front-to-end search)", "bound", "#000000")]
    series += [(n, n, OKABE_ITO[(i + 1) % len(OKABE_ITO)]) for i, n in enumerate(d["searches"])]
    for label, key, color in series:
        xs = [p["astar"] for p in pts if key in p]
        ys = [max(p[key] / p["astar"], 1e-3) for p in pts if key in p]
        axes[0].scatter(xs, ys, s=6, alpha=0.75, color=color, label=label, linewidths=0)
        ys = sorted(ys)
        axes[1].step(ys, [(i + 1) / len(ys) for i in range(len(ys))], where="post", color=color, lw=1.0, label=label)
    axes[0].axhline(0.5, ls=":", color=OKABE_ITO[3], lw=0.8)
    axes[1].axvline(0.5, ls=":", color=OKABE_ITO[3], lw=0.8)
    axes[0].axhline(1.0, color="#777777", lw=0.6)
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("A* expansions")
    axes[0].set_ylabel("expansions / A*'s (dotted: the paper's 50 %)")
    axes[1].set_xscale("log")
    axes[1].set_xlabel("expansions / A*'s")
    axes[1].set_ylabel("share of queries")
    axes[1].legend(loc="lower right", fontsize=6)
    fig.suptitle("%s: how far below A* can a bidirectional search go? (%d queries)" % (d["title"], len(pts)), fontsize=8)
    return fig


def detection(plt, d):
    rec = d["recall_thresholds"]
    curves = [c for c in d["pr_curves"] if c["iou"] == 0.5]
    ap = {c["name"]: c["AP"] for c in d["per_class"] if c["AP"] is not None and c["AP"] >= 0}
    top = sorted(ap, key=lambda n: -ap[n])[:8]
    fig = plt.figure(figsize=(DOUBLE, 2.7))
    grid = fig.add_gridspec(1, 3)
    # Per class (IoU 0.50, all sizes) as small multiples: on one axes, curves at precision 1 hid one another.
    cells = grid[0].subgridspec(2, 4)
    for i, name in enumerate(top):
        ax = fig.add_subplot(cells[i // 4, i % 4])
        c = next(c for c in curves if c["name"] == name and c["area"] == "all")
        prec = [math.nan if p is None else p for p in c["precision"]]
        ap50 = sum(0.0 if p is None else p for p in c["precision"]) / len(c["precision"])
        ax.plot(rec, prec, color=OKABE_ITO[i % 8], lw=0.9)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.05)
        ax.set_xticks([0, 1])
        ax.set_yticks([0, 1])
        ax.tick_params(labelsize=5, length=2, pad=1)
        if i % 4:
            ax.set_yticklabels([])
        else:
            ax.set_ylabel("precision", fontsize=6, labelpad=1)
        if i < 4:
            ax.set_xticklabels([])
        else:
            ax.set_xlabel("recall", fontsize=6, labelpad=1)
        ax.set_title("%s\nAP50 %.2f" % (name[:10], ap50), fontsize=5, pad=2)
    axes = [None, fig.add_subplot(grid[1]), fig.add_subplot(grid[2])]
    for i, area in enumerate(["all", "small", "medium", "large"]):
        cs = [c for c in curves if c["area"] == area]
        mean = []
        for r in range(len(rec)):
            vals = [c["precision"][r] for c in cs if c["precision"][r] is not None]
            mean.append(sum(vals) / len(vals) if vals else math.nan)
        axes[1].plot(rec, mean, color=OKABE_ITO[i], label=area)
    axes[1].set_title("mean over classes, IoU 0.50, by size")
    axes[1].set_xlabel("recall")
    axes[1].set_ylabel("precision")
    axes[1].set_xlim(0, 1)
    axes[1].set_ylim(0, 1.02)
    axes[1].legend(loc="lower left", fontsize=6)
    names = sorted(ap, key=lambda n: -ap[n])[:20]
    ci = {c["name"]: c["AP_ci95"] for c in d["per_class"] if c.get("AP_ci95")}
    xerr = None
    if all(n in ci for n in names) and names:
        xerr = [[max(0.0, ap[n] - ci[n][0]) for n in names], [max(0.0, ci[n][1] - ap[n]) for n in names]]
    axes[2].barh(range(len(names)), [ap[n] for n in names], xerr=xerr, color=OKABE_ITO[0], capsize=1.5,
                 error_kw={"elinewidth": 0.6})
    axes[2].set_yticks(range(len(names)), names, fontsize=6)
    axes[2].invert_yaxis()
    axes[2].set_xlabel("AP@[.50:.95]")
    axes[2].set_title("AP per class (top %d%s)" % (len(names), ", image bootstrap 95 %" if xerr else ""))
    return fig


def mission(plt, d):
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import ListedColormap
    m = d["map"]
    truth = np.array([[int(c) for c in row] for row in m["rows"]])
    sensed = np.array([[int(c) for c in row] for row in d["sensed_rows"]])
    # 0 free, 1 true obstacle never sensed, 2 inflated, 3 sensed obstacle
    img = np.where(sensed == 2, 3, np.where(truth == 2, 1, np.where(truth == 1, 2, 0)))
    x0, y0, res = m["origin"][0], m["origin"][1], m["resolution"]
    extent = [x0, x0 + m["width"] * res, y0, y0 + m["height"] * res]
    fig, ax = plt.subplots(figsize=(DOUBLE, DOUBLE * m["height"] / max(m["width"], 1) + 0.8))
    ax.imshow(img, origin="lower", extent=extent, interpolation="nearest", vmin=0, vmax=3,
              cmap=ListedColormap(["#FFFFFF", "#D9D9D9", "#EFEFEF", "#404040"]))
    for e in d["events"]:
        if e["path"]:
            p = np.array(e["path"])
            ax.plot(p[:, 0], p[:, 1], "-", color=OKABE_ITO[5], lw=0.5, alpha=0.6)
    pts = np.array([s["p"] for s in d["states"]])
    speed = np.array([np.linalg.norm(s["v"]) for s in d["states"]])
    segs = np.stack([pts[:-1, :2], pts[1:, :2]], axis=1)
    lc = LineCollection(segs, cmap="viridis", norm=plt.Normalize(0, max(2.0, speed.max())), lw=1.6)
    lc.set_array(0.5 * (speed[:-1] + speed[1:]))
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="speed (m/s)", shrink=0.7)
    starts = np.array([e["start"][:2] for e in d["events"] if e.get("start") and e["status"] == "ok"] or np.zeros((0, 2)))
    fails = np.array([e["start"][:2] for e in d["events"] if e.get("start") and e["status"] != "ok"] or np.zeros((0, 2)))
    if len(starts):
        ax.plot(starts[:, 0], starts[:, 1], "o", ms=2.5, color=OKABE_ITO[1], label="replans")
    if len(fails):
        ax.plot(fails[:, 0], fails[:, 1], "x", ms=4, color=OKABE_ITO[3], label="failed plans")
    ax.plot(*d["start"][:2], "^", color=OKABE_ITO[2], ms=6, label="start")
    ax.plot(*d["goal"][:2], "*", color=OKABE_ITO[1], ms=8, label="goal")
    ax.plot([], [], "-", color=OKABE_ITO[5], lw=0.8, label="front-end paths")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.grid(False)
    mt = d["metrics"]
    ax.set_title("%s: %.1f s, %.1f m, %.2f m/s, %d replans (dark: sensed obstacles; light: never seen)" % (
        d["title"], mt["mission_duration_s"], mt["distance_m"], mt["average_speed_mps"], mt["replans"]))
    ax.legend(loc="upper left", fontsize=6, framealpha=0.8)
    return fig


FIGURES = {"mission": mission, "trajectory": trajectory, "profiles": profiles, "planners": planners, "table2": table2, "bidir": bidir,
           "bidir-bound": bidir_bound,
           "detection": detection}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", nargs="+", help="figure data written by sarbench plot (DIR/data/*.json)")
    ap.add_argument("-o", "--output", required=True, help="output folder")
    ap.add_argument("--format", default="pdf,png", help="comma-separated: pdf, png, svg")
    a = ap.parse_args()
    formats = [f for f in a.format.split(",") if f]
    for f in formats:
        if f not in ("pdf", "png", "svg"):
            sys.exit("sarbench_plots.py: --format: expected pdf, png or svg, got '%s'" % f)
    plt = setup()
    os.makedirs(a.output, exist_ok=True)
    for path in a.data:
        try:
            with open(path) as fh:
                d = json.load(fh)
            fig = FIGURES[d["figure"]](plt, d)
        except Exception as e:  # one line, not a traceback
            sys.exit("sarbench_plots.py: %s: cannot draw (%s: %s)" % (path, type(e).__name__, e))
        for p in save(plt, fig, a.output, d["name"], formats):
            print(p)


if __name__ == "__main__":
    main()
