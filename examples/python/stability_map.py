#!/usr/bin/python3
"""A stability map of the paper's Table 2 from Python: sdm and zoa lobes, and a grid of time-domain
runs coloured by how much the tool vibrates at the end of each cut.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/stability_map.py [OUT.png]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dexelmill  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
scenario = os.path.join(here, "..", "table2.toml")
out = sys.argv[1] if len(sys.argv) > 1 else "stability_map.png"

sc = dexelmill.Scenario.load(scenario)
rpms = np.arange(200.0, 1001.0, 5.0)
sdm = dexelmill.lobes(sc, rpms, "sdm", jobs=2)
zoa = dexelmill.lobes(sc, rpms, "zoa")

# Time-domain runs: the vibration of the tool centre against the command (x - u_x) over the last
# quarter of each run, as a fraction of the feed per tooth.
grid_rpm = np.arange(250.0, 1001.0, 75.0)
grid_depth = np.arange(0.006, 0.046, 0.004)
level = np.zeros((len(grid_depth), len(grid_rpm)))
for j, rpm in enumerate(grid_rpm):
    for i, a in enumerate(grid_depth):
        run_sc = dexelmill.Scenario.load(scenario, [f"spindle.rpm={rpm}", f"cutting.depth={a}"])
        r = dexelmill.run(run_sc)
        tail = slice(3 * len(r["t"]) // 4, None)
        deflection = r["x"][tail] - r["u_x"][tail]
        f_z = 0.02 * 60.0 / (rpm * run_sc.teeth)
        level[i, j] = np.std(deflection - np.mean(deflection)) / f_z

fig, ax = plt.subplots(figsize=(9, 5))
ax.plot(sdm["rpm"], sdm["critical_depth"] * 1e3, color="C3", label="sdm")
ax.plot(zoa["rpm"], zoa["critical_depth"] * 1e3, color="C0", ls="--", label="zoa")
R, D = np.meshgrid(grid_rpm, grid_depth * 1e3)
sc_plot = ax.scatter(R, D, c=np.log10(level + 1e-12), cmap="viridis", s=40, vmin=-6, vmax=1)
fig.colorbar(sc_plot, label="log10 (vibration rms / feed per tooth), last quarter of each run")
ax.set_xlabel("spindle speed (rpm)")
ax.set_ylabel("axial depth of cut (mm)")
ax.set_ylim(0, 50)
ax.set_title("Table 2 from Python: dexelmill.lobes and dexelmill.run")
ax.legend(loc="upper left")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"wrote {out}")
