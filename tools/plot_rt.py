#!/usr/bin/python3
"""Histograms of compute time and wake-up latency of `dexelmill rt`.

Usage: plot_rt.py DIR   (reads DIR/cycles.csv and DIR/rt.json, writes DIR/rt.png)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(out_dir):
    d = np.genfromtxt(f"{out_dir}/cycles.csv", delimiter=",", names=True)
    with open(f"{out_dir}/rt.json") as f:
        j = json.load(f)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for a, key, title in ((ax[0], "compute_s", "compute time per cycle"), (ax[1], "wakeup_latency_s", "wake-up latency")):
        v = np.maximum(d[key] * 1e6, 1e-3)
        bins = np.logspace(np.log10(v.min()), np.log10(max(v.max(), v.min() * 1.01)), 80)
        a.hist(v, bins=bins, color="C0" if key == "compute_s" else "C1")
        a.set_xscale("log")
        a.set_yscale("log")
        a.axvline(j["cycle_s"] * 1e6, color="r", lw=1.0, label="cycle")
        a.set_xlabel("microseconds")
        a.set_ylabel("cycles")
        s = j["compute_s" if key == "compute_s" else "wakeup_latency_s"]
        a.set_title(f"{title}: median {s['median'] * 1e6:.1f} us, p99.9 {s['p999'] * 1e6:.1f} us, max {s['max'] * 1e6:.0f} us", fontsize=9)
        a.legend()
        a.grid(alpha=0.3)
    fig.suptitle(f"dexelmill rt: {j['cycles']} cycles of {j['cycle_s'] * 1e3:g} ms, {j['scheduling']}; "
                 f"missed deadlines: {j['missed_deadlines_by_compute']} by compute, {j['missed_deadlines_by_wakeup']} by wake-up", fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/rt.png", dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
