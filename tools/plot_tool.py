#!/usr/bin/python3
"""Plots of `dexelmill validate tool`: the helical tool's force next to the straight tool's, and the
slice convergence, runout chips, Kienzle force and lobes with a helix.

Usage: plot_tool.py DIR   (reads DIR/helix.csv, slices.csv, runout.csv, kienzle.csv, stability.csv;
writes DIR/helix.png and DIR/tool.png). Needs Debian's python3-matplotlib and python3-numpy.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(out, name):
    return np.genfromtxt(os.path.join(out, name), delimiter=",", names=True, dtype=None, encoding="utf-8")


def main(out):
    h = load(out, "helix.csv")
    t = (h["t_s"] - h["t_s"][0]) * 1e3
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, np.hypot(h["fx_straight_n"], h["fy_straight_n"]), label="straight flutes: |F|", color="C0")
    ax.plot(t, np.hypot(h["fx_helix_n"], h["fy_helix_n"]), label="helix 30 deg (256 slices): |F|", color="C3")
    ax.plot(t, h["fx_helix_n"], label="helix: Fx", color="C3", ls=":")
    ax.plot(t, h["fy_helix_n"], label="helix: Fy", color="C3", ls="--")
    ax.set_xlabel("time (ms), three revolutions at 2000 rpm")
    ax.set_ylabel("force on the tool (N)")
    ax.set_title("N = 3, r = 10 mm, 50 % down milling, a = one axial pitch (36.3 mm)")
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "helix.png"), dpi=110)

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    s = load(out, "slices.csv")
    ref = s["peak_force_n"][-1]
    ax = axes[0, 0]
    manual = s["automatic"] == 0
    ax.semilogx(s["slices"][manual], 100 * (s["peak_force_n"][manual] / ref - 1), "o-", base=2, label="tool.slices")
    ax.semilogx(s["slices"][~manual], 100 * (s["peak_force_n"][~manual] / ref - 1), "s", color="C3", base=2,
                label="automatic (tool.slices = 0)")
    ax.axhspan(-1, 1, color="C2", alpha=0.15, label="+-1 %")
    ax.set_xlabel("slices")
    ax.set_ylabel("peak |F| against 256 slices (%)")
    ax.set_title("slice convergence: helix 45 deg, a = 10 mm")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)

    r = load(out, "runout.csv")
    ax = axes[0, 1]
    for v, c in (("tooth_20um_single", "C0"), ("eccentric_10um_single", "C1")):
        m = r["variant"] == v
        tt = (r["t_s"][m] - r["t_s"][m][0]) * 1e3
        ax.plot(tt, r["chip0_m"][m] * 1e6, color=c, label=f"{v}: tooth 0")
        ax.plot(tt, r["chip1_m"][m] * 1e6, color=c, ls="--", label=f"{v}: tooth 1")
    ax.axhline(120, color="k", lw=0.6)
    ax.axhline(80, color="k", lw=0.6)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("chip thickness (um)")
    ax.set_title("runout: f_z = 0.1 mm, peaks f_z +- 20 um (lines)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)

    k = load(out, "kienzle.csv")
    ax = axes[1, 0]
    tt = (k["t_s"] - k["t_s"][0]) * 1e3
    ax.plot(tt, k["fx_n"], color="C0", label="Fx, dexelmill")
    ax.plot(tt, k["fy_n"], color="C1", label="Fy, dexelmill")
    ax.plot(tt, k["fx_exact_n"], "k:", label="closed form")
    ax.plot(tt, k["fy_exact_n"], "k:")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("force (N)")
    ax.set_title("Kienzle's law, N = 1, m_t = 0.25, m_r = 0.35")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)

    st = load(out, "stability.csv")
    ax = axes[1, 1]
    ax.plot(st["rpm"], st["sdm_straight_m"] * 1e3, "o-", color="C0", label="sdm, straight flutes")
    ax.plot(st["rpm"], st["zoa_m"] * 1e3, "^:", color="C7", label="zoa (helix-free)")
    ax.plot(st["rpm"], st["sdm_helix_m"] * 1e3, "s-", color="C3", label="sdm, helix 30 deg")
    ax.plot(st["rpm"], st["time_domain_helix_m"] * 1e3, "x", color="k", ms=9, label="time domain, helix 30 deg")
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("critical depth (mm)")
    ax.set_title("N = 3 full slot, Table 2 structure")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tool.png"), dpi=110)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/validate-tool")
