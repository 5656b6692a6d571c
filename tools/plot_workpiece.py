#!/usr/bin/python3
"""Draws the workpiece a `dexelmill run` left, with the tool path over it.

Usage: plot_workpiece.py DIR   (reads DIR/workpiece.csv and DIR/timeseries.csv, writes DIR/workpiece.png)
The material is filled from the dexels along x (one row per dexel: its material intervals); the
commanded tool-centre path is drawn on top.
Needs Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
import numpy as np  # noqa: E402


def main(out_dir: str) -> None:
    rows = []
    with open(f"{out_dir}/workpiece.csv") as f:
        for r in csv.DictReader(f):
            if r["axis"] == "x":
                rows.append((float(r["at_m"]), float(r["start_m"]), float(r["end_m"])))
    d = np.genfromtxt(f"{out_dir}/timeseries.csv", delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(10, 6))
    ys = sorted({y for y, _, _ in rows})
    # Each dexel stands for the strip half-way to its neighbours.
    half = {}
    for i, y in enumerate(ys):
        lo = (y + ys[i - 1]) / 2 if i > 0 else y - ((ys[1] - y) / 2 if len(ys) > 1 else 5e-4)
        hi = (y + ys[i + 1]) / 2 if i + 1 < len(ys) else y + ((y - ys[i - 1]) / 2 if len(ys) > 1 else 5e-4)
        half[y] = (lo, hi)
    polys = [[(a * 1e3, half[y][0] * 1e3), (b * 1e3, half[y][0] * 1e3), (b * 1e3, half[y][1] * 1e3),
              (a * 1e3, half[y][1] * 1e3)] for y, a, b in rows if b > a]
    ax.add_collection(PolyCollection(polys, facecolors="0.7", edgecolors="none", label="material"))
    ax.plot(d["u_x_m"] * 1e3, d["u_y_m"] * 1e3, color="C3", lw=1.0, label="tool centre (commanded)")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.legend(loc="upper right")
    ax.set_title(f"workpiece after the run: {out_dir}")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/workpiece.png", dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_workpiece.py DIR")
    main(sys.argv[1])
