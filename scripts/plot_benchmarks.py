#!/usr/bin/python3
"""Plots of the benchmark in the style of the paper's Figs. 5-7 (mean and standard deviation per method
against the swept parameter, after Grubbs' outlier test as the paper's toolbox does), from the summary
CSV files handeye_bench writes.

Usage: plot_benchmarks.py [DIR]   (default docs/benchmarks; reads synthetic_summary.csv and
real_subsets_summary.csv there and writes fig5.png, fig6a.png ... fig6e.png, fig7_<dataset>.png)
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLES = {
    "ata": ("tab:red", "o"),
    "idq": ("tab:blue", "s"),
    "tsai": ("tab:green", "^"),
    "park": ("tab:purple", "v"),
    "daniilidis": ("tab:brown", "D"),
    "opencv_tsai": ("tab:olive", "x"),
    "opencv_park": ("tab:pink", "+"),
    "opencv_horaud": ("tab:gray", "1"),
    "opencv_andreff": ("tab:cyan", "2"),
    "opencv_daniilidis": ("gold", "3"),
    "limit": ("black", None),
}


def style(config):
    key = config.split(" ")[0]
    color, marker = STYLES.get(key, ("tab:gray", "."))
    dashed = config.endswith(" none") and key in ("ata", "idq", "tsai", "park", "daniilidis") and " mono " in config
    if " mono " in config and key in ("ata", "idq", "tsai", "park", "daniilidis"):
        color = {"ata": "tab:orange"}.get(key, color)  # mono next to stereo: ATA mono in orange
    if key == "limit":
        return dict(color="black", linestyle="--" if "stereo" in config else ":", marker=None)
    if config.endswith(" pose") or config.endswith(" motion"):
        return dict(color=color, marker=marker, linestyle="-", linewidth=2.2)
    return dict(color=color, marker=marker, linestyle="--" if dashed else "-", linewidth=1.2)


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series(rows, key_x, configs, what):
    out = {}
    for c in configs:
        pts = [r for r in rows if r["config"] == c and r.get(what + "_mean_grubbs") not in ("", None)]
        pts.sort(key=lambda r: float(r[key_x]))
        xs = [float(r[key_x]) for r in pts]
        ms = [float(r[what + "_mean_grubbs"]) for r in pts]
        ss = [float(r[what + "_std_grubbs"]) for r in pts]
        if xs:
            out[c] = (xs, ms, ss)
    return out


def panel(ax, data, title, ylabel, xlabel, reference):
    # The y range follows the reference configuration (twice its largest mean + std); series whose mean
    # leaves that range are drawn clipped and marked "(off scale)" in the legend.
    if reference in data:
        top = 2.0 * max(m + s for m, s in zip(data[reference][1], data[reference][2]))
    else:
        top = max(max(m + s for m, s in zip(v[1], v[2])) for v in data.values())
    for i, (c, (xs, ms, ss)) in enumerate(data.items()):
        off = max(ms) > top
        span = (max(xs) - min(xs)) if len(xs) > 1 else 1.0
        shift = (i - len(data) / 2.0) * 0.004 * span
        ax.errorbar([x + shift for x in xs], ms, yerr=ss, capsize=2, markersize=4, elinewidth=0.7,
                    label=c + (" (off scale)" if off else ""), **style(c))
    if top > 0:
        ax.set_ylim(0.0, top)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)


def synthetic(out_dir):
    path = os.path.join(out_dir, "synthetic_summary.csv")
    if not os.path.exists(path):
        print("plot_benchmarks: no %s, synthetic plots skipped" % path)
        return
    rows = read(path)
    # Fig. 5: mono (red) vs stereo (green) per method, as the paper draws it.
    methods = ["ata", "idq", "tsai", "park", "daniilidis"]
    f5 = [r for r in rows if r["experiment"] == "fig5"]
    if f5:
        fig, axes = plt.subplots(2, len(methods), figsize=(16, 6.5))
        for j, m in enumerate(methods):
            for i, what in enumerate(["rot", "trans"]):
                ax = axes[i][j]
                for c, color in ((m + " mono none", "tab:red"), (m + " stereo none", "tab:green"),
                                 ("limit mono", "gray"), ("limit stereo", "black")):
                    s = series(f5, "x", [c], what).get(c)
                    if not s:
                        continue
                    ax.errorbar(s[0], s[1], yerr=s[2], capsize=2, markersize=3, color=color,
                                marker=None if c.startswith("limit") else "o",
                                linestyle="--" if c.startswith("limit") else "-", label=c)
                quantity = "rotation (deg)" if what == "rot" else "translation (mm)"
                ax.set_title("%s: %s" % (m.upper(), quantity), fontsize=9)
                ax.set_xlabel("noise (deg and mm, robot and camera)", fontsize=8)
                ax.tick_params(labelsize=7)
                ax.grid(alpha=0.3)
                if i == 0 and j == 0:
                    ax.legend(fontsize=7)
        fig.suptitle("Fig. 5 reproduction: mono (red) vs stereo (green), mean and std over trials (Grubbs)",
                     fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "fig5.png"), dpi=110)
        plt.close(fig)
    titles = {
        "fig6a": ("Fig. 6a: motion range", "motion range (deg and mm)"),
        "fig6b": ("Fig. 6b: number of motions", "motions (poses - 1)"),
        "fig6c": ("Fig. 6c: noise on the robot", "noise (deg and mm)"),
        "fig6d": ("Fig. 6d: noise on robot and camera", "noise (deg and mm)"),
        "fig6e": ("Fig. 6e: noise on robot, camera and stereo extrinsic", "noise (deg and mm)"),
    }
    for exp, (title, xlabel) in titles.items():
        er = [r for r in rows if r["experiment"] == exp]
        if not er:
            continue
        configs = []
        for r in er:
            if r["config"] not in configs:
                configs.append(r["config"])
        fig, axes = plt.subplots(1, 2, figsize=(14, 5.2))
        for ax, what, label in ((axes[0], "rot", "rotation error (deg)"), (axes[1], "trans", "translation error (mm)")):
            panel(ax, series(er, "x", configs, what), title + ": " + label, label, xlabel, "ata stereo none")
        axes[1].legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, exp + ".png"), dpi=110)
        plt.close(fig)


def real(out_dir):
    path = os.path.join(out_dir, "real_subsets_summary.csv")
    if not os.path.exists(path):
        print("plot_benchmarks: no %s, real-data plots skipped" % path)
        return
    rows = read(path)
    for ds in sorted(set(r["dataset"] for r in rows)):
        dr = [r for r in rows if r["dataset"] == ds]
        configs = []
        for r in dr:
            if r["config"] not in configs:
                configs.append(r["config"])
        fig, axes = plt.subplots(1, 2, figsize=(14, 5.2))
        for ax, what, label in ((axes[0], "rot", "rotation error (deg)"), (axes[1], "trans", "translation error (mm)")):
            panel(ax, series(dr, "N", configs, what), "%s: Eq. 30 prediction, %s" % (ds, label), label,
                  "N calibration samples (the rest validate)", "ata mono pose")
        axes[1].legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "fig7_%s.png" % ds), dpi=110)
        plt.close(fig)


def main():
    parser = argparse.ArgumentParser(prog="plot_benchmarks.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", nargs="?", default="docs/benchmarks",
                        help="the benchmark's output directory (default %(default)s)")
    out_dir = parser.parse_args().dir
    if not os.path.isdir(out_dir):
        print("plot_benchmarks: %s: no such directory" % out_dir, file=sys.stderr)
        return 1
    synthetic(out_dir)
    real(out_dir)
    print("plot_benchmarks: plots written to %s" % out_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
