#!/usr/bin/python3
"""End-to-end tests of dexelmill in LinuxCNC's servo loop (run by CTest when LinuxCNC is installed).

Each case starts a real LinuxCNC (its interpreter, trajectory planner and motion controller) with
the dexelmill HAL component, through scripts/dexelmill-hil, and checks the recorded servo periods.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(ROOT, "build")
CLI = os.path.join(BUILD, "bin", "dexelmill")
HIL = os.path.join(ROOT, "scripts", "dexelmill-hil")
GCODE = os.path.join(ROOT, "adapters", "linuxcnc", "gcode")
SCENARIO = os.path.join(ROOT, "adapters", "linuxcnc", "hil.toml")
MODULE = os.path.join(BUILD, "lib", "dexelmill.so")


def leftovers():
    """LinuxCNC processes still alive (zombies waiting for a reaper do not count)."""
    out = subprocess.run(["ps", "-eo", "stat=,comm="], capture_output=True, text=True).stdout
    names = ("rtapi_app", "milltask", "halsampler", "linuxcncsvr", "io", "halui")
    return [l for l in out.splitlines() if l.split()[-1] in names and not l.strip().startswith("Z")]


GENERAL = os.path.join(ROOT, "adapters", "linuxcnc", "hil.toml")
SOLID = os.path.join(ROOT, "adapters", "linuxcnc", "solid.toml")
BALL = os.path.join(ROOT, "adapters", "linuxcnc", "ball.toml")


def hil(program, out, timeout=150, scenario=SCENARIO, control=False):
    return subprocess.run([HIL, program, "--out", out, "--module", MODULE, "--no-plot", "--scenario", scenario]
                          + (["--control"] if control else []), capture_output=True, text=True, timeout=timeout)


def sdm_critical_depth(rpm):
    """The critical depth (m) of the HIL scenario's straight cut at one speed, by sdm."""
    lobes = tempfile.mkdtemp(prefix="hil-sdm-")
    l = subprocess.run([CLI, "lobes", SCENARIO, "--rpm", f"{rpm}:{rpm}:1", "--method", "sdm", "--no-plot", "--out", lobes],
                       capture_output=True, text=True)
    assert l.returncode == 0, l.stdout + l.stderr
    with open(os.path.join(lobes, "lobes.csv")) as f:
        return float(f.read().splitlines()[1].split(",")[1])


def replay(out, scenario=SCENARIO):
    r = subprocess.run([CLI, "replay", os.path.join(out, "servo.csv"), scenario], capture_output=True, text=True)
    with open(os.path.join(out, "replay.json")) as f:
        return r, json.load(f)


class Hil(unittest.TestCase):
    def tearDown(self):
        self.assertEqual(leftovers(), [], "LinuxCNC processes left behind")

    def cut_and_replay(self, program, prefix, scenario=SCENARIO, control=False):
        """Runs a G-code programme through LinuxCNC with dexelmill in the servo loop, replays the
        recording offline and checks that the replayed forces are bit-identical, and that the
        online chatter flag replayed offline is the recorded one in every period."""
        out = tempfile.mkdtemp(prefix=prefix)
        r = hil(os.path.join(GCODE, program), out, scenario=scenario, control=control)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        rr, rep = replay(out, scenario)
        self.assertEqual(rr.returncode, 0, rr.stdout + rr.stderr)
        self.assertTrue(rep["identical"], "replayed forces differ from the HIL run")
        self.assertTrue(rep["online_chatter"]["identical"], rep["online_chatter"])
        return out, rep

    def solid_block_as_offline(self, program, scenario):
        """A programme on a solid block in the loop: no halt, the replay bit-identical, and the
        removed volume (over 2 cm^3) the offline run's within 0.5 %."""
        out, rep = self.cut_and_replay(program, "hil-solid-", scenario=scenario)
        self.assertEqual(rep.get("flags", []), [], rep.get("flags"))
        off = tempfile.mkdtemp(prefix="hil-offline-")
        o = subprocess.run([CLI, "run", scenario, "--gcode", os.path.join(GCODE, program), "--no-plot", "--out", off],
                           capture_output=True, text=True)
        self.assertEqual(o.returncode, 0, o.stdout + o.stderr)
        with open(os.path.join(off, "summary.json")) as f:
            offline = json.load(f)
        removed_hil = rep["workpiece_volume_initial_m3"] - rep["workpiece_volume_final_m3"]
        removed_off = offline["workpiece_volume_initial_m3"] - offline["workpiece_volume_final_m3"]
        self.assertGreater(removed_off, 2e-6)
        self.assertAlmostEqual(removed_hil, removed_off, delta=0.005 * removed_off)

    def test_slot_programme_verdicts_match_the_offline_simulation(self):
        _, rep = self.cut_and_replay("table2_slot.ngc", "hil-slot-")
        self.assertGreater(rep["periods"], 10000)
        passes = rep["passes"]
        self.assertEqual(len(passes), 2, passes)
        self.assertAlmostEqual(passes[0]["depth_m"], 0.010, places=6)
        self.assertAlmostEqual(passes[1]["depth_m"], 0.030, places=6)
        # The offline simulation of Table 2 at the same depths (examples/table2.toml).
        for p in passes:
            tmp = tempfile.mkdtemp(prefix="hil-offline-")
            o = subprocess.run([CLI, "run", os.path.join(ROOT, "examples", "table2.toml"), "--no-plot",
                                "--set", f"cutting.depth={p['depth_m']}", "--out", tmp], capture_output=True, text=True)
            self.assertEqual(o.returncode, 0, o.stdout + o.stderr)
            with open(os.path.join(tmp, "summary.json")) as f:
                offline = json.load(f)
            self.assertEqual(p["stable"], offline["stable"], (p, offline))
        self.assertTrue(passes[0]["stable"])
        self.assertFalse(passes[1]["stable"])
        self.assertAlmostEqual(passes[1]["chatter_frequency_rad_s"], 530.0, delta=0.05 * 530.0)
        # The online flag: never in the stable pass (nor at its entry or exit), early in the other.
        self.assertIsNone(passes[0]["flag_t_s"], passes[0])
        self.assertIsNotNone(passes[1]["flag_t_s"], passes[1])

    def test_ramp_onset_depth_agrees_with_the_time_domain_lobe(self):
        _, rep = self.cut_and_replay("depth_ramp.ngc", "hil-ramp-")
        onset = rep["passes"][0]["onset_depth_m"]
        lobes = tempfile.mkdtemp(prefix="hil-lobe-")
        l = subprocess.run([CLI, "lobes", SCENARIO, "--rpm", "600:600:1", "--method", "time-domain", "--no-plot",
                            "--out", lobes], capture_output=True, text=True)
        self.assertEqual(l.returncode, 0, l.stdout + l.stderr)
        with open(os.path.join(lobes, "lobes.csv")) as f:
            critical = float(f.read().splitlines()[1].split(",")[1])
        # The acceptance: within 10 % (measured: 16.2-16.3 mm against 17.0 mm, whatever the
        # 2 ms by which the programme's start moves from run to run; tests/control_test.cpp
        # TheRampsOnsetDoesNotDependOnTheSeed).
        self.assertAlmostEqual(onset, critical, delta=0.10 * critical)
        # The online flag rises within 1.0 s of the fitted onset (issue 12). Before or after it:
        # near the limit the growth is slow (1.7 1/s) and both the fit's onset and the flag's moment
        # move with the teeth's phase at the entry, which moves with the servo period in which
        # LinuxCNC starts the cut after M3. Measured: +0.47 s (the cut 0.987 s after M3; flag at
        # 16.75 mm) and -0.73 s (0.986 s after M3; a first rise at 15.46 mm, 9 % under the lobe,
        # which falls again: the detector's phase dependence, issue 27).
        p = rep["passes"][0]
        self.assertEqual(p["verdict"], "onset", p)
        self.assertIsNone(p["stable"], p)
        self.assertGreater(p["detection_delay_s"], -1.0, p)
        self.assertLessEqual(p["detection_delay_s"], 1.0, p)

    def test_pocket_and_contour_remove_what_the_offline_run_removes(self):
        """Programmes in any direction with G2/G3 on the general workpiece, in the loop: the
        replay is bit-identical, the spindle turns clockwise as M3 says (from LinuxCNC's signed
        spindle.0.speed-out), and the material the loop removed is the material the offline run
        of the same programme (rs274, dexelmill run --gcode) removes: the controller's exact-stop
        path (G61) sweeps the same region. 0.5 %: the corners, where LinuxCNC's path and the
        programmed one differ by the following error."""
        for program in ("pocket.ngc", "contour.ngc"):
            _, rep = self.cut_and_replay(program, "hil-" + program.split(".")[0] + "-", scenario=GENERAL)
            self.assertEqual(rep["spindle_direction"], "cw", program)
            self.assertEqual(rep.get("flags", []), [], program)
            off = tempfile.mkdtemp(prefix="hil-offline-")
            o = subprocess.run([CLI, "run", GENERAL, "--gcode", os.path.join(GCODE, program), "--no-plot", "--out", off],
                               capture_output=True, text=True)
            self.assertEqual(o.returncode, 0, o.stdout + o.stderr)
            with open(os.path.join(off, "summary.json")) as f:
                offline = json.load(f)
            removed_hil = rep["workpiece_area_initial_m2"] - rep["workpiece_area_final_m2"]
            removed_off = offline["workpiece_area_initial_m2"] - offline["workpiece_area_final_m2"]
            self.assertGreater(removed_off, 5e-4, program)
            self.assertAlmostEqual(removed_hil, removed_off, delta=0.005 * removed_off, msg=program)

    def test_solid_block_pocket_with_helical_entries(self):
        """A CAM-style pocket on a solid block in the loop (solid.toml: no pre-drilled hole; two
        helical entries, two levels): it runs to its end without a halt, the replay is
        bit-identical, and the volume the loop removed is the offline run's of the same programme
        within 0.5 % (the corners, where LinuxCNC's path and the programmed one differ by the
        following error; measured 0.02 %)."""
        self.solid_block_as_offline("solid_pocket.ngc", SOLID)  # over 2 cm^3: both levels were cut

    def test_ball_nose_raster_on_the_solid_block(self):
        """A ball-nose finishing raster in the loop (ball.toml, gcode/ball_raster.ngc: six lines
        whose depth changes along them, step-overs in the material): no halt, the replay is
        bit-identical, and the removed volume is the offline run's within 0.5 % (the path's
        corners, as above; offline it is tools/solid_reference.py's height map within 0.07 %)."""
        self.solid_block_as_offline("ball_raster.ngc", BALL)

    def test_a_halt_is_said_at_once_and_the_programme_runs_to_its_end(self):
        """A plunge into the planar block (halt_plunge.ngc on hil.toml) halts the cut: the runner
        prints it while LinuxCNC runs (the component's reason, the driver's programme line), keeps
        it in hil.json, and the programme runs on to its M2 (the driver's status is ok); the run
        as a whole fails (exit 1: the replay halted, as every halt)."""
        out = tempfile.mkdtemp(prefix="hil-halt-")
        r = hil(os.path.join(GCODE, "halt_plunge.ngc"), out)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("HALTED", r.stderr)
        with open(os.path.join(out, "hil.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["status"], 0, summary)  # the programme ended: LinuxCNC was not held
        self.assertEqual(summary["message"], "ok", summary)
        halt = " ".join(summary.get("halt", []))
        self.assertIn("cannot follow", halt)  # the reason, from the flag table
        self.assertIn("programme line 7", halt)  # the plunge
        # The machine went on: the last G0 brought the tool back to X0 after the halt.
        with open(os.path.join(out, "servo.csv")) as f:
            last = f.read().splitlines()[-1].split(",")
        self.assertAlmostEqual(float(last[2]), 0.0, places=6)

    def test_feed_and_speed_changes_in_the_cut(self):
        out, rep = self.cut_and_replay("feed_speed_change.ngc", "hil-feed-")
        # Mean Fx in the slot follows the feed per revolution the controller produced:
        # -a k_r v tau_rev / 4 (the material-removal relation), at each of the three settings.
        import csv
        with open(os.path.join(out, "servo.csv")) as f:
            rows = list(csv.DictReader(f))
        def mean_fx(x0, x1):
            sel = [float(r["fx_n"]) for r in rows if x0 < float(r["u_x_m"]) < x1 and float(r["depth_m"]) > 0.0079]
            return sum(sel) / len(sel)
        self.assertEqual(rep["online_chatter"]["rises"], 0, rep["online_chatter"])  # no false alarm
        a, kr = 0.008, 0.6e8
        for (x0, x1), v, rpm in (((0.015, 0.035), 0.02, 600), ((0.05, 0.075), 0.01, 600), ((0.095, 0.115), 0.01, 900)):
            expected = -a * kr * v * 60.0 / rpm / 4.0
            self.assertAlmostEqual(mean_fx(x0, x1), expected, delta=0.03 * abs(expected))

    def test_chatter_avoidance_moves_the_spindle_through_linuxcnc_and_the_chatter_dies(self):
        """table2_slot.ngc with the control wired (the spindle command times dexelmill.spindle-override):
        the 30 mm pass chatters,
        the flag rises, LinuxCNC's spindle goes to the stable speed dexelmill chose and the
        vibration decays; the replay is still bit-identical (the override is in the recorded
        speed)."""
        _, rep = self.cut_and_replay("table2_slot.ngc", "hil-avoid-", control=True)
        c = rep["control"]
        change = c["speed_change"]
        self.assertAlmostEqual(change["rpm_from"], 600.0, delta=1.0)
        self.assertGreater(abs(change["rpm_to"] - 600.0), 10.0, change)
        # The speed LinuxCNC turns at is stable at 30 mm with the 20 % margin, by sdm itself.
        self.assertGreater(sdm_critical_depth(round(change["rpm_to"])), 1.2 * 0.030 * 0.99, change)
        self.assertLess(change["vibration_after_m"], 0.01 * change["vibration_before_m"], change)
        self.assertLess(change["t_s"] - c["first_flag_s"], 0.1, c)  # acted on the flag
        self.assertIsNone(rep["passes"][0]["flag_t_s"])

    def test_adaptive_feed_holds_the_force_in_the_loop_and_offline(self):
        """adaptive_ramp.ngc (M52 P1) with motion.adaptive-feed driven by dexelmill and
        motion.requested-vel as its reference: once the force reaches control.force_limit it is
        held within 3 % (the issue's figure; measured 0.33 %); the feed recovers as the depth
        falls; the offline twin (dexelmill run --control) slows the feed as much (3 %)."""
        # The adaptive feed alone, in the loop and offline: avoidance off in both (offline the
        # numerical floor is lower and a slow growth near 11 mm raises the flag, docs/paper-notes.md
        # item 15; a speed change would change the force per feed).
        scenario = os.path.join(tempfile.mkdtemp(prefix="hil-adaptive-scenario-"), "hil.toml")
        with open(SCENARIO) as f:
            text = f.read()
        self.assertIn("margin = 0.2", text)
        with open(scenario, "w") as f:
            f.write(text.replace("margin = 0.2", 'avoidance = "off"\nmargin = 0.2'))
        _, rep = self.cut_and_replay("adaptive_ramp.ngc", "hil-adaptive-", scenario=scenario, control=True)
        self.assertNotIn("speed_change", rep["control"])
        a = rep["control"]["adaptive_feed"]
        self.assertIsNotNone(a["limit_reached_s"], a)
        self.assertLess(a["held_max_deviation"], 0.03, a)
        self.assertLess(a["min_feed_scale"], 0.9, a)
        self.assertGreaterEqual(a["last_feed_scale"], 0.999, a)
        off = tempfile.mkdtemp(prefix="hil-adaptive-offline-")
        o = subprocess.run([CLI, "run", scenario, "--gcode", os.path.join(GCODE, "adaptive_ramp.ngc"), "--control",
                            "--no-plot", "--out", off], capture_output=True, text=True)
        self.assertEqual(o.returncode, 0, o.stdout + o.stderr)
        with open(os.path.join(off, "summary.json")) as f:
            offline = json.load(f)["control"]["adaptive_feed"]
        self.assertAlmostEqual(offline["min_feed_scale"], a["min_feed_scale"], delta=0.03 * a["min_feed_scale"])

    def test_a_linuxcnc_error_makes_the_runner_fail(self):
        out = tempfile.mkdtemp(prefix="hil-missing-")
        r = hil(os.path.join(GCODE, "no_such_program.ngc"), out)
        self.assertNotEqual(r.returncode, 0)
        with open(os.path.join(out, "hil.json")) as f:
            self.assertNotEqual(json.load(f)["status"], 0)

    def test_a_bad_scenario_is_reported_with_its_key(self):
        out = tempfile.mkdtemp(prefix="hil-bad-")
        bad = os.path.join(out, "bad.toml")
        with open(bad, "w") as f:
            f.write("[tool]\nradius = -1\n")
        r = subprocess.run([HIL, os.path.join(GCODE, "table2_slot.ngc"), "--scenario", bad, "--out", out,
                            "--module", MODULE, "--no-plot"], capture_output=True, text=True, timeout=120)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("tool.radius = -1 is out of range", r.stdout + r.stderr)

    def test_a_killed_runner_leaves_nothing_behind(self):
        out = tempfile.mkdtemp(prefix="hil-killed-")
        p = subprocess.Popen([HIL, os.path.join(GCODE, "table2_slot.ngc"), "--out", out, "--module", MODULE,
                              "--no-plot"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.assertTrue(wait_for(lambda: rtapi_running() or p.poll() is not None, 120), "LinuxCNC never came up")
        p.send_signal(signal.SIGTERM)
        self.assertNotEqual(p.wait(60), 0)

    def test_a_killed_realtime_process_fails_the_run_and_leaves_nothing_behind(self):
        """kill -9 of rtapi_app (the process that runs the servo thread and dexelmill) in the
        middle of the programme: the runner must notice, exit non-zero with a message and leave no
        LinuxCNC process (tearDown checks)."""
        out = tempfile.mkdtemp(prefix="hil-rtapi-killed-")
        p = subprocess.Popen([HIL, os.path.join(GCODE, "table2_slot.ngc"), "--out", out, "--module", MODULE,
                              "--no-plot", "--timeout", "60"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True)
        # LinuxCNC is up and the servo thread runs dexelmill: the runner's servo record (servo.raw
        # in its run directory) has grown past a second of servo periods.
        started = time.time()
        self.assertTrue(wait_for(lambda: rtapi_running() or p.poll() is not None, 120), "rtapi_app never ran")
        self.assertTrue(wait_for(lambda: p.poll() is not None or servo_record_bytes(started) > 200_000, 90),
                        "the servo thread never recorded")
        killed = subprocess.run(["pkill", "-9", "-x", "rtapi_app"]).returncode == 0
        self.assertTrue(killed, "rtapi_app was gone before it could be killed")
        output, _ = p.communicate(timeout=180)
        self.assertNotEqual(p.returncode, 0, output)
        self.assertIn("dexelmill-hil:", output)
        with open(os.path.join(out, "hil.json")) as f:
            self.assertNotEqual(json.load(f)["status"], 0)


def rtapi_running():
    return subprocess.run(["pgrep", "-x", "rtapi_app"], stdout=subprocess.DEVNULL).returncode == 0


def servo_record_bytes(since):
    """Size of the newest HIL runner's servo record (a run directory made after `since`)."""
    import glob
    sizes = [os.path.getsize(f) for f in glob.glob(os.path.join(tempfile.gettempdir(), "dexelmill-hil-*", "servo.raw"))
             if os.path.getmtime(os.path.dirname(f)) >= since - 1]
    return max(sizes, default=0)


def wait_for(condition, timeout, every=0.2):
    """Polls condition() until it holds (True) or timeout seconds have passed (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(every)
    return condition()


if __name__ == "__main__":
    unittest.main(verbosity=2)
