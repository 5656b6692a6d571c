#!/usr/bin/python3
"""Plots of `dexelmill validate paths`: the programmes' workpieces and the error of every case.

Usage: plot_paths.py DIR   (reads DIR/paths.json and DIR/<programme>/*.csv; writes DIR/errors.png,
DIR/programmes.png). Needs Debian's python3-matplotlib and python3-numpy.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from plot_workpiece import draw  # noqa: E402  (tools/, the script's own directory)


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
        draw(ax, os.path.join(out, c), t)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "programmes.png"), dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_paths.py DIR")
    main(sys.argv[1])
