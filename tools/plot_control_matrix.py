#!/usr/bin/python3
"""Plot of `dexelmill validate control`: every case of the matrix, where it lies and how the online
detector did.

Usage: plot_control_matrix.py DIR   (reads DIR/control.csv; writes DIR/control.png). Needs Debian's
python3-matplotlib and python3-numpy.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    with open(os.path.join(out, "control.csv")) as f:
        rows = list(csv.DictReader(f))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5))
    for r in rows:
        unstable = r["unstable"] == "1"
        ok = r["pass"] == "1"
        ax.scatter(float(r["ratio"]), float(r["fraction"]), marker="^" if unstable else "o",
                   color="C2" if ok else "C3", s=40, edgecolors="k", linewidths=0.4)
        ax.annotate(r["id"], (float(r["ratio"]), float(r["fraction"])), fontsize=6, xytext=(3, 2),
                    textcoords="offset points")
    ax.axhline(0.9, color="0.5", lw=0.8, ls="--")
    ax.axhline(1.1, color="0.5", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_xlabel("tooth-passing frequency / the mode's")
    ax.set_ylabel("depth / sdm's critical depth")
    ax.set_title("o stable (no flag allowed), ^ unstable (flag within the bound); green passes")
    unstable = [r for r in rows if r["unstable"] == "1"]
    xs = [float(r["sdm_growth_per_s"]) * float(r["bound_s"]) for r in unstable]
    ys = [float(r["delay_s"]) / float(r["bound_s"]) if float(r["first_flag_s"]) >= 0.0 else 2.2 for r in unstable]
    bx.scatter(xs, ys, c=["C2" if r["pass"] == "1" else "C3" for r in unstable], edgecolors="k", linewidths=0.4)
    for r, x, y in zip(unstable, xs, ys):
        bx.annotate(r["id"], (x, y), fontsize=6, xytext=(3, 2), textcoords="offset points")
    bx.axhline(1.0, color="k", lw=0.8)
    if any(x > 0.0 for x in xs):  # a log axis needs a positive value (none: no unstable case run)
        bx.set_xscale("log")
    else:
        bx.text(0.5, 0.5, "no unstable case in this run", transform=bx.transAxes, ha="center")
    bx.set_ylim(-1.5, 2.4)
    bx.set_xlabel("sdm's growth rate x the bound (e-folds the vibration can grow in it)")
    bx.set_ylabel("(flag - onset) / bound   (2.2: never flagged)")
    bx.set_title("unstable cases: detection delay")
    n_false = sum(1 for r in rows if r["unstable"] == "0" and r["pass"] == "0")
    n_miss = sum(1 for r in unstable if r["pass"] == "0")
    fig.suptitle(f"validate control: {len(rows)} cases, {n_false} false flags, {n_miss} unstable cases late or missed")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "control.png"), dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
