#!/usr/bin/python3
"""Stability lobe diagram: critical depth against spindle speed, optionally with simulated points.

Usage: plot_lobes.py OUT.png LOBES.csv [LOBES.csv ...] [--points POINTS.csv] [--title TEXT]
LOBES.csv: rpm,critical_depth_m,chatter_frequency_rad_s,method
POINTS.csv: rpm,depth_m,stable (1/0)
"""
import argparse
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"zoa": ("k", "-", 1.8), "sdm": ("C0", "--", 1.4), "time-domain": ("C3", "-", 1.2)}


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("lobes", nargs="+")
    p.add_argument("--points")
    p.add_argument("--title", default="Stability lobes")
    p.add_argument("--ymax", type=float, help="top of the depth axis (mm); default from the curves")
    a = p.parse_args()
    fig, ax = plt.subplots(figsize=(10, 5.5))
    top = 0.0
    for path in a.lobes:
        rows = read(path)
        if not rows:
            continue
        method = rows[0]["method"]
        rpm = [float(r["rpm"]) for r in rows]
        depth = [float(r["critical_depth_m"]) * 1e3 for r in rows]
        finite = [d for d in depth if math.isfinite(d)]
        top = max(top, min(max(finite, default=0.0), 3 * min(finite, default=1.0)))
        color, ls, lw = STYLE.get(method, ("C2", "-", 1.2))
        if len(rows) < 20:  # a few computed speeds: points, not a line drawn across the lobes
            ax.plot(rpm, depth, color=color, ls="none", marker="o", ms=6, label=method)
        else:
            ax.plot(rpm, depth, color=color, ls=ls, lw=lw, label=method)
    if a.points:
        pts = read(a.points)
        st = [(float(r["rpm"]), float(r["depth_m"]) * 1e3) for r in pts if r["stable"] == "1"]
        un = [(float(r["rpm"]), float(r["depth_m"]) * 1e3) for r in pts if r["stable"] != "1"]
        if st:
            ax.scatter(*zip(*st), marker="o", s=18, facecolors="none", edgecolors="C2", label="simulated: stable")
        if un:
            ax.scatter(*zip(*un), marker="x", s=18, color="C3", label="simulated: chatter")
        top = max(top, max(d for _, d in st + un))
    ax.set_ylim(0, a.ymax if a.ymax else (top * 1.05 if top > 0 else None))
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("critical depth of cut (mm)")
    ax.set_title(a.title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
