"""Tests of the Python module (Debian's python3-pytest; `make test` runs them through CTest).

Each test compares with an independent path through the same core (the step-by-step update against
the vectorised run, a restored state against the uninterrupted run), with a published figure, or
checks a refusal."""
import os
import threading
import time

import numpy as np
import pytest

import dexelmill

SOURCE = os.environ.get("DEXELMILL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TABLE2 = os.path.join(SOURCE, "examples", "table2.toml")
# The paper's field, named: a Simulator or Process is driven by its caller, for which "auto" takes the
# general workpiece; these tests compare it with the run of the scenario's own straight path.
SINGLE = 'workpiece.model="single"'


def test_run_equals_update_step_by_step():
    # Table 2 at 600 rpm and 30 mm (chatter: any difference would grow): the vectorised run and
    # the Simulator driven cycle by cycle from Python give the same forces, bit for bit.
    sc = dexelmill.Scenario.load(TABLE2, ["cutting.depth=0.03", "simulation.duration=1.0", SINGLE])
    r = dexelmill.run(sc)
    assert r["fx"].shape == (sc.cycles + 1,)
    sim = dexelmill.Simulator(sc)
    fx = np.array([sim.update(*sc.input_at(n * sc.cycle_time))["fx"] for n in range(sc.cycles + 1)])
    assert np.array_equal(fx, r["fx"])
    assert np.max(np.abs(r["fx"])) > 100.0  # it cut


def test_auto_follows_any_path_the_caller_commands():
    # workpiece.model = "auto" with a plain rectangle: a Simulator, a Process and run with inputs are
    # driven by their caller, so they take the general workpiece, which follows an arc after the
    # straight entry (as the HAL component and the FMU); the paper's field, named, halts there.
    arc = []
    for j in range(5001):  # at 50 mm/s in from -x, then 20 mm on a 40 mm radius; Table 2's tool
        s = 0.05 * j * 2e-4
        if s < 0.03:
            arc.append((-0.012 + s, 0.0, 600.0, 0.005))
        else:
            a = (s - 0.03) / 0.04
            arc.append((0.018 + 0.04 * np.sin(a), 0.04 * (1.0 - np.cos(a)), 600.0, 0.005))
    arc = np.array(arc)
    halting = int(dexelmill.Flag.path_not_representable)
    for model in ("auto", "single"):
        sc = dexelmill.Scenario.load(TABLE2, [f'workpiece.model="{model}"', "structure.model=\"rigid\""])
        sim, proc = dexelmill.Simulator(sc), dexelmill.Process(sc)
        flags_sim = flags_proc = 0
        cut_on_arc = False
        for j, row in enumerate(arc):
            o = sim.update(*row)
            flags_sim |= int(o.flags)
            flags_proc |= int(proc.update(*row).output.flags)
            cut_on_arc = cut_on_arc or (j > 3500 and o.chip_max > 0.0)
        flags_run = int(np.bitwise_or.reduce(dexelmill.run(sc, arc)["flags"].astype(np.int64)))
        for flags in (flags_sim, flags_proc, flags_run):
            assert bool(flags & halting) == (model == "single"), (model, flags)
        assert cut_on_arc == (model == "auto")


def test_given_inputs_and_their_shape():
    sc = dexelmill.Scenario.load(TABLE2, ["simulation.duration=0.2"])
    inputs = np.array([sc.input_at(n * sc.cycle_time) for n in range(sc.cycles + 1)])
    assert np.array_equal(dexelmill.run(sc, inputs)["fx"], dexelmill.run(sc)["fx"])
    with pytest.raises(ValueError, match="shape"):
        dexelmill.run(sc, np.zeros((10, 3)))


def test_state_restores_bit_identically():
    sc = dexelmill.Scenario.load(TABLE2, ["cutting.depth=0.03", "simulation.duration=1.0"])
    sim = dexelmill.Simulator(sc)
    half = sc.cycles // 2
    for n in range(half):
        sim.update(*sc.input_at(n * sc.cycle_time))
    saved = sim.state()
    first = [sim.update(*sc.input_at(n * sc.cycle_time))["fy"] for n in range(half, sc.cycles)]
    sim.restore(saved)
    again = [sim.update(*sc.input_at(n * sc.cycle_time))["fy"] for n in range(half, sc.cycles)]
    assert first == again
    other = dexelmill.Simulator(dexelmill.Scenario.load(TABLE2, ["tool.teeth=4"]))
    with pytest.raises(ValueError, match="not a state"):
        other.restore(saved)


def test_config_errors_name_the_key():
    with pytest.raises(dexelmill.ConfigError, match=r"tool\.radius = -1 is out of range"):
        dexelmill.Scenario.load(TABLE2, ["tool.radius=-1"])
    with pytest.raises(ValueError, match=r"tool\.helix_deg = 85"):
        dexelmill.Scenario.from_dict({"tool": {"helix_deg": 85}})
    with pytest.raises(dexelmill.ConfigError, match="cannot open"):
        dexelmill.Scenario.load("/nonexistent.toml")


def test_from_dict_is_the_scenario_file():
    d = {
        "tool": {"radius": 0.01, "teeth": 2, "helix_deg": 30.0},
        "cutting": {"depth": 0.005},
        "path": {"start": [-0.012, 0.0], "feed": 0.01, "segment": [{"to": [0.05, 0.0]}, {"to": [0.05, 0.02]}]},
        "simulation": {"dt": 2e-4},
    }
    a = dexelmill.Scenario.from_dict(d)
    b = dexelmill.Scenario.from_toml(
        "[tool]\nradius = 0.01\nteeth = 2\nhelix_deg = 30.0\n[cutting]\ndepth = 0.005\n[path]\n"
        "start = [-0.012, 0.0]\nfeed = 0.01\n[[path.segment]]\nto = [0.05, 0.0]\n[[path.segment]]\n"
        "to = [0.05, 0.02]\n[simulation]\ndt = 2e-4\n")
    assert a.cycles == b.cycles and a.slices == b.slices > 1
    assert np.array_equal(dexelmill.run(a)["fy"], dexelmill.run(b)["fy"])


def test_lobes_at_600_rpm_are_the_papers():
    # Fig. 16: a_lim = 16.6 mm at 600 rpm (zoa 16.7 mm; 1 % for the paper's rounding).
    sc = dexelmill.Scenario.load(TABLE2)
    z = dexelmill.lobes(sc, [600.0], "zoa")
    assert z["critical_depth"][0] == pytest.approx(0.0166, rel=0.01)
    s = dexelmill.lobes(sc, [600.0], "sdm")
    assert s["critical_depth"][0] == pytest.approx(z["critical_depth"][0], rel=0.02)  # full slot
    with pytest.raises(ValueError, match="method"):
        dexelmill.lobes(sc, [600.0], "fast")


def test_runs_in_threads_release_the_gil():
    # Two runs at once from two Python threads: both finish with the single-threaded result.
    sc = dexelmill.Scenario.load(TABLE2, ["simulation.duration=0.5"])
    ref = dexelmill.run(sc)["fx"]
    out = [None, None]

    def work(i):
        out[i] = dexelmill.run(sc)["fx"]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(o, ref) for o in out)


def test_a_run_lets_other_python_threads_run():
    # While a run is inside the simulator, this thread keeps executing Python: the longest pause
    # between two of its loop iterations stays far below the run's length. A run that held the GIL
    # would stop this thread for all of it (the pause would be the run's whole length).
    sc = dexelmill.Scenario.load(TABLE2, ["simulation.duration=2.0", "simulation.dt=2.0e-5"])
    started, done = threading.Event(), threading.Event()
    span = {}

    def work():
        started.set()
        t0 = time.perf_counter()
        dexelmill.run(sc)
        span["run"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    longest, last = 0.0, time.perf_counter()
    while not done.is_set():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    t.join()
    assert span["run"] > 0.05, span  # long enough to tell the two apart
    assert longest < 0.5 * span["run"], (longest, span["run"])


def test_keys_are_the_readers_and_document_from_dict():
    ks = {k["key"]: k for k in dexelmill.keys()}
    assert ks["tool.radius"]["allowed"] == "[1e-06, 1] m"
    # The docstring lists every key, generated from the same table the reader checks against.
    for name in ks:
        assert name in dexelmill.Scenario.from_dict.__doc__
    # The range the table states is the one the reader enforces.
    with pytest.raises(ValueError, match=r"tool.radius = 5e-07 is out of range: allowed \[1e-06, 1\] m"):
        dexelmill.Scenario.from_dict({"tool": {"radius": 5e-7}})
    assert dexelmill.Scenario.from_dict({"tool": {"radius": 1e-6}}).teeth == 1


def test_result_and_flag_are_the_codes_tables():
    assert dexelmill.Result.ok == 0 and dexelmill.Result.halted == 3
    assert dexelmill.Flag.step_exceeds_pitch == 4 and dexelmill.Flag.intervals_exhausted == 64
    assert [r.name for r in dexelmill.Result] == ["ok", "capacity_reached", "invalid_input", "halted"]
    sc = dexelmill.Scenario.load(TABLE2, ["simulation.duration=0.1"])
    sim = dexelmill.Simulator(sc)
    sim.update(*sc.input_at(0.0))
    out = sim.update(float("nan"), 0.0, 600.0, 0.01)
    assert out.result is dexelmill.Result.invalid_input
    assert dexelmill.Flag.invalid_input in dexelmill.Flag(int(out.flags))


def test_output_is_a_class_with_the_fields_of_the_table():
    sc = dexelmill.Scenario.load(TABLE2, ["simulation.duration=0.6"])
    sim = dexelmill.Simulator(sc)
    for n in range(sc.cycles + 1):
        out = sim.update(*sc.input_at(n * sc.cycle_time))
    assert isinstance(out, dexelmill.Output)
    for name in dexelmill.OUTPUT_FIELDS:
        assert out[name] == getattr(out, name)
    assert len(out.chip) == sc.teeth and out.chip_max == max(out.chip)
    assert out.deflection_x == out.x - out.u_x
    assert out.fx == pytest.approx(-300.0, abs=3.0)  # Table 2 at 10 mm, full immersion (Fig. 13): 1 %


def test_update_into_fills_preallocated_arrays_as_update_does():
    import tracemalloc
    sc = dexelmill.Scenario.load(TABLE2, ["cutting.depth=0.03", "simulation.duration=0.6", SINGLE])
    inputs = sc.inputs()
    assert inputs.shape == (sc.cycles + 1, 4)
    out = np.zeros((len(inputs), len(dexelmill.OUTPUT_FIELDS)))
    buffer = out.ctypes.data
    sim = dexelmill.Simulator(sc)
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    code = sim.update_into(inputs, out)
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    # No Python object per cycle: 3001 cycles would take far more than this (a float alone is 24 B).
    assert grown < 4096, grown
    assert out.ctypes.data == buffer and dexelmill.Result(code) is dexelmill.Result.ok
    one = dexelmill.Simulator(sc)
    cols = {n: i for i, n in enumerate(dexelmill.OUTPUT_FIELDS)}
    for k, row in enumerate(inputs):  # the same cycles one call each: the same bits (chatter amplifies)
        o = one.update(*row)
        assert (o.fx, o.fy, o.x, o.flags) == (out[k, cols["fx"]], out[k, cols["fy"]], out[k, cols["x"]], out[k, cols["flags"]])
    with pytest.raises(ValueError, match="shape"):
        sim.update_into(inputs, np.zeros((3, 2)))
    rec = dexelmill.run(sc, structured=True)
    assert rec.dtype.names == dexelmill.OUTPUT_FIELDS
    assert np.array_equal(rec["fx"], dexelmill.run(sc)["fx"])


def test_the_online_monitor_and_the_controller_are_the_hal_components():
    # Table 2 at 600 rpm: 30 mm chatters, 10 mm does not (the paper's Fig. 13/14); the monitor fed
    # cycle by cycle flags as `dexelmill run`'s online detector does.
    for depth in (0.01, 0.03):
        sc = dexelmill.Scenario.load(TABLE2, [f"cutting.depth={depth}", "simulation.duration=1.0"])
        sim = dexelmill.Simulator(sc)
        mon = dexelmill.ChatterMonitor(sim)
        rises, was = 0, False
        for row in sc.inputs():
            mon.observe(sim.update(*row), row[2])
            rises += mon.chatter and not was
            was = mon.chatter
        assert rises == dexelmill.summary(sc)["online_chatter"]["rises"]
        assert (rises > 0) == (depth == 0.03)
    # The control asked at 30 mm with the flag up: a speed whose sdm critical depth is the present
    # depth times (1 + control.margin), within the table's resolution (2 %).
    sc = dexelmill.Scenario.load(TABLE2, ["machine.spindle_rpm=[300.0, 1000.0]"])
    ctl = dexelmill.Controller(sc)
    out = ctl.update(1.0, 600.0, 600.0, 0.03, -900.0, -1500.0, True)
    assert out["stable_rpm"] != 600.0 and out["spindle_override"] == pytest.approx(out["stable_rpm"] / 600.0)
    limit = dexelmill.lobes(sc, [out["stable_rpm"]], "sdm")["critical_depth"][0]
    assert limit >= 0.98 * 0.03 * 1.2, (out, limit)


def test_the_adaptive_feed_holds_a_limit_below_the_cuts_force_by_the_feed_it_asks_for():
    # Table 2's stable 10 mm slot (600 rpm, 20 mm/s) with a force limit of 0.7 times its force at
    # full feed: the force is proportional to the feed, so the held scale is 0.7; the loop here
    # moves the tool at the scale the process asks for, as a CNC would, and tells it the
    # programme's feed (programmed_feed) or not (the scale taken as applied). Both hold the mean
    # force within 3 % of the limit over the last half second (the figure) and the scale
    # within 3 % of 0.7 (the mean force of a slot is proportional to the feed per tooth, Eq. 8).
    # The measure at full feed: the controller's own (a limit it never reaches).
    free = dexelmill.Scenario.load(TABLE2, [SINGLE, "simulation.duration=1.5", "control.force_limit=1e7",
                                            'control.avoidance="off"'])
    p = dexelmill.Process(free, control=True)
    force = [p.update(*row).force for row in free.inputs()]
    full = float(np.mean(force[-300:]))  # N, the mean over the last 0.3 s at full feed (steady)
    limit = 0.7 * full
    sc = dexelmill.Scenario.load(TABLE2, [SINGLE, "simulation.duration=1.5", f"control.force_limit={limit}",
                                          'control.avoidance="off"'])
    feed, cycle = 0.02, sc.cycle_time
    for told in (True, False):
        p = dexelmill.Process(sc, control=True)
        x, scale, forces, scales = -0.01, 1.0, [], []
        for n in range(int(1.5 / cycle) + 1):
            c = p.update(x, 0.0, 600.0, 0.01, 600.0, feed if told else -1.0)
            scale = c.adaptive_feed
            x += scale * feed * cycle
            forces.append(c.force)
            scales.append(scale)
        last = int(0.5 / cycle)
        held = np.abs(np.array(forces[-last:]) - limit) / limit
        assert held.max() < 0.03, (told, held.max())
        assert np.mean(scales[-last:]) == pytest.approx(0.7, rel=0.03), told


def test_the_process_loop_is_the_one_dexelmill_run_runs():
    # Table 2 at 600 rpm, 30 mm (chatter): dexelmill.Process fed cycle by cycle gives the forces of
    # the vectorised run bit for bit, and its online flag rises as often as `dexelmill run`'s.
    sc = dexelmill.Scenario.load(TABLE2, ["cutting.depth=0.03", "simulation.duration=1.0", SINGLE])
    p = dexelmill.Process(sc)
    fx, rises, was = [], 0, False
    for row in sc.inputs():
        c = p.update(*row)
        fx.append(c.output.fx)
        rises += c.chatter and not was
        was = c.chatter
    r = dexelmill.run(sc)
    assert np.array_equal(np.array(fx), r["fx"])
    assert rises == dexelmill.summary(sc)["online_chatter"]["rises"] and rises > 0
    assert p.direction == 1
    # Its state is one value: restored, the same continuation.
    p.reset()
    rows = sc.inputs()
    for row in rows[:300]:
        p.update(*row)
    saved = p.state()
    after = [p.update(*row).output.fx for row in rows[300:400]]
    p.restore(saved)
    assert [p.update(*row).output.fx for row in rows[300:400]] == after
    with pytest.raises(ValueError):
        p.restore(saved[:-1])
    # One signed convention: the spindle turning the other way from the scenario's halts the cut.
    q = dexelmill.Process(sc)
    flags = 0
    for row in rows[:200]:
        u_x, u_y, rpm, depth = row
        flags |= int(q.update(u_x, u_y, -rpm, depth).output.flags)
    assert flags & dexelmill.Flag.spindle_reversed
    with pytest.raises(ValueError, match="direction"):
        dexelmill.Process(sc, direction="sideways")


def test_the_type_stubs_are_the_modules():
    # python/dexelmill/_core.pyi is generated from the compiled module (scripts/python_stubs.py);
    # regenerated here, it must be the committed file, and it must name every public member.
    import importlib.util
    spec = importlib.util.spec_from_file_location("python_stubs", os.path.join(SOURCE, "scripts", "python_stubs.py"))
    stubs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stubs)
    text = stubs.stub(dexelmill._core)
    with open(os.path.join(SOURCE, "python", "dexelmill", "_core.pyi")) as f:
        assert f.read() == text, "run scripts/python_stubs.py build --write"
    import ast
    tree = ast.parse(text)
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in vars(dexelmill._core) if not n.startswith("_")}
    assert public <= names, public - names
    process = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Process")
    update = next(f for f in process.body if isinstance(f, ast.FunctionDef) and f.name == "update")
    assert [a.arg for a in update.args.args] == ["self", "u_x", "u_y", "spindle_rpm", "depth", "programmed_rpm",
                                                 "programmed_feed"]


def test_a_dict_is_read_from_its_values_not_as_text():
    # The dict's values go to the scenario reader as values (no TOML text on the way): a text with
    # quotes stays one text, numpy numbers are numbers, settings replace keys after the overrides.
    with pytest.raises(ValueError, match=r'structure\.model = "rigid\\" x = "1" is not allowed'):
        dexelmill.Scenario.from_dict({"structure": {"model": 'rigid\\" x = "1'}})
    a = dexelmill.Scenario.from_dict({"cutting": {"depth": np.float64(0.004)}, "tool": {"teeth": np.int64(3)}})
    assert a.depth == 0.004 and a.teeth == 3
    assert dexelmill.Scenario.from_dict({"path": {"start": np.array([-0.02, 0.0])}}).cycles > 0
    b = dexelmill.Scenario.from_dict({"cutting": {"depth": 0.004}}, ["cutting.depth=0.002"],
                                     settings={"cutting": {"depth": 0.006}})
    assert b.depth == 0.006
    c = dexelmill.Scenario.load(TABLE2, ["cutting.depth=0.02"], settings={"cutting": {"depth": 0.03}})
    assert c.depth == 0.03
    with pytest.raises(ValueError, match=r"tool\.radius = \{1\}: allowed numbers"):
        dexelmill.Scenario.from_dict({"tool": {"radius": {1}}})


def _delay_equation_growth(rpm, depth, pitch_deg, kt, kr, w0, zeta, k, seconds=4.0, dt=2e-5):
    """Growth rate (1/s) of the free vibration of the linear regenerative delay equation, integrated
    directly (no sdm, no dexels): one mode in x, a full slot fed along +x, teeth turning
    counter-clockwise at angle theta from the feed, each cutting h = (x(t) - x(t - tau_j)) cos theta
    on the front half (|theta| < 90 deg) with the force F_x = a h (kt sin theta - kr cos theta), tau_j
    the time the tooth ahead took to the same angle. The static chip is left out: its forced
    response does not change the growth of a linear equation."""
    m = k / w0 ** 2
    c = 2.0 * zeta * w0 * m
    om = 2.0 * np.pi * rpm / 60.0
    ang = np.radians(np.cumsum([0.0] + list(pitch_deg[:-1])))
    teeth = len(pitch_deg)
    tau = np.array([np.radians(pitch_deg[j]) / om for j in range(teeth)])  # tooth j+1 leads j by pitch j
    nd = int(tau.max() / dt) + 3
    n = int(seconds / dt)
    x = np.zeros(n + nd)
    x[:nd] = 1e-6 * np.sin(300.0 * dt * np.arange(nd))  # a history to start from
    i0, xv, v = nd - 1, x[nd - 1], 0.0
    lags = tau / dt
    for i in range(i0, n + nd - 1):
        t = (i - i0) * dt
        f = 0.0
        for j in range(teeth):
            th = (om * t + ang[j] + np.pi) % (2.0 * np.pi) - np.pi
            if -0.5 * np.pi < th < 0.5 * np.pi:
                back = i - lags[j]
                ia = int(back)
                w = back - ia
                h = (xv - (x[ia] * (1.0 - w) + x[ia + 1] * w)) * np.cos(th)
                f += depth * h * (kt * np.sin(th) - kr * np.cos(th))
        v += (f - c * v - k * xv) / m * dt
        xv += v * dt
        x[i + 1] = xv
    per = int(round(2.0 * np.pi / om / dt))  # one revolution, the period of a variable pitch
    peaks = np.array([np.abs(x[nd + q:nd + q + per]).max() for q in range(0, n - per, per)])
    half = len(peaks) // 2
    return np.polyfit(np.arange(half, len(peaks)) * per * dt, np.log(peaks[half:]), 1)[0]


def test_sdm_for_a_variable_pitch_is_the_delay_equation_integrated_directly():
    # Table 2's structure and force law with four teeth at 70/110/70/110 deg, 400 rev/min: the
    # near-synchronous case (chatter 1.5 rad/s off the 13th spindle harmonic) where the dexel
    # model's time-domain limit is 8-20 % above sdm's (issue 27 item 5, open). The linear equation
    # integrated directly decays 3 % below sdm's critical depth and grows 3 % above it (the
    # issue's bound): sdm is the linear theory here, the difference is the dexel model's. Measured:
    # the direct integration crosses zero at 35.3 mm, sdm 35.33 mm.
    pitch = [70.0, 110.0, 70.0, 110.0]
    sc = dexelmill.Scenario.load(TABLE2, ["tool.teeth=4", "tool.pitch_deg=[70, 110, 70, 110]"])
    limit = dexelmill.lobes(sc, [400.0], "sdm")["critical_depth"][0]
    law = dict(kt=1.0e8, kr=0.6e8, w0=500.0, zeta=0.1, k=1.0e7)  # examples/table2.toml
    assert _delay_equation_growth(400.0, 0.97 * limit, pitch, **law) < 0.0
    assert _delay_equation_growth(400.0, 1.03 * limit, pitch, **law) > 0.0
