#!/usr/bin/python3
"""Forces, deflection, depth and the chatter indicator along a HIL run (dexelmill-hil).

Usage: plot_hil.py DIR   (reads DIR/servo.csv, writes DIR/hil.png)
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(out_dir):
    d = np.genfromtxt(f"{out_dir}/servo.csv", delimiter=",", names=True)
    t = d["t_s"]
    cut = np.nonzero(d["depth_m"] > 0)[0]
    lo, hi = (t[cut[0]] - 0.5, t[cut[-1]] + 0.5) if len(cut) else (t[0], t[-1])
    fig, ax = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    ax[0].plot(t, d["fx_n"], lw=0.6, label="Fx")
    ax[0].plot(t, d["fy_n"], lw=0.6, label="Fy")
    ax[0].set_ylabel("force on the tool (N)")
    ax[0].legend(loc="lower left")
    ax[1].plot(t, d["x_fb_mm"] * 1e3 - d["u_x_m"] * 1e6, lw=0.6, color="C0", label="x")
    ax[1].plot(t, d["y_fb_mm"] * 1e3 - d["u_y_m"] * 1e6, lw=0.6, color="C1", label="y")
    ax[1].set_ylabel("deflection fed back (um)")
    ax[1].legend(loc="lower left")
    ax[2].plot(t, d["depth_m"] * 1e3, color="C2", label="depth of cut (mm)")
    ax[2].plot(t, d["rpm"] / 100.0, color="C4", label="spindle (100 rpm)")
    ax[2].set_ylabel("depth, speed")
    ax[2].legend(loc="upper left")
    ax[3].fill_between(t, 0, d["chatter"], step="post", color="C3", alpha=0.5, label="chatter indicator")
    ax[3].plot(t, d["exec_time_ns"] / 1e3 / 50.0, lw=0.4, color="k", label="component time (50 us)")
    ax[3].set_ylabel("online")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper left")
    for a in ax:
        a.grid(alpha=0.3)
        a.set_xlim(lo, hi)
    fig.suptitle(f"dexelmill in LinuxCNC's servo loop: {out_dir}", fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/hil.png", dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
