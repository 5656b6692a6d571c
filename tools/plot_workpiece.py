#!/usr/bin/python3
"""Draws the workpiece a `dexelmill run` left, with the tool path over it.

Usage: plot_workpiece.py DIR   (reads DIR/workpiece.csv and DIR/timeseries.csv, writes DIR/workpiece.png)
The material is filled from the dexels along x (one row per dexel: its material intervals); the
commanded tool-centre path is drawn on top, solid where the tool cut. The view is zoomed onto the
region the tool cut in (25 mm around it). Needs Debian's python3-matplotlib and python3-numpy
(run with /usr/bin/python3).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
import numpy as np  # noqa: E402
from plot_data import read_columns  # noqa: E402


def draw(ax, run_dir, title):
    """The material left and the tool path of one run directory, on a matplotlib axis."""
    rows = []
    with open(os.path.join(run_dir, "workpiece.csv")) as f:
        for r in csv.DictReader(f):
            if r["axis"] == "x":
                rows.append((float(r["at_m"]), float(r["start_m"]), float(r["end_m"])))
    ys = sorted({y for y, _, _ in rows})
    # Each dexel stands for the strip half-way to its neighbours.
    half = {}
    for i, y in enumerate(ys):
        lo = (y + ys[i - 1]) / 2 if i > 0 else y - ((ys[1] - y) / 2 if len(ys) > 1 else 5e-4)
        hi = (y + ys[i + 1]) / 2 if i + 1 < len(ys) else y + ((y - ys[i - 1]) / 2 if len(ys) > 1 else 5e-4)
        half[y] = (lo, hi)
    polys = [[(a * 1e3, half[y][0] * 1e3), (b * 1e3, half[y][0] * 1e3), (b * 1e3, half[y][1] * 1e3),
              (a * 1e3, half[y][1] * 1e3)] for y, a, b in rows if b > a]
    ax.add_collection(PolyCollection(polys, facecolors="0.72", edgecolors="none", label="material left"))
    d = read_columns(os.path.join(run_dir, "timeseries.csv"), ["u_x_m", "u_y_m", "cutting_dexels"])
    cut = d["cutting_dexels"] > 0
    ax.plot(d["u_x_m"] * 1e3, d["u_y_m"] * 1e3, color="C0", lw=0.6, ls=":", label="tool centre")
    ax.plot(np.where(cut, d["u_x_m"], np.nan) * 1e3, np.where(cut, d["u_y_m"], np.nan) * 1e3, color="C3", lw=1.2,
            label="tool centre, cutting")
    if cut.any():
        r = 25.0
        x, y = d["u_x_m"][cut] * 1e3, d["u_y_m"][cut] * 1e3
        ax.set_xlim(x.min() - r, x.max() + r)
        ax.set_ylim(y.min() - r, y.max() + r)
    else:
        ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=7)


def main(out_dir: str) -> None:
    fig, ax = plt.subplots(figsize=(9, 6))
    draw(ax, out_dir, f"workpiece after the run: {out_dir}")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/workpiece.png", dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_workpiece.py DIR")
    main(sys.argv[1])
