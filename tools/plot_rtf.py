#!/usr/bin/python3
"""Real-time factor of the Table 3 cells against the paper's (log scale).

Usage: plot_rtf.py DIR   (reads DIR/rtf.json, writes DIR/rtf.png)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out_dir):
    with open(f"{out_dir}/rtf.json") as f:
        d = json.load(f)
    fig, ax = plt.subplots(figsize=(10, 5.5))
    groups = sorted({(c["teeth"], c["dt_s"]) for c in d["cells"]})
    for i, (n, dt) in enumerate(groups):
        cells = [c for c in d["cells"] if c["teeth"] == n and c["dt_s"] == dt]
        rpm = [c["rpm"] for c in cells]
        label = f"N={n}, dt={dt * 1e3:g} ms"
        ax.plot(rpm, [c["rtf"] for c in cells], color=f"C{i}", marker="o", label=f"dexelmill, {label}")
        ax.plot(rpm, [c["paper_rtf"] for c in cells], color=f"C{i}", ls="--", marker="x", label=f"paper, {label}")
        if any(c.get("general_rtf", 0) > 0 for c in cells):
            timed = [c for c in cells if c.get("general_rtf", 0) > 0]
            ax.plot([c["rpm"] for c in timed], [c["general_rtf"] for c in timed], color=f"C{i}", ls="-.", marker="s",
                    ms=3, lw=1, label=f"general workpiece, {label}")
        if any(c["baseline_rtf"] > 0 for c in cells):
            ax.plot(rpm, [c["baseline_rtf"] for c in cells], color=f"C{i}", ls=":", lw=1,
                    label=f"sorted-array baseline, {label}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhline(0.002, color="r", lw=0.8, ls="-.")
    ax.text(110, 0.0023, "RTF 0.002 target", color="r", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("real-time factor (CPU time / simulated time)")
    ax.set_title("Table 3: real-time factor, one core")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/rtf.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
