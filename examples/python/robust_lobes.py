#!/usr/bin/python3
"""Robust lobes of the paper's Table 2: the probability of chatter over spindle speed and depth of
cut when the tool's mode is known to +-10 % only (natural frequency, stiffness and damping each drawn
uniformly from +-10 % of Table 2's), with the nominal sdm lobes over it. Every point of the grid is
a time-domain run per draw, on Dask (a local cluster of one worker process per core, or a running
scheduler).

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/robust_lobes.py [OUT_DIR] [SCHEDULER]
writes OUT_DIR/study.nc and OUT_DIR/robust_lobes.png (default out/robust_lobes).
"""
import os
import sys

import numpy as np

import dexelmill
from dexelmill.study import plot  # noqa: F401  (the module's plot; dexelmill.study is the function)

if __name__ == "__main__":  # the local cluster's workers are processes that import this script
    here = os.path.dirname(os.path.abspath(__file__))
    scenario = os.path.join(here, "..", "table2.toml")
    out = sys.argv[1] if len(sys.argv) > 1 else "out/robust_lobes"
    vary = {
        "spindle.rpm": np.arange(400.0, 801.0, 25.0),
        "cutting.depth": np.arange(0.004, 0.0321, 0.002),
        "structure.omega0": dexelmill.Uniform(450.0, 550.0),      # rad/s, Table 2: 500
        "structure.stiffness": dexelmill.Uniform(0.9e7, 1.1e7),   # N/m, 1e7
        "structure.damping": dexelmill.Uniform(0.09, 0.11),       # 0.1
    }
    ds = dexelmill.study(scenario, vary, out=out, draws=12, seed=1, sets=["simulation.duration=1.5"],
                         scheduler=sys.argv[2] if len(sys.argv) > 2 else None)
    chatter = (ds["stable"] == 0).mean("draw")
    sure = int(((chatter == 0) | (chatter == 1)).sum())
    print(f"{ds.attrs['points_run']} runs in {ds.attrs['wall_time_s']:.1f} s; {sure} of {chatter.size} grid points "
          f"decided alike in all {ds.sizes['draw']} draws, the others chatter in some draws only")
    plot(ds, os.path.join(out, "robust_lobes.png"), scenario)
    print(f"wrote {out}/study.nc, {out}/robust_lobes.png")
