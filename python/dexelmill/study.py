"""Parameter studies on Dask: every point one `dexelmill run` in a Dask task, the results an xarray
Dataset over the study's dimensions.

    import dexelmill
    ds = dexelmill.study("examples/table2.toml",
                         vary={"spindle.rpm": [400, 500, 600], "cutting.depth": [0.005, 0.01, 0.03]},
                         out="out/study")                 # also out/study/study.nc (netCDF)

vary
    scenario keys (any key of the key table, `dexelmill keys`; the programme's speeds and feeds through
    path.spindle_override and path.feed_override) with
    - a list of values: a dimension of the grid, the study is the product of all of them;
    - a distribution, dexelmill.Uniform(lo, hi) or dexelmill.Normal(mean, sd): Monte Carlo, `draws`
      random draws seeded by `seed` along the dimension "draw", the same draws at every grid point.
points
    instead of a grid: a list of dicts {key: value}, along the dimension "point".
client, scheduler, workers
    a dask.distributed Client of any cluster, or the address of a running scheduler
    ("tcp://host:8786"); neither: a local cluster of `workers` worker processes (default: one per
    core), started and stopped by the study.
out
    a directory: each point's result is written to out/points/<id>.json as it finishes, so that the
    same study run again skips the points it has; the Dataset goes to out/study.nc.

A run that is refused or fails records its reason in the variable `error` at its point, with the
figures NaN; the study goes on. A worker that dies has its tasks run again by Dask. The figures are
those of summary.json (`dexelmill run`), so a point equals a single run of it, whatever the workers.
Scripts that start a local cluster need the `if __name__ == "__main__":` guard (the workers are
processes that import the script).
"""
import argparse
import hashlib
import json
import math
import os
import sys
import time

import numpy as np

__all__ = ["Uniform", "Normal", "study", "plot", "main"]


class Uniform:
    """A key drawn uniformly from [lo, hi] (Monte Carlo)."""

    def __init__(self, lo, hi):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"Uniform({lo}, {hi}): needs finite lo <= hi")
        self.lo, self.hi = float(lo), float(hi)

    def draw(self, rng, n):
        return rng.uniform(self.lo, self.hi, n)

    def __repr__(self):
        return f"Uniform({self.lo:g}, {self.hi:g})"


class Normal:
    """A key drawn from a normal distribution of mean and standard deviation sd (Monte Carlo)."""

    def __init__(self, mean, sd):
        if not (math.isfinite(mean) and math.isfinite(sd) and sd >= 0):
            raise ValueError(f"Normal({mean}, {sd}): needs a finite mean and sd >= 0")
        self.mean, self.sd = float(mean), float(sd)

    def draw(self, rng, n):
        return rng.normal(self.mean, self.sd, n)

    def __repr__(self):
        return f"Normal({self.mean:g}, {self.sd:g})"


# The figures of a point, from summary.json: (variable, unit, how to read it from the summary).
def _get(*path):
    def read(s):
        for p in path:
            if not isinstance(s, dict) or s.get(p) is None:
                return math.nan
            s = s[p]
        return float(s)
    return read


FIGURES = [
    ("fx_min", "N", _get("fx_min_n")), ("fx_max", "N", _get("fx_max_n")), ("fx_mean", "N", _get("fx_mean_n")),
    ("fy_min", "N", _get("fy_min_n")), ("fy_max", "N", _get("fy_max_n")), ("fy_mean", "N", _get("fy_mean_n")),
    ("torque_max", "N m", _get("torque_max_nm")), ("torque_mean", "N m", _get("torque_mean_nm")),
    ("chatter_frequency", "Hz", lambda s: _get("chatter_frequency_rad_s")(s) / (2 * math.pi)),
    ("vibration", "m", _get("chatter", "nonsync_rms_m")),
    ("growth", "1/s", _get("chatter", "growth_per_s")),
    ("online_first_flag", "s", _get("online_chatter", "first_flag_s")),
    ("online_flagged", "s", _get("online_chatter", "flagged_s")),
    ("removed_area", "m^2", lambda s: _get("workpiece_area_initial_m2")(s) - _get("workpiece_area_final_m2")(s)),
    ("removed_volume", "m^3",
     lambda s: _get("workpiece_volume_initial_m3")(s) - _get("workpiece_volume_final_m3")(s)),
    ("simulated_time", "s", _get("simulated_time_s")),
    ("rtf", "", _get("rtf")),
]
# stable: 1 stable, 0 chatter, -1 not evaluated (a rigid structure, no settled window) or failed;
# online_rises; chatter (the verdict, else the online flag); flags (comma-separated names); halted
# (0/1); error ("" when the run went through).


def _plain(v):
    """A study value as plain Python (numpy scalars and arrays to numbers and lists)."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (bool, int, float, str)):
        return v
    raise ValueError(f"study value {v!r}: allowed numbers, strings, booleans and lists of them")


def _settings(pairs):
    """{"cutting.depth": 0.03, ...} as a scenario's tables {"cutting": {"depth": 0.03}}."""
    tables = {}
    for key, v in pairs:
        table, _, name = key.partition(".")
        tables.setdefault(table, {})[name] = _plain(v)
    return tables


def _hash_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def _scenario_source(scenario, gcode):
    """(kind, what, identity): a file path or a dict of tables, and what makes a point's result its own."""
    if isinstance(scenario, dict):
        text = json.dumps(scenario, sort_keys=True, default=_plain)
        source = ("dict", json.loads(text), hashlib.sha256(text.encode()).hexdigest())
    else:
        path = os.path.abspath(os.fspath(scenario))
        if not os.path.isfile(path):
            raise FileNotFoundError(f"study: scenario file {path} does not exist")
        source = ("file", path, path + ":" + _hash_file(path))
    pairs = []
    if gcode:
        g = os.path.abspath(os.fspath(gcode))
        if not os.path.isfile(g):
            raise FileNotFoundError(f"study: G-code programme {g} does not exist")
        pairs.append(("path.gcode", g))
        source = (source[0], source[1], source[2] + "|" + g + ":" + _hash_file(g))
    return source, pairs


def _layout(vary, points, draws, seed):
    """The study's dimensions and its points: (dims, coords, draw_coords, [(index, overrides)])."""
    from . import keys as _keys
    known = {k["key"] for k in _keys()}
    for k in list(vary) + [k for p in (points or []) for k in p]:
        if k not in known:
            raise ValueError(f"study: {k!r} is not a scenario key (dexelmill keys lists them)")
    if points is not None:
        if vary:
            raise ValueError("study: give vary or points, not both")
        if not points:
            raise ValueError("study: points is empty")
        return (["point"], {"point": np.arange(len(points))}, {},
                [((i,), dict(p)) for i, p in enumerate(points)])
    if not vary:
        raise ValueError("study: vary is empty: name at least one key with its values")
    grid = {k: np.asarray(v) for k, v in vary.items() if not isinstance(v, (Uniform, Normal))}
    random = {k: v for k, v in vary.items() if isinstance(v, (Uniform, Normal))}
    for k, v in grid.items():
        if v.ndim != 1 or v.size == 0:
            raise ValueError(f"study: vary[{k!r}] must be a non-empty list of values")
    dims = list(grid)
    coords = dict(grid)
    draw_coords = {}
    if random:
        if not (isinstance(draws, int) and draws >= 1):
            raise ValueError(f"study: draws = {draws!r}: a Monte Carlo study needs draws >= 1")
        rng = np.random.default_rng(seed)
        draw_coords = {k: d.draw(rng, draws) for k, d in sorted(random.items())}
        dims.append("draw")
        coords["draw"] = np.arange(draws)
    shape = [len(coords[d]) for d in dims]
    out = []
    for index in np.ndindex(*shape):
        o = {}
        for axis, d in enumerate(dims):
            if d == "draw":
                o.update({k: float(v[index[axis]]) for k, v in draw_coords.items()})
            else:
                o[d] = coords[d][index[axis]].item()
        out.append((index, o))
    return dims, coords, draw_coords, out


def _point_id(identity, sets, overrides):
    spec = json.dumps({"scenario": identity, "sets": sets, "overrides": sorted(overrides.items())}, sort_keys=True)
    return hashlib.sha256(spec.encode()).hexdigest()[:20]


def run_point(task):
    """One point: the scenario with the point's keys, run as `dexelmill run` does. Never raises: a
    refusal or a failure comes back as its reason. Runs in a Dask worker (or anywhere)."""
    import dexelmill
    t0 = time.perf_counter()
    record = {"id": task["id"], "overrides": task["overrides"], "ok": False}
    try:
        settings = _settings(list(task["pairs"]) + list(task["overrides"].items()))
        kind, what = task["source"]
        # the study's sets, then the point's keys (and the programme) in place of the scenario's
        if kind == "file":
            sc = dexelmill.Scenario.load(what, list(task["sets"]), settings=settings)
        else:
            sc = dexelmill.Scenario.from_dict(what, list(task["sets"]), settings=settings)
        if task.get("series"):
            text, series = dexelmill._core.run_summary(sc, True)
        else:
            text, series = dexelmill._core.run_summary(sc), None
        record.update(ok=True, summary=json.loads(text))
    except Exception as e:  # a refused key, a failed import: recorded at its point
        record["error"] = f"{type(e).__name__}: {e}"
        series = None
    record["wall_s"] = time.perf_counter() - t0
    out = task.get("out")
    if out:
        pdir = os.path.join(out, "points")
        os.makedirs(pdir, exist_ok=True)
        if series is not None:
            np.savez(os.path.join(pdir, task["id"] + ".npz"), **series)
        tmp = os.path.join(pdir, f".{task['id']}.{os.getpid()}.tmp")
        with open(tmp, "w") as f:
            json.dump(record, f)
        os.replace(tmp, os.path.join(pdir, task["id"] + ".json"))  # whole or not at all
    return record


def _load_done(out, ids):
    done = {}
    pdir = os.path.join(out, "points")
    for i in ids:
        p = os.path.join(pdir, i + ".json")
        if os.path.isfile(p):
            try:
                with open(p) as f:
                    done[i] = json.load(f)
            except (OSError, ValueError):
                pass  # damaged: run again
    return done


def _dataset(dims, coords, draw_coords, layout, records, attrs):
    import xarray as xr
    shape = tuple(len(coords[d]) for d in dims)
    data = {name: np.full(shape, np.nan) for name, _, _ in FIGURES}
    stable = np.full(shape, -1, dtype=np.int8)
    rises = np.full(shape, -1, dtype=np.int32)
    halted = np.zeros(shape, dtype=np.int8)
    flags = np.full(shape, "", dtype=object)
    error = np.full(shape, "", dtype=object)
    for (index, _), rec in zip(layout, records):
        if not rec.get("ok"):
            error[index] = rec.get("error", "not run")
            continue
        s = rec["summary"]
        for name, _, read in FIGURES:
            data[name][index] = read(s)
        if "stable" in s:
            stable[index] = 1 if s["stable"] else 0
        rises[index] = s["online_chatter"]["rises"]
        halted[index] = 1 if "halted" in s else 0
        flags[index] = ",".join(s["flags"])
    ds = xr.Dataset(coords={d: coords[d] for d in dims})
    for name, unit, _ in FIGURES:
        ds[name] = (dims, data[name], {"units": unit} if unit else {})
    ds["stable"] = (dims, stable, {"meaning": "1 stable, 0 chatter (the time-domain verdict), -1 not evaluated or failed"})
    ds["online_rises"] = (dims, rises, {"meaning": "how often the online chatter flag rose (-1: failed)"})
    # One answer per point: the time-domain verdict where it is evaluated (a straight cut on a
    # vibrating structure), else the online detector's (a programme): 1 chatter, 0 none, -1 failed.
    chatter = np.where(stable >= 0, 1 - stable, np.where(rises > 0, 1, np.where(rises == 0, 0, -1))).astype(np.int8)
    ds["chatter"] = (dims, chatter, {"meaning": "1 chatter, 0 none: the time-domain verdict (stable) where evaluated, "
                                                "else the online flag (online_rises > 0); -1 failed"})
    ds["halted"] = (dims, halted, {"meaning": "1: the cut halted (summary.json's halted)"})
    ds["flags"] = (dims, flags, {"meaning": "the run's flags, comma-separated"})
    ds["error"] = (dims, error, {"meaning": "why the point has no result (a refused key, a failed run); empty when it ran"})
    for k, v in draw_coords.items():
        ds.coords[k] = ("draw", v)
    for d in dims:
        if d != "draw" and d != "point":
            ds[d].attrs["meaning"] = "scenario key"
    if "point" in dims:
        keys = sorted({k for _, o in layout for k in o})
        for k in keys:
            ds.coords[k] = ("point", np.array([o.get(k, np.nan) for _, o in layout]))
    ds.attrs.update(attrs)
    return ds


def study(scenario, vary=None, client=None, out=None, *, points=None, draws=None, seed=0, sets=(), gcode=None,
          scheduler=None, workers=None, series=False, progress=True, on_result=None):
    """Runs a parameter study on Dask and returns its xarray Dataset (see the module's text).

    scenario: a scenario file or a dict of tables (as Scenario.from_dict); sets: overrides
    ("table.key=value") for every point; gcode: a programme for every point (path.gcode);
    series: also keep each point's time series in out/points/<id>.npz; on_result(record, done, total)
    is called in the client as each point finishes (records of skipped points included)."""
    source, base_pairs = _scenario_source(scenario, gcode)
    base_sets = [f"{k}={v}" for k, v in base_pairs] + list(sets)  # what the points share, as named
    dims, coords, draw_coords, layout = _layout(vary or {}, points, draws, seed)
    identity = source[2]
    tasks = []
    for _, o in layout:
        tasks.append({"id": _point_id(identity, base_sets, o), "source": source[:2], "sets": list(sets),
                      "pairs": base_pairs, "overrides": o, "out": os.path.abspath(out) if out else None, "series": series})
    if out:
        os.makedirs(out, exist_ok=True)
    done = _load_done(out, [t["id"] for t in tasks]) if out else {}
    # A record of a failed worker or a finished point, by id; ids repeat when points do.
    results = dict(done)
    todo = {t["id"]: t for t in tasks if t["id"] not in results}
    total = len({t["id"] for t in tasks})
    t_start = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total, initial=len(results), unit="point", desc="study", file=sys.stderr, dynamic_ncols=True)
    failed = sum(1 for r in results.values() if not r.get("ok"))
    if on_result:
        for n, r in enumerate(results.values(), 1):
            on_result(r, n, total)
    own_cluster = None
    if todo:
        from distributed import Client, LocalCluster, as_completed
        if client is None:
            if scheduler:
                client = Client(scheduler)
            else:
                # The workers import dexelmill as this process does.
                here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
                path = os.environ.get("PYTHONPATH", "")
                if here not in path.split(os.pathsep):
                    os.environ["PYTHONPATH"] = here + (os.pathsep + path if path else "")
                own_cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
                client = Client(own_cluster)
            own_client = True
        else:
            own_client = False
        try:
            futures = client.map(run_point, list(todo.values()), key=[f"dexelmill-point-{i}" for i in todo], pure=False)
            by_future = dict(zip(futures, todo))
            for fut in as_completed(futures):
                pid = by_future[fut]
                try:
                    rec = fut.result()
                except Exception as e:  # the task's workers died too often (KilledWorker) or it was lost
                    rec = {"id": pid, "overrides": todo[pid]["overrides"], "ok": False,
                           "error": f"{type(e).__name__}: {e}"}
                results[pid] = rec
                failed += 0 if rec.get("ok") else 1
                if bar is not None:
                    bar.set_postfix(failed=failed, refresh=False)
                    bar.update(1)
                if on_result:
                    on_result(rec, len(results), total)
        finally:
            if own_client:
                client.close()
            if own_cluster is not None:
                own_cluster.close()
    if bar is not None:
        bar.close()
    records = [results[t["id"]] for t in tasks]
    attrs = {
        "title": "dexelmill parameter study",
        "scenario": source[1] if source[0] == "file" else "<dict>",
        "sets": json.dumps(base_sets),
        "vary": json.dumps({k: (repr(v) if isinstance(v, (Uniform, Normal)) else list(np.asarray(v).tolist()))
                            for k, v in (vary or {}).items()}),
        "draws": draws or 0,
        "seed": seed,
        "points_run": len(todo),
        "points_reused": len(tasks) - len(todo),
        "points_failed": sum(1 for r in records if not r.get("ok")),
        "wall_time_s": time.perf_counter() - t_start,
        "run_time_s": sum(r.get("wall_s", 0.0) for r in results.values() if r["id"] in todo),
    }
    ds = _dataset(dims, coords, draw_coords, layout, records, attrs)
    if out:
        ds.to_netcdf(os.path.join(out, "study.nc"))
    return ds


def plot(ds, path, scenario=None, sets=()):
    """Draws the study: over spindle.rpm x cutting.depth a stability map coloured by the vibration
    (the non-synchronous RMS), chatter marked, the sdm lobes of `scenario` over it; a Monte Carlo
    study as the probability of chatter over the draws; otherwise the largest force per point."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    if "spindle.rpm" in ds.dims and "cutting.depth" in ds.dims:
        rpm = ds["spindle.rpm"].values
        depth_mm = ds["cutting.depth"].values * 1e3
        if "draw" in ds.dims:
            chatter = (ds["stable"] == 0).sum("draw") / ((ds["stable"] >= 0).sum("draw").clip(min=1))
            z = chatter.transpose("cutting.depth", "spindle.rpm").values
            m = ax.pcolormesh(rpm, depth_mm, z, shading="nearest", cmap="RdYlGn_r", vmin=0, vmax=1)
            fig.colorbar(m, ax=ax, label=f"probability of chatter ({ds.sizes['draw']} draws)")
        else:
            v = ds["vibration"].transpose("cutting.depth", "spindle.rpm").values
            m = ax.pcolormesh(rpm, depth_mm, np.log10(np.clip(v, 1e-12, None)), shading="nearest", cmap="viridis")
            fig.colorbar(m, ax=ax, label="log10 non-synchronous vibration (m)")
            s = ds["stable"].transpose("cutting.depth", "spindle.rpm").values
            rr, dd = np.meshgrid(rpm, depth_mm)
            ax.scatter(rr[s == 0], dd[s == 0], marker="x", color="r", label="chatter")
            ax.scatter(rr[s == 1], dd[s == 1], marker="o", facecolors="none", edgecolors="w", label="stable")
        if scenario is not None:
            import dexelmill
            sc = (dexelmill.Scenario.load(os.fspath(scenario), list(sets)) if not isinstance(scenario, dict)
                  else dexelmill.Scenario.from_dict(scenario, list(sets)))
            fine = np.linspace(rpm.min(), rpm.max(), 200)
            lobes = dexelmill.lobes(sc, list(fine), "sdm")
            ax.plot(fine, lobes["critical_depth"] * 1e3, "k-", label="sdm lobes (nominal)")
        ax.set_xlabel("spindle speed (rev/min)")
        ax.set_ylabel("depth of cut (mm)")
        ax.set_ylim(depth_mm.min(), depth_mm.max())
        ax.legend(loc="upper right", fontsize=8)
    else:
        dims = [d for d in ds.dims]
        f = np.hypot(np.fmax(np.abs(ds["fx_max"]), np.abs(ds["fx_min"])),
                     np.fmax(np.abs(ds["fy_max"]), np.abs(ds["fy_min"])))
        if len(dims) == 2:
            a, b = dims
            m = ax.pcolormesh(ds[b].values, ds[a].values, f.transpose(a, b).values, shading="nearest", cmap="magma")
            fig.colorbar(m, ax=ax, label="largest force (N)")
            c = ds["chatter"].transpose(a, b).values
            bb, aa = np.meshgrid(ds[b].values, ds[a].values)
            ax.scatter(bb[c == 1], aa[c == 1], marker="x", color="c", label="chatter")
            ax.scatter(bb[c == 0], aa[c == 0], marker="o", facecolors="none", edgecolors="w", label="no chatter")
            ax.set_xlabel(b)
            ax.set_ylabel(a)
            ax.legend(loc="upper right", fontsize=8)
        else:
            d = dims[0]
            ax.plot(ds[d].values, f.values, "o-")
            ax.set_xlabel(d)
            ax.set_ylabel("largest force (N)")
    ax.set_title(f"dexelmill study of {os.path.basename(ds.attrs.get('scenario', ''))}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _parse_vary(text):
    """KEY=V1,V2,... | KEY=START:STOP:N | KEY=uniform:LO:HI | KEY=normal:MEAN:SD"""
    if "=" not in text:
        raise ValueError(f"--vary {text}: write KEY=V1,V2,... or KEY=START:STOP:N (or uniform:LO:HI, normal:MEAN:SD)")
    key, spec = text.split("=", 1)

    def num(s):
        try:
            return float(s)
        except ValueError:
            raise ValueError(f"--vary {text}: {s!r} is not a number") from None
    parts = spec.split(":")
    if parts[0] in ("uniform", "normal"):
        if len(parts) != 3:
            raise ValueError(f"--vary {text}: {parts[0]} takes two numbers ({parts[0]}:A:B)")
        return key, (Uniform if parts[0] == "uniform" else Normal)(num(parts[1]), num(parts[2]))
    if len(parts) == 3:
        n = parts[2]
        if not n.isdigit() or int(n) < 1:
            raise ValueError(f"--vary {text}: START:STOP:N needs a whole N >= 1, got {n!r}")
        return key, np.linspace(num(parts[0]), num(parts[1]), int(n))
    if len(parts) != 1:
        raise ValueError(f"--vary {text}: write KEY=V1,V2,... or KEY=START:STOP:N")
    values = []
    for v in spec.split(","):
        try:
            values.append(float(v))
        except ValueError:
            values.append(v)  # a choice key's value
    return key, values


def main(argv=None):
    p = argparse.ArgumentParser(prog="dexelmill study", description=(
        "A parameter study on Dask: every point one `dexelmill run`; writes OUT/study.nc (netCDF: the summary "
        "figures over the study's dimensions), OUT/points/ (one result per point: a study run again skips "
        "them) and OUT/study.png."))
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument("--vary", action="append", default=[], metavar="KEY=VALUES",
                   help="KEY=V1,V2,... or KEY=START:STOP:N (a grid dimension), KEY=uniform:LO:HI or "
                        "KEY=normal:MEAN:SD (Monte Carlo, --draws); repeatable")
    p.add_argument("--draws", type=int, default=None, help="Monte Carlo draws (with a distribution in --vary)")
    p.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo draws (default 0)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override for every point")
    p.add_argument("--gcode", help="run this G-code programme at every point (path.gcode)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786); default: a local "
                                       "cluster of --workers processes")
    p.add_argument("--workers", type=int, default=None, help="worker processes of the local cluster (default: one "
                                                            "per core)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--series", action="store_true", help="keep each point's time series (OUT/points/*.npz)")
    p.add_argument("--no-plot", action="store_true", help="do not draw OUT/study.png")
    a = p.parse_args(argv)
    try:
        vary = dict(_parse_vary(v) for v in a.vary)
        if a.workers is not None and a.workers < 1:
            raise ValueError(f"--workers {a.workers}: allowed 1 or more")
        if a.draws is not None and a.draws < 1:
            raise ValueError(f"--draws {a.draws}: allowed 1 or more")
        ds = study(a.scenario, vary, out=a.out, draws=a.draws, seed=a.seed, sets=a.set, gcode=a.gcode,
                   scheduler=a.scheduler, workers=a.workers, series=a.series)
    except (ValueError, FileNotFoundError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    n = int(np.prod([ds.sizes[d] for d in ds.dims]))
    print(f"{a.out}/study.nc: {n} points over {', '.join(f'{d} ({ds.sizes[d]})' for d in ds.dims)}; run "
          f"{ds.attrs['points_run']}, reused {ds.attrs['points_reused']}, failed {ds.attrs['points_failed']}; "
          f"{ds.attrs['wall_time_s']:.1f} s")
    if ds.attrs["points_failed"]:
        errors = ds["error"].values.ravel()
        print(f"first failure: {next(e for e in errors if e)}")
    if not a.no_plot:
        plot(ds, os.path.join(a.out, "study.png"), a.scenario, a.set)
        print(f"wrote {a.out}/study.png")
    return 1 if ds.attrs["points_failed"] == n else 0


if __name__ == "__main__":
    sys.exit(main())
