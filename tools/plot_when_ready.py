#!/usr/bin/python3
"""Runs a plot script once the files it reads are written, with its slow part done before: the
imports of matplotlib and numpy (most of a plot's time on a short run) happen at once, while
dexelmill simulates; the script runs when a line "go" arrives on stdin (anything else, or the end
of stdin, exits without drawing).

usage: plot_when_ready.py SCRIPT [ARGS...]   (dexelmill run starts it; see apps/dexelmill/common.cpp)
"""
import os
import runpy
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot  # noqa: E402,F401
import numpy  # noqa: E402,F401

try:
    from matplotlib.colors import LightSource  # noqa: F401  (the height map's)
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401
except ImportError:
    pass

if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: plot_when_ready.py SCRIPT [ARGS...]")
    if sys.stdin.readline().strip() != "go":
        sys.exit(0)
    sys.argv = sys.argv[1:]
    sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script's own modules
    runpy.run_path(sys.argv[0], run_name="__main__")
