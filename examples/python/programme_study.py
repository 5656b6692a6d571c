#!/usr/bin/python3
"""A programme study: a pocket programme (examples/gcode/pocket_deep.ngc: a 60 x 40 mm pocket 20 mm
deep out of a pre-drilled hole, through LinuxCNC's interpreter, at S600) on a tool with one mode in
x and one in y (examples/pocket_modal.toml) over spindle override x feed override, as an operator
would try them at the machine: the largest cutting force and whether the online chatter flag rose.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/programme_study.py [OUT_DIR] [SCHEDULER]
writes OUT_DIR/study.nc and OUT_DIR/programme_study.png (default out/programme_study).
"""
import os
import sys

import numpy as np

import dexelmill
from dexelmill.study import plot

if __name__ == "__main__":  # the local cluster's workers are processes that import this script
    here = os.path.dirname(os.path.abspath(__file__))
    scenario = os.path.join(here, "..", "pocket_modal.toml")
    gcode = os.path.join(here, "..", "gcode", "pocket_deep.ngc")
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
