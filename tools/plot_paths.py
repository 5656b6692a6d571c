#!/usr/bin/python3
"""Plots of `dexelmill validate paths`: the programmes' workpieces and the error of every case.

Usage: plot_paths.py DIR   (reads DIR/paths.json and DIR/<programme>/*.csv; writes DIR/errors.png,
DIR/programmes.png). Needs Debian's python3-matplotlib and python3-numpy.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
import numpy as np  # noqa: E402


def material(ax, run_dir, title):
    rows = []
    with open(os.path.join(run_dir, "workpiece.csv")) as f:
        for r in csv.DictReader(f):
            if r["axis"] == "x":
                rows.append((float(r["at_m"]), float(r["start_m"]), float(r["end_m"])))
    ys = sorted({y for y, _, _ in rows})
    h = (ys[1] - ys[0]) / 2 if len(ys) > 1 else 5e-4
    polys = [[(a * 1e3, (y - h) * 1e3), (b * 1e3, (y - h) * 1e3), (b * 1e3, (y + h) * 1e3), (a * 1e3, (y + h) * 1e3)]
             for y, a, b in rows if b > a]
    ax.add_collection(PolyCollection(polys, facecolors="0.72", edgecolors="none", label="material left"))
    d = np.genfromtxt(os.path.join(run_dir, "timeseries.csv"), delimiter=",", names=True)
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


def main(out):
    with open(os.path.join(out, "paths.json")) as f:
        rep = json.load(f)
    cases = rep["cases"]
    fig, ax = plt.subplots(figsize=(11, 4))
    ratio = [c["error_percent"] / c["bound_percent"] for c in cases]
    colors = ["C2" if c["pass"] else "C3" for c in cases]
    ax.bar(range(len(cases)), ratio, color=colors)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels([c["id"] for c in cases], rotation=90, fontsize=6)
    ax.set_ylabel("error / bound")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_title("validate paths: every case's error relative to its bound (below 1 passes)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors.png"), dpi=110)
    runs = [(c, t) for c, t in (("crossing_slots", "three crossing slots ([[path.segment]])"),
                                 ("pocket", "pocket.ngc through rs274 (hil.toml, pre-drilled hole at X300 Y0)"))
            if os.path.isdir(os.path.join(out, c))]
    fig, axes = plt.subplots(1, len(runs), figsize=(6 * len(runs), 5))
    for ax, (c, t) in zip(np.atleast_1d(axes), runs):
        material(ax, os.path.join(out, c), t)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "programmes.png"), dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_paths.py DIR")
    main(sys.argv[1])
