#!/usr/bin/python3
"""The chatter control of a run (dexelmill run --control, or a HIL record with the control wired):
deflection with the online chatter flag, spindle speed against the stable speed, force against the
limit, feed scale and depth.

Usage: plot_control.py DIR   (reads DIR/timeseries.csv and DIR/control.csv, writes DIR/control.png)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def shade(ax, t, flag, label=None):
    """Shades the spans where flag is set."""
    on = np.flatnonzero(np.diff(np.concatenate(([0], flag.astype(int), [0]))))
    for k, (a, b) in enumerate(zip(on[0::2], on[1::2])):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color="C3", alpha=0.15, lw=0, label=label if k == 0 else None)


def main(out_dir):
    ts = np.genfromtxt(os.path.join(out_dir, "timeseries.csv"), delimiter=",", names=True)
    c = np.genfromtxt(os.path.join(out_dir, "control.csv"), delimiter=",", names=True)
    n = min(len(ts), len(c))
    ts, c = ts[:n], c[:n]
    t = c["t_s"]
    limit = None
    summary = os.path.join(out_dir, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            limit = json.load(f).get("control", {}).get("adaptive_feed", {}).get("force_limit_n")
    flag = c["chatter"] > 0.5
    fig, ax = plt.subplots(4, 1, figsize=(11, 11), sharex=True)
    ax[0].plot(t, (ts["x_m"] - ts["u_x_m"]) * 1e6, lw=0.5, label="x")
    ax[0].plot(t, (ts["y_m"] - ts["u_y_m"]) * 1e6, lw=0.5, label="y")
    shade(ax[0], t, flag, "online chatter flag")
    ax[0].set_ylabel("deflection (um)")
    ax[0].legend(loc="upper left")
    ax[1].plot(t, c["programmed_rpm"], lw=1.0, ls="--", color="0.5", label="programmed")
    ax[1].plot(t, c["rpm"], lw=1.2, color="C0", label="spindle")
    ax[1].plot(t, c["stable_rpm"], lw=0.8, color="C2", label="stable speed at the present depth")
    shade(ax[1], t, flag)
    ax[1].set_ylabel("spindle speed (rev/min)")
    ax[1].legend(loc="upper left")
    ax[2].plot(t, c["force_n"], lw=0.8, color="C1", label="|F| over a tooth period")
    if limit:
        ax[2].axhline(limit, color="k", lw=0.8, ls="--", label=f"limit {limit:g} N")
        ax[2].axhspan(0.95 * limit, 1.05 * limit, color="k", alpha=0.08, lw=0, label="5 %")
    ax[2].set_ylabel("force (N)")
    ax[2].legend(loc="upper left")
    ax[3].plot(t, c["feed_scale"], lw=1.0, color="C4", label="feed scale")
    ax[3].set_ylabel("feed scale")
    ax[3].set_ylim(0, 1.1)
    d = ax[3].twinx()
    d.plot(t, c["depth_m"] * 1e3, lw=0.8, color="C5", label="depth")
    top = 3.0 * max(c["depth_m"].max(), 1e-6) * 1e3  # the table marks "no chatter in range" by 1 m
    d.plot(t, np.minimum(c["critical_depth_m"] * 1e3, top), lw=0.8, ls=":", color="C5", label="critical depth at the speed")
    d.set_ylabel("depth (mm)")
    h1, l1 = ax[3].get_legend_handles_labels()
    h2, l2 = d.get_legend_handles_labels()
    ax[3].legend(h1 + h2, l1 + l2, loc="lower left")
    ax[3].set_xlabel("t (s)")
    fig.suptitle("chatter control (dexelmill)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "control.png"), dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
