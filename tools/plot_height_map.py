#!/usr/bin/python3
"""Draws the solid block a `dexelmill run` left: its height map, shaded, with the tool path.

Usage: plot_height_map.py DIR [OUT.png]   (reads DIR/height_map.npy, DIR/summary.json and
DIR/timeseries.csv; writes DIR/height_map.png)
Left: the depth below the block's top (mm) as colour over a hill-shade, so that walls, floors,
ramps and helices show; the commanded tool-centre path on top where the tool was in the block.
Right: the block in 3D (the material's top, at most 64 x 64 cells of the cut region). Needs Debian's
python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LightSource  # noqa: E402
import numpy as np  # noqa: E402
from plot_data import read_columns  # noqa: E402


def main(run_dir, out=None):
    with open(os.path.join(run_dir, "summary.json")) as f:
        geo = json.load(f)["height_map"]
    tops = np.load(os.path.join(run_dir, geo["file"])).astype(np.float64)
    ny, nx, cell = geo["ny"], geo["nx"], geo["cell_m"]
    x0, y0, top, bottom = geo["x0_m"], geo["y0_m"], geo["top_m"], geo["bottom_m"]
    depth = (top - tops) * 1e3  # mm below the top; the bottom where there is no material
    extent = [x0 * 1e3, (x0 + nx * cell) * 1e3, y0 * 1e3, (y0 + ny * cell) * 1e3]
    c = read_columns(os.path.join(run_dir, "timeseries.csv"), ["u_x_m", "u_y_m", "depth_m"])
    xs, ys, ds = c["u_x_m"][::20] * 1e3, c["u_y_m"][::20] * 1e3, c["depth_m"][::20]  # smooth: every 20th cycle

    fig = plt.figure(figsize=(12, 5.2))
    ax = fig.add_subplot(1, 2, 1)
    ls = LightSource(azdeg=315, altdeg=35)
    vmax = max(float(depth[tops > bottom].max()) if np.any(tops > bottom) else 1e-3, 1e-3)
    cmap = plt.get_cmap("viridis_r")
    rgb = ls.shade(np.clip(depth, 0, vmax), cmap=cmap, vert_exag=2.0 / cell * 1e-3, blend_mode="soft",
                   vmin=0.0, vmax=vmax)
    rgb[tops <= bottom] = [1.0, 1.0, 1.0, 1.0]  # no material: white
    ax.imshow(rgb, origin="lower", extent=extent, interpolation="nearest")
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0.0, vmax))
    fig.colorbar(sm, ax=ax, label="depth below the top (mm)", shrink=0.85)
    cut = ds > 0.0
    ax.plot(np.where(cut, xs, np.nan), np.where(cut, ys, np.nan), color="red", lw=0.6, label="tool centre in the block")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("height map (hill-shaded)")

    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    # The cut region and a margin of a tenth of the block around it.
    cut_cells = np.argwhere((depth > 1e-6) & (tops > bottom))
    j0, i0, j1, i1 = 0, 0, ny, nx
    if len(cut_cells):
        mj, mi = max(2, ny // 10), max(2, nx // 10)
        j0, i0 = max(0, cut_cells[:, 0].min() - mj), max(0, cut_cells[:, 1].min() - mi)
        j1, i1 = min(ny, cut_cells[:, 0].max() + mj + 1), min(nx, cut_cells[:, 1].max() + mi + 1)
    # At most 64 cells a side: plot_surface builds each quad in Python (110 a side took 0.3 s).
    step = max(1, int(np.ceil(max(i1 - i0, j1 - j0) / 64)))
    sub = tops[j0:j1:step, i0:i1:step] * 1e3
    X, Y = np.meshgrid(x0 * 1e3 + (np.arange(i0, i1, step) + 0.5) * cell * 1e3,
                       y0 * 1e3 + (np.arange(j0, j1, step) + 0.5) * cell * 1e3)
    ax3.plot_surface(X, Y, np.where(sub > bottom * 1e3, sub, np.nan), cmap=cmap.reversed(), vmin=top * 1e3 - vmax,
                     vmax=top * 1e3, linewidth=0, antialiased=False, rstride=1, cstride=1, shade=True)
    ax3.set_xlabel("x (mm)")
    ax3.set_ylabel("y (mm)")
    ax3.set_zlabel("z (mm)")
    wx, wy = X.max() - X.min(), Y.max() - Y.min()
    ax3.set_box_aspect((wx, wy, max(0.3 * max(wx, wy), vmax)))
    ax3.view_init(elev=35, azim=-55)
    ax3.set_title("the block")
    fig.suptitle(os.path.basename(os.path.abspath(run_dir)) + ": the solid block after the programme")
    # Fixed margins (tight_layout would draw the figure, its 3D axes too, once more to measure it).
    fig.subplots_adjust(left=0.05, right=0.95, bottom=0.06, top=0.92, wspace=0.02)
    fig.savefig(out or os.path.join(run_dir, "height_map.png"), dpi=110)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: plot_height_map.py DIR [OUT.png]")
    main(*sys.argv[1:])
