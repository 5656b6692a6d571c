#!/usr/bin/python3
"""Benchmark of dexelmill.study on this machine: the same study of RUNS points (Table 2 at 1 s of
simulated time with a 1.4 us step: about 1 s of work per point, the spindle speed varied) on a local
cluster of 1 and of 2 worker processes, side by side in one run:

  - wall time of each, and the speed-up of 2 workers over 1 (the target: 1.8x or more on 2 cores);
  - the task overhead: wall time x workers against the sum of the points' own run times (what Dask
    adds per task: scheduling, transfer, the record), with the cluster already started;
  - the cluster's start-up, apart.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/study_bench.py [RUNS] [DT]
"""
import os
import sys
import time

import numpy as np

import dexelmill

if __name__ == "__main__":
    from distributed import Client, LocalCluster

    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    dt = float(sys.argv[2]) if len(sys.argv) > 2 else 1.4e-6
    scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "table2.toml")
    vary = {"spindle.rpm": np.linspace(400.0, 800.0, runs)}
    sets = ["simulation.duration=1.0", f"simulation.dt={dt!r}"]
    here = os.path.dirname(os.path.dirname(os.path.abspath(dexelmill.__file__)))
    os.environ["PYTHONPATH"] = here + os.pathsep + os.environ.get("PYTHONPATH", "")
    rows = []
    results = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
        startup = time.perf_counter() - t0
        ds = dexelmill.study(scenario, vary, client=client, sets=sets, progress=False)
        client.close()
        cluster.close()
        wall, work = ds.attrs["wall_time_s"], ds.attrs["run_time_s"]
        rows.append((workers, startup, wall, work, work / runs, wall * workers / work - 1.0))
        results[workers] = ds
    for name in ("fx_min", "fx_mean", "vibration", "stable"):
        assert np.array_equal(results[1][name].values, results[2][name].values, equal_nan=True), name
    print(f"dexelmill study benchmark: {runs} runs of Table 2, 1 s simulated at dt = {dt:g} s, on {os.cpu_count()} cores")
    print("| workers | cluster start (s) | study wall (s) | sum of runs (s) | per run (s) | task overhead |")
    print("|---|---|---|---|---|---|")
    for w, s, wall, work, per, over in rows:
        print(f"| {w} | {s:.1f} | {wall:.1f} | {work:.1f} | {per:.2f} | {100 * over:.1f} % |")
    print(f"speed-up of 2 workers over 1: {rows[0][2] / rows[1][2]:.2f}x (the same figures in both: checked)")
