#!/usr/bin/python3
"""A programme study: the HIL's Table 2 slot programme (adapters/linuxcnc/gcode/table2_slot.ngc,
through LinuxCNC's interpreter: a pass 10 mm deep, then one 30 mm deep, at S600) on its vibrating
structure (adapters/linuxcnc/hil.toml: Table 2's mode) over spindle override x feed override, as an
operator would try them at the machine: the largest cutting force and the chatter verdict of each run.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/programme_study.py [OUT_DIR] [SCHEDULER]
writes OUT_DIR/study.nc and OUT_DIR/programme_study.png (default out/programme_study).
"""
import os
import sys

import numpy as np

import dexelmill
from dexelmill.study import plot

if __name__ == "__main__":
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    scenario = os.path.join(root, "adapters", "linuxcnc", "hil.toml")
    gcode = os.path.join(root, "adapters", "linuxcnc", "gcode", "table2_slot.ngc")
    out = sys.argv[1] if len(sys.argv) > 1 else "out/programme_study"
    vary = {"path.spindle_override": np.round(np.arange(0.6, 1.61, 0.1), 2),
            "path.feed_override": np.round(np.arange(0.5, 1.51, 0.25), 2)}
    ds = dexelmill.study(scenario, vary, out=out, gcode=gcode, scheduler=sys.argv[2] if len(sys.argv) > 2 else None)
    force = np.hypot(np.fmax(abs(ds["fx_max"]), abs(ds["fx_min"])), np.fmax(abs(ds["fy_max"]), abs(ds["fy_min"])))
    worst = force.argmax(...)
    print(f"{ds.attrs['points_run']} runs in {ds.attrs['wall_time_s']:.1f} s; largest force {float(force.max()):.0f} N "
          f"at spindle x{float(ds['path.spindle_override'][worst['path.spindle_override']]):.2f}, feed "
          f"x{float(ds['path.feed_override'][worst['path.feed_override']]):.2f}; chatter at "
          f"{int((ds['chatter'] == 1).sum())} of {force.size} points (the online flag)")
    plot(ds, os.path.join(out, "programme_study.png"))
    print(f"wrote {out}/study.nc, {out}/programme_study.png")
