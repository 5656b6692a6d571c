#!/usr/bin/python3
"""E_max, E_mean and RTF against spindle speed at a fixed cycle (validate substeps).

Usage: plot_substeps.py DIR   (reads DIR/substeps.json, writes DIR/substeps.png)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out_dir):
    with open(f"{out_dir}/substeps.json") as f:
        d = json.load(f)
    variants = []
    for p in d["points"]:
        if p["variant"] not in variants:
            variants.append(p["variant"])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for i, v in enumerate(variants):
        pts = [p for p in d["points"] if p["variant"] == v]
        rpm = [p["rpm"] for p in pts]
        ls = "-" if "per step" in v else "--"
        axes[0].plot(rpm, [max(p["e_max_percent"], 1e-3) for p in pts], color=f"C{i}", ls=ls, marker=".", label=v)
        axes[1].plot(rpm, [max(p["e_mean_percent"], 1e-3) for p in pts], color=f"C{i}", ls=ls, marker=".", label=v)
        axes[2].plot(rpm, [p["rtf"] for p in pts], color=f"C{i}", ls=ls, marker=".", label=v)
    for ax, lim, name in ((axes[0], 10.0, "E_max (%)"), (axes[1], 5.0, "E_mean (%)"), (axes[2], 0.1, "RTF")):
        ax.axhline(lim, color="k", lw=0.8)
        ax.axvline(d["paper_limit_rpm_at_1ms"], color="gray", ls="-.", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel("spindle speed (rpm)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Fixed {d['cycle_s'] * 1e3:g} ms cycle; grey: the paper's 1800 rpm limit for one 1 ms step; "
                 "values below 0.001 % drawn at 0.001 %", fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/substeps.png", dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
