#!/usr/bin/python3
"""Runs plot scripts once the files they read are written, with the slow part done before: one
process imports matplotlib and numpy and draws a small figure (fonts, the Agg renderer, the 3D
axes: most of a plot's time on a short run) at once, while dexelmill simulates; when a line "go"
arrives on stdin it forks one child per script, which share those imports and draw side by side
(anything else on stdin, or its end, exits without drawing). The exit status is the number of
scripts that failed; each failure is named on stderr.

usage: plot_when_ready.py SCRIPT [ARGS...] [-- SCRIPT [ARGS...] ...]
       (dexelmill run starts it; see apps/dexelmill/common.cpp)
"""
import os
import runpy
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy  # noqa: E402,F401

try:
    from matplotlib.colors import LightSource  # noqa: F401  (the height map's)
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401
except ImportError:
    Axes3D = None


def jobs_of(argv):
    """[[script, args...], ...] from the arguments, jobs separated by '--'."""
    jobs, job = [], []
    for a in argv:
        if a == "--":
            if job:
                jobs.append(job)
            job = []
        else:
            job.append(a)
    if job:
        jobs.append(job)
    return jobs


def warm_up():
    """The first figure's costs (font cache, text layout, the renderer), paid before the fork."""
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0.0, 1.0], [0.0, 1.0], label="warm")
    ax.set_xlabel("x (mm)")
    ax.legend()
    fig.savefig(os.devnull, format="png", dpi=30)
    plt.close(fig)
    if Axes3D is not None:
        fig = plt.figure(figsize=(2, 2))
        ax3 = fig.add_subplot(projection="3d")
        ax3.plot_surface(numpy.array([[0.0, 1.0], [0.0, 1.0]]), numpy.array([[0.0, 0.0], [1.0, 1.0]]),
                         numpy.zeros((2, 2)))
        fig.savefig(os.devnull, format="png", dpi=30)
        plt.close(fig)


def run_one(job):
    """Runs one script as its own __main__ (in a forked child)."""
    sys.argv = list(job)
    sys.path.insert(0, os.path.dirname(os.path.abspath(job[0])))  # the script's own modules
    runpy.run_path(job[0], run_name="__main__")


def main():
    jobs = jobs_of(sys.argv[1:])
    if not jobs:
        sys.exit("usage: plot_when_ready.py SCRIPT [ARGS...] [-- SCRIPT [ARGS...] ...]")
    warm_up()
    if sys.stdin.readline().strip() != "go":
        sys.exit(0)
    children = {}
    for job in jobs:
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                run_one(job)
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except BaseException as e:  # noqa: BLE001  (reported, and counted by the parent)
                print(f"{os.path.basename(job[0])}: {type(e).__name__}: {e}", file=sys.stderr)
                code = 1
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
        children[pid] = job
    failed = 0
    while children:
        pid, status = os.wait()
        job = children.pop(pid, None)
        if job is not None and (not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0):
            print(f"plotting with {os.path.basename(job[0])} failed", file=sys.stderr)
            failed += 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(min(failed, 100))  # no interpreter teardown (matplotlib's modules): a tenth of a second


if __name__ == "__main__":
    main()
