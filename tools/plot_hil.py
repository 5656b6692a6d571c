#!/usr/bin/python3
"""Forces, deflection, depth and the chatter indicator along a HIL run (dexelmill-hil).

Usage: plot_hil.py DIR   (reads DIR/servo.csv, writes DIR/hil.png)
"""
import json
import os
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
    fig, ax = plt.subplots(5, 1, figsize=(11, 12), sharex=True)
    ax[0].plot(t, d["fx_n"], lw=0.6, label="Fx")
    ax[0].plot(t, d["fy_n"], lw=0.6, label="Fy")
    if "force_n" in d.dtype.names and os.path.exists(f"{out_dir}/replay.json") and \
            "adaptive_feed" in json.load(open(f"{out_dir}/replay.json")).get("control", {}):
        ax[0].plot(t, d["force_n"], lw=1.0, color="k", label="|F| over a tooth period")
        limit = json.load(open(f"{out_dir}/replay.json"))["control"]["adaptive_feed"]["force_limit_n"]
        ax[0].axhspan(0.95 * limit, 1.05 * limit, color="k", alpha=0.1, lw=0, label=f"force limit {limit:g} N +- 5 %")
    ax[0].set_ylabel("force on the tool (N)")
    ax[0].legend(loc="lower left")
    ax[1].plot(t, d["x_fb_mm"] * 1e3 - d["u_x_m"] * 1e6, lw=0.6, color="C0", label="x")
    ax[1].plot(t, d["y_fb_mm"] * 1e3 - d["u_y_m"] * 1e6, lw=0.6, color="C1", label="y")
    ax[1].set_ylabel("deflection fed back (um)")
    ax[1].legend(loc="lower left")
    ax[2].plot(t, d["depth_m"] * 1e3, color="C2", label="depth of cut (mm)")
    ax[2].set_ylabel("depth of cut (mm)")
    speed = ax[2].twinx()
    speed.plot(t, np.abs(d["rpm"]), color="C4", label="spindle speed (rev/min)")
    speed.set_ylabel("spindle speed (rev/min)")
    speed.set_ylim(0, 1.25 * max(np.abs(d["rpm"]).max(), 1.0))
    h1, l1 = ax[2].get_legend_handles_labels()
    h2, l2 = speed.get_legend_handles_labels()
    ax[2].legend(h1 + h2, l1 + l2, loc="upper left")
    replay_json = f"{out_dir}/replay.json"
    applied = False  # the adaptive feed acted (replay.json's control.adaptive_feed)
    if os.path.exists(replay_json):
        with open(replay_json) as f:
            applied = "adaptive_feed" in json.load(f).get("control", {})
    ax[3].fill_between(t, 0, d["chatter"], step="post", color="C3", alpha=0.5, label="online chatter flag")
    if applied:
        ax[3].plot(t, d["adaptive_feed"], lw=1.0, color="C4", label="adaptive feed (scale)")
    ax[3].plot(t, np.minimum(d["exec_time_ns"] / 1e3 / 100.0, 1.2), lw=0.4, color="k",
               label="component time (100 us, clipped)")
    ax[3].set_ylim(0, 1.3)
    ax[3].set_ylabel("online")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper left")
    # Verdicts of the offline replay (dexelmill replay), when present: the onset of chatter in a
    # ramp marked where the depth reached it.
    replay = f"{out_dir}/replay.json"
    if os.path.exists(replay):
        with open(replay) as f:
            r = json.load(f)
        for p in r.get("passes", []):
            t0, t1 = t[p["first_period"]], t[min(p["end_period"], len(t) - 1)]
            verdict = p.get("verdict", "stable" if p["stable"] else "chatter")
            label = {"stable": "stable", "no growth": "no growth", "feed scaled": "adaptive feed",
                     "onset": f"growth from {p.get('onset_depth_m', 0.0) * 1e3:.1f} mm"}.get(
                         verdict, f"chatter {p['chatter_frequency_rad_s']:.0f} rad/s")
            if verdict == "no growth" and p.get("flag_t_s") is not None:
                label = f"chatter flagged at {p['flag_t_s']:.2f} s"
            if p.get("rpm_range") and p["rpm_range"][1] - p["rpm_range"][0] > 0.01 * p["rpm"]:
                label += f", spindle {p['rpm_range'][1]:.0f} -> {p['rpm_range'][0]:.0f} rev/min"
            seg_depth = d["depth_m"][p["first_period"]:p["end_period"]] * 1e3
            span = (f"a = {seg_depth.min():.1f} to {seg_depth.max():.1f} mm" if seg_depth.max() - seg_depth.min() > 0.5
                    else f"a = {p['depth_m'] * 1e3:.1f} mm")
            ax[2].annotate(f"{label} ({span})", ((t0 + t1) / 2, p["depth_m"] * 1e3),
                           textcoords="offset points", xytext=(0, 8), ha="center", fontsize=8)
            onset = p.get("onset_depth_m", 0.0)
            if verdict in ("chatter", "onset") and onset > 0.0:
                seg = np.arange(p["first_period"], min(p["end_period"], len(t)))
                k = seg[np.argmin(np.abs(d["depth_m"][seg] - onset))]
                for a in ax:
                    a.axvline(t[k], color="C3", ls="--", lw=0.8)
                ax[2].annotate(f"growth begins at {onset * 1e3:.1f} mm", (t[k], onset * 1e3), textcoords="offset points",
                               xytext=(-10, -20), ha="right", fontsize=8, color="C3")
        # Non-synchronous vibration: second differences of the deflection sampled once per tooth.
        teeth = r.get("teeth", 0)
        full = f"{out_dir}/replay_timeseries.csv"  # the replay's deflection at full precision
        if teeth and os.path.exists(full):
            rp = np.genfromtxt(full, delimiter=",", names=True)
            dev = rp["x_m"] - rp["u_x_m"]
            ts, vs = [], []
            next_t = t[0]
            for k in range(len(t)):
                if d["rpm"][k] == 0 or d["depth_m"][k] <= 0 or t[k] < next_t:
                    continue
                next_t = t[k] + 60.0 / (abs(d["rpm"][k]) * teeth)
                ts.append(t[k])
                vs.append(dev[k])
            vs = np.array(vs)
            if len(vs) > 3:
                ax[4].semilogy(ts[1:-1], np.abs(vs[2:] - 2 * vs[1:-1] + vs[:-2]) + 1e-16, lw=0.6, color="C3")
    ax[4].set_ylabel("non-synchronous (m)")
    ax[4].set_xlabel("time (s)")
    ax[3].set_xlabel("")
    for a in ax:
        a.grid(alpha=0.3)
        a.set_xlim(lo, hi)
    fig.suptitle(f"dexelmill in LinuxCNC's servo loop: {out_dir}", fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/hil.png", dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
