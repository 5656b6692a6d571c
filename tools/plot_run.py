#!/usr/bin/python3
"""Plots a `dexelmill run` output directory: forces, torque, deflection and dexel count over time.

Usage: plot_run.py DIR   (reads DIR/timeseries.csv, writes DIR/forces.png)
Needs Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plot_data import read_columns  # noqa: E402


# A line of more points than this is drawn as its envelope: the least and the largest value in each
# of BINS / 2 bins of time, which is what a line of that many points looks like at this size.
BINS = 4000


def envelope(t, *ys):
    """t and each y reduced to the min/max pairs of BINS / 2 bins (unchanged when short)."""
    n = len(t)
    if n <= BINS:
        return (t,) + ys
    bins = BINS // 2
    edges = np.linspace(0, n, bins + 1).astype(int)
    tt = np.repeat(t[edges[:-1]], 2)
    out = [tt]
    for y in ys:
        lo = np.minimum.reduceat(y, edges[:-1])
        hi = np.maximum.reduceat(y, edges[:-1])
        out.append(np.column_stack([lo, hi]).ravel())
    return tuple(out)


def main(out_dir: str) -> None:
    c = read_columns(f"{out_dir}/timeseries.csv",
                     ["t_s", "fx_n", "fy_n", "torque_nm", "x_m", "u_x_m", "y_m", "u_y_m", "dexels", "cutting_dexels"])
    t, fx, fy, torque, dx, dy, dexels, cutting = envelope(
        c["t_s"], c["fx_n"], c["fy_n"], c["torque_nm"], (c["x_m"] - c["u_x_m"]) * 1e6, (c["y_m"] - c["u_y_m"]) * 1e6,
        c["dexels"], c["cutting_dexels"])
    d = {"t_s": t, "fx_n": fx, "fy_n": fy, "torque_nm": torque, "dexels": dexels, "cutting_dexels": cutting}
    fig, ax = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    ax[0].plot(d["t_s"], d["fx_n"], lw=0.8, label="Fx")
    ax[0].plot(d["t_s"], d["fy_n"], lw=0.8, label="Fy")
    ax[0].set_ylabel("force on the tool (N)")
    ax[0].legend(loc="lower left")
    ax[0].grid(alpha=0.3)
    ax[1].plot(d["t_s"], d["torque_nm"], lw=0.8, color="C2")
    ax[1].set_ylabel("torque (N m)")
    ax[1].grid(alpha=0.3)
    ax[2].plot(d["t_s"], dx, lw=0.7, color="C0", label="x - u_x")
    ax[2].plot(d["t_s"], dy, lw=0.7, color="C1", label="y - u_y")
    ax[2].set_ylabel("deflection (um)")
    ax[2].legend(loc="lower left")
    ax[2].grid(alpha=0.3)
    ax[3].plot(d["t_s"], d["dexels"], lw=1.0, color="C3", label="dexels")
    ax[3].plot(d["t_s"], d["cutting_dexels"], lw=0.6, color="C4", label="cutting dexels")
    ax[3].set_ylabel("count")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="center right")
    ax[3].grid(alpha=0.3)
    fig.suptitle(f"dexelmill run: {out_dir}")
    # Fixed margins (tight_layout would draw the figure once more to measure it: a third of the time).
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.05, top=0.95, hspace=0.08)
    fig.savefig(f"{out_dir}/forces.png", dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py DIR")
    main(sys.argv[1])
