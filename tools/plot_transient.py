#!/usr/bin/python3
"""Deflection and force over time for several runs side by side (Fig. 13/14/16 style).

Usage: plot_transient.py OUT.png DIR:LABEL [DIR:LABEL ...]   (each DIR holds timeseries.csv)
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(out, runs):
    fig, axes = plt.subplots(2, len(runs), figsize=(6 * len(runs), 6.5), squeeze=False, sharex="col")
    for col, spec in enumerate(runs):
        path, _, label = spec.partition(":")
        d = np.genfromtxt(f"{path}/timeseries.csv", delimiter=",", names=True)
        axes[0][col].plot(d["t_s"], (d["x_m"] - d["u_x_m"]) * 1e6, lw=0.7, color="C0")
        axes[0][col].set_ylabel("deflection x - u (um)")
        axes[0][col].set_title(label or path, fontsize=10)
        axes[1][col].plot(d["t_s"], d["fx_n"], lw=0.7, color="C3")
        axes[1][col].set_ylabel("Fx (N)")
        axes[1][col].set_xlabel("time (s)")
        for r in range(2):
            axes[r][col].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: plot_transient.py OUT.png DIR:LABEL [DIR:LABEL ...]")
    main(sys.argv[1], sys.argv[2:])
