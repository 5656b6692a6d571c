#!/usr/bin/python3
"""Draws the workpiece a `dexelmill run` left, with the tool path over it.

Usage: plot_workpiece.py DIR   (reads DIR/workpiece.csv and DIR/timeseries.csv, writes DIR/workpiece.png)
Each dexel is drawn as its material interval; the commanded tool-centre path on top.
Needs Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
import numpy as np  # noqa: E402


def main(out_dir: str) -> None:
    w = np.atleast_1d(np.genfromtxt(f"{out_dir}/workpiece.csv", delimiter=",", names=True))
    d = np.genfromtxt(f"{out_dir}/timeseries.csv", delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(10, 6))
    keep = w["x_start_m"] < w["x_end_m"]
    segs = [[(a * 1e3, y * 1e3), (b * 1e3, y * 1e3)] for y, a, b in zip(w["y_m"][keep], w["x_start_m"][keep], w["x_end_m"][keep])]
    ax.add_collection(LineCollection(segs, colors="0.55", linewidths=0.6, label="material (one line per dexel)"))
    ax.plot(d["u_x_m"] * 1e3, d["u_y_m"] * 1e3, color="C3", lw=1.2, label="tool centre (commanded)")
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
