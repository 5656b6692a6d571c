#!/usr/bin/python3
"""Plots `dexelmill validate static` results: Fig. 7, 8, 10, 11 (simulated against exact forces
over one revolution) and Fig. 9 (errors against spindle speed).

Usage: plot_static.py DIR   (reads DIR/static.json, writes DIR/fig*.png)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SCHEME_STYLE = {"paper": ("C3", "--"), "instant": ("C1", ":"), "arc": ("C0", "-")}


def figure_of_cases(cases, ids, name, out_dir):
    fig, axes = plt.subplots(2, len(ids), figsize=(5 * len(ids), 7), squeeze=False)
    for col, cid in enumerate(ids):
        for scheme in ("paper", "arc"):
            c = next((c for c in cases if c["id"] == cid and c["scheme"] == scheme), None)
            if c is None or not c["trace"]["angle_deg"]:
                continue
            t = c["trace"]
            color, ls = SCHEME_STYLE[scheme]
            for row, key in enumerate(("fx", "fy")):
                ax = axes[row][col]
                if scheme == "arc":
                    ax.plot(t["angle_deg"], t[f"{key}_exact_n"], color="k", lw=2.5, alpha=0.35,
                            label="exact (Eq. 12)")
                ax.plot(t["angle_deg"], t[f"{key}_n"], color=color, ls=ls, marker=".", ms=4,
                        lw=1.0, label=f"{scheme}: E_max {c['e_max_percent']:.1f} %, "
                                      f"E_mean {c['e_mean_percent']:.1f} %")
                ax.set_ylabel(f"F{key[1]} (N)")
                ax.grid(alpha=0.3)
                ax.set_xlim(-180, 180)
        c0 = next(c for c in cases if c["id"] == cid)
        axes[0][col].set_title(f"{c0['figure']}: N={c0['teeth']}, {c0['rpm']:g} rpm, "
                               f"dt={c0['dt_s'] * 1e3:g} ms", fontsize=10)
        axes[1][col].set_xlabel("tooth-0 angle (deg)")
        for row in range(2):
            axes[row][col].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/{name}.png", dpi=100)
    plt.close(fig)


def fig9(data, out_dir):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=False)
    dts = sorted({p["dt_s"] for p in data["sweep"]}, reverse=True)
    for k, metric in enumerate(("e_max_percent", "e_mean_percent")):
        ax = axes[k]
        for i, dt in enumerate(dts):
            for scheme in ("paper", "arc"):
                pts = [p for p in data["sweep"] if p["dt_s"] == dt and p["scheme"] == scheme]
                ax.plot([p["rpm"] for p in pts], [max(p[metric], 1e-3) for p in pts], color=f"C{i}",
                        ls=SCHEME_STYLE[scheme][1], lw=1.2, label=f"dt={dt * 1e3:g} ms, {scheme}")
        ax.axhline(10.0 if k == 0 else 5.0, color="k", lw=0.8)
        for lim in data["limits"]:
            if lim["scheme"] == "paper" and lim["paper_limit_rpm"] > 0:
                ax.axvline(lim["paper_limit_rpm"], color="gray", lw=0.6, ls="-.")
        ax.set_xlabel("spindle speed (rpm)")
        ax.set_ylabel("E_max (%)" if k == 0 else "E_mean (%)")
        ax.set_yscale("log")
        ax.set_ylim(1e-3, None)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Fig. 9: force error against spindle speed (N = 1, v_x = 0.02 m/s); "
                 "grey: the paper's limits 1800 / 3000 / 7000 rpm; values below 0.001 % drawn at 0.001 %",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(f"{out_dir}/fig9.png", dpi=100)
    plt.close(fig)


def main(out_dir):
    with open(f"{out_dir}/static.json") as f:
        data = json.load(f)
    cases = data["cases"]
    figure_of_cases(cases, ["fig7_top", "fig7_bottom"], "fig7", out_dir)
    figure_of_cases(cases, ["fig8_left", "fig8_right"], "fig8", out_dir)
    figure_of_cases(cases, ["fig10_left", "fig10_right"], "fig10", out_dir)
    figure_of_cases(cases, ["fig11_left", "fig11_middle", "fig11_right"], "fig11", out_dir)
    fig9(data, out_dir)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_static.py DIR")
    main(sys.argv[1])
