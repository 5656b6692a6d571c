"""dexelmill.study on Dask's distributed scheduler: a local cluster, and a scheduler with two worker
processes on 127.0.0.1 of which one is killed during the study. Every point must be there and carry
the figures of a single `dexelmill run` of it (the same code path: analysis::run and summary.json),
whatever the workers; timing figures (rtf) are left out of the comparison."""
import json
import math
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import dexelmill
import importlib

study_module = importlib.import_module("dexelmill.study")  # the module (dexelmill.study is its function)

SRC = os.environ.get("DEXELMILL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("DEXELMILL_CLI", os.path.join(SRC, "build", "bin", "dexelmill"))
TABLE2 = os.path.join(SRC, "examples", "table2.toml")
SETS = ["simulation.duration=1.0"]
PKG = os.path.dirname(os.path.dirname(os.path.abspath(dexelmill.__file__)))


def cli_summary(tmp_path, overrides, sets=SETS):
    name = "cli_" + "_".join(f"{k}{v}" for k, v in sorted(overrides.items())).replace(".", "_")
    out = tmp_path / name
    cmd = [CLI, "run", TABLE2, "--no-plot", "--out", str(out)]
    # The CLI's --set takes a TOML value: numbers as Python writes them (repr reads back exactly).
    for s in list(sets) + [f"{k}={v!r}" for k, v in overrides.items()]:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, capture_output=True)
    with open(out / "summary.json") as f:
        return json.load(f)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def assert_point_is_the_cli_run(ds, index, summary):
    for name, _, read in study_module.FIGURES:
        if name == "rtf":  # a timing
            continue
        got, want = float(ds[name].values[index]), read(summary)
        assert same(got, want), (name, index, got, want)
    want_stable = (1 if summary["stable"] else 0) if "stable" in summary else -1
    assert int(ds["stable"].values[index]) == want_stable
    assert ds["flags"].values[index] == ",".join(summary["flags"])
    assert ds["error"].values[index] == ""


def test_a_grid_on_a_local_cluster_is_the_single_runs_and_a_rerun_reuses_them(tmp_path):
    vary = {"spindle.rpm": [500.0, 600.0], "cutting.depth": [0.01, 0.03]}
    out = tmp_path / "grid"
    ds = dexelmill.study(TABLE2, vary, out=str(out), sets=SETS, workers=2, progress=False)
    assert dict(ds.sizes) == {"spindle.rpm": 2, "cutting.depth": 2}
    assert ds.attrs["points_run"] == 4 and ds.attrs["points_failed"] == 0
    # The paper's Table 2 at 600 rpm: 10 mm stable, 30 mm chatters (Fig. 13/14).
    assert int(ds["stable"].sel({"spindle.rpm": 600.0, "cutting.depth": 0.01})) == 1
    assert int(ds["stable"].sel({"spindle.rpm": 600.0, "cutting.depth": 0.03})) == 0
    for i, rpm in enumerate(vary["spindle.rpm"]):
        for j, depth in enumerate(vary["cutting.depth"]):
            cli = cli_summary(tmp_path, {"spindle.rpm": rpm, "cutting.depth": depth})
            assert_point_is_the_cli_run(ds, (i, j), cli)
    assert (out / "study.nc").is_file()
    # The same study again: nothing is run twice, the figures are the same.
    again = dexelmill.study(TABLE2, vary, out=str(out), sets=SETS, workers=2, progress=False)
    assert again.attrs["points_run"] == 0 and again.attrs["points_reused"] == 4
    for name in ("fx_min", "fy_mean", "torque_mean", "vibration", "stable"):
        assert np.array_equal(again[name].values, ds[name].values, equal_nan=True), name
    import xarray as xr
    with xr.open_dataset(out / "study.nc") as back:
        assert np.array_equal(back["fx_min"].values, ds["fx_min"].values, equal_nan=True)


def test_a_refused_point_records_its_reason_and_the_study_goes_on(tmp_path):
    ds = dexelmill.study(TABLE2, points=[{"cutting.depth": 0.01}, {"cutting.depth": 2.0}, {"tool.teeth": 0}],
                         sets=SETS, workers=1, progress=False)
    assert ds.sizes["point"] == 3 and ds.attrs["points_failed"] == 2
    assert ds["error"].values[0] == "" and ds["stable"].values[0] == 1
    assert "cutting.depth" in ds["error"].values[1] and "out of range" in ds["error"].values[1]
    assert "tool.teeth" in ds["error"].values[2]
    assert math.isnan(float(ds["fx_min"].values[1])) and ds["stable"].values[1] == -1
    assert list(ds["cutting.depth"].values[:2]) == [0.01, 2.0]


def test_monte_carlo_draws_are_seeded_and_shared_by_the_grid(tmp_path):
    vary = {"cutting.depth": [0.01, 0.03], "structure.omega0": dexelmill.Uniform(450.0, 550.0)}
    ds = dexelmill.study(TABLE2, vary, draws=3, seed=7, sets=SETS, workers=2, progress=False)
    assert dict(ds.sizes) == {"cutting.depth": 2, "draw": 3}
    want = np.random.default_rng(7).uniform(450.0, 550.0, 3)
    assert np.array_equal(ds["structure.omega0"].values, want)
    cli = cli_summary(tmp_path, {"cutting.depth": 0.03, "structure.omega0": float(want[1])})
    assert_point_is_the_cli_run(ds, (1, 1), cli)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_scheduler_with_two_worker_processes_survives_a_killed_worker(tmp_path):
    """Dask's own scheduler and worker commands, as on a cluster; one worker is killed (SIGKILL, no
    nanny to restart it) when the first points are in: Dask runs its tasks on the other one."""
    from distributed import Client
    port = free_port()
    env = dict(os.environ, PYTHONPATH=PKG + os.pathsep + os.environ.get("PYTHONPATH", ""))
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        for name in ("w0", "w1"):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--name", name,
                                           "--nthreads", "1", "--no-nanny", "--no-dashboard"], env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        client = Client(address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        killed = {}

        def on_result(record, done, total):
            if not killed and done >= 2:
                procs[2].kill()  # w1, mid-study
                killed["at"] = (done, total)

        # 12 points of about 0.2 s each (2 s of Table 2 at a 0.1 ms step).
        sets = ["simulation.duration=2.0", "simulation.dt=1.0e-4"]
        vary = {"spindle.rpm": [450.0, 500.0, 550.0, 600.0, 650.0, 700.0], "cutting.depth": [0.01, 0.03]}
        ds = dexelmill.study(TABLE2, vary, client=client, sets=sets, progress=False, on_result=on_result)
        client.close()
        assert killed and killed["at"][0] < killed["at"][1], killed
        assert procs[2].wait(timeout=10) != 0
        assert ds.attrs["points_failed"] == 0 and ds.attrs["points_run"] == 12
        for i, rpm in enumerate(vary["spindle.rpm"]):
            for j, depth in enumerate(vary["cutting.depth"]):
                if (i + j) % 3 == 0 or (i, j) == (5, 1):  # a third of the points, against the CLI
                    cli = cli_summary(tmp_path, {"spindle.rpm": rpm, "cutting.depth": depth}, sets)
                    assert_point_is_the_cli_run(ds, (i, j), cli)
        # The same points with one local worker: the same figures.
        one = dexelmill.study(TABLE2, vary, sets=sets, workers=1, progress=False)
        for name in ("fx_min", "fx_mean", "torque_max", "vibration", "growth", "stable"):
            assert np.array_equal(one[name].values, ds[name].values, equal_nan=True), name
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_the_command_line_study_writes_the_dataset_and_the_map(tmp_path):
    out = tmp_path / "cli_study"
    r = subprocess.run([CLI, "study", TABLE2, "--vary", "spindle.rpm=500,600", "--vary", "cutting.depth=0.01:0.03:2",
                        "--set", "simulation.duration=1.0", "--workers", "2", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "4 points over spindle.rpm (2), cutting.depth (2)" in r.stdout
    assert (out / "study.nc").is_file() and (out / "study.png").stat().st_size > 10000
    bad = subprocess.run([CLI, "study", TABLE2, "--vary", "cutting.depth=0.01:0.03", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--vary cutting.depth=0.01:0.03" in bad.stderr, bad.stderr
    unknown = subprocess.run([CLI, "study", TABLE2, "--vary", "tool.radiuss=0.01", "--out", str(out)],
                             capture_output=True, text=True)
    assert unknown.returncode == 2 and "'tool.radiuss' is not a scenario key" in unknown.stderr, unknown.stderr
