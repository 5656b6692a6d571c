#!/usr/bin/python3
"""Headless LinuxCNC front end for dexelmill's hardware-in-the-loop runs.

Started by LinuxCNC as its [DISPLAY] program (`hil_driver.py -ini FILE`): resets E-stop, powers
on, homes, starts halsampler, opens and runs the program named by [DEXELMILL]PROGRAM, waits until
the interpreter is idle, watches the error channel, stops the recorder and exits with a status
(0: the program ran to its end; 1: a LinuxCNC error; 2: a timeout). LinuxCNC then shuts down and
returns that status.
"""
import configparser
import os
import subprocess
import sys
import time

import linuxcnc


def ini_value(path, section, key):
    cp = configparser.ConfigParser(strict=False, interpolation=None, inline_comment_prefixes=("#",))
    cp.read(path)
    return cp.get(section, key)


def main():
    ini = sys.argv[sys.argv.index("-ini") + 1]
    program = ini_value(ini, "DEXELMILL", "PROGRAM")
    raw = ini_value(ini, "DEXELMILL", "RECORD")
    timeout = float(ini_value(ini, "DEXELMILL", "TIMEOUT"))
    try:
        table_timeout = float(ini_value(ini, "DEXELMILL", "TABLE_TIMEOUT"))
    except (configparser.Error, ValueError):
        table_timeout = 600.0  # s: the stability table of the most modes and speeds the keys allow
    status_file = ini_value(ini, "DEXELMILL", "STATUS")

    c = linuxcnc.command()
    s = linuxcnc.stat()
    e = linuxcnc.error_channel()
    errors = []

    def check_errors():
        while True:
            msg = e.poll()
            if not msg:
                return
            kind, text = msg
            if kind in (linuxcnc.NML_ERROR, linuxcnc.OPERATOR_ERROR):
                errors.append(text)

    def wait(cond, seconds, what):
        end = time.time() + seconds
        while time.time() < end:
            s.poll()
            check_errors()
            if errors:
                raise RuntimeError(f"LinuxCNC error while {what}: {errors[0]}")
            if cond():
                return
            time.sleep(0.02)
        raise TimeoutError(f"timed out while {what} ({seconds:g} s; task state {s.task_state}, mode {s.task_mode}, "
                           f"interpreter {s.interp_state}, file {s.file!r}, line {s.current_line})")

    recorder = None
    status = 0
    message = "ok"
    try:
        wait(lambda: True, 5, "connecting")
        c.state(linuxcnc.STATE_ESTOP_RESET)
        c.state(linuxcnc.STATE_ON)
        wait(lambda: s.task_state == linuxcnc.STATE_ON, 10, "powering on")
        c.mode(linuxcnc.MODE_MANUAL)
        c.home(-1)
        wait(lambda: all(s.homed[j] for j in range(s.joints)), 20, "homing")
        c.mode(linuxcnc.MODE_AUTO)
        wait(lambda: s.task_mode == linuxcnc.MODE_AUTO, 5, "switching to auto")
        # The chatter control's stability table is computed beside the servo thread from load on
        # (seconds; minutes with many modes and speeds): the programme starts once it is in use,
        # so that the control acts from the first cut (dexelmill.table-ready).
        def table_ready():
            r = subprocess.run(["halcmd", "-s", "getp", "dexelmill.table-ready"], capture_output=True, text=True)
            return r.returncode == 0 and r.stdout.strip() == "TRUE"
        started = time.time()
        next_note = started + 10.0
        while not table_ready():
            if time.time() > started + table_timeout:
                raise TimeoutError(f"the stability table was not ready after {table_timeout:g} s "
                                   "([DEXELMILL]TABLE_TIMEOUT): fewer [control] speeds or modes")
            if time.time() > next_note:
                print(f"dexelmill-hil: waiting for the stability table ({time.time() - started:.0f} s)", flush=True)
                next_note += 10.0
            time.sleep(0.05)
        print(f"dexelmill-hil: stability table ready after {time.time() - started:.1f} s of waiting", flush=True)
        recorder = subprocess.Popen(["halsampler", "-t"], stdout=open(raw, "w"))
        time.sleep(0.2)
        # Each command is acknowledged by the task before the next one is sent: LinuxCNC's command
        # channel holds one message, and on a loaded machine an AUTO_RUN sent straight after
        # program_open could replace it before the task read it (the programme then never starts).
        for attempt in range(3):
            c.program_open(program)
            if c.wait_complete(10) == -1:
                raise TimeoutError("timed out while opening the program (no answer from the task in 10 s)")
            s.poll()
            if os.path.basename(s.file) == os.path.basename(program):
                break
        else:
            raise RuntimeError(f"LinuxCNC did not open {program} (its status names {s.file!r})")
        # AUTO_RUN is not "complete" until the programme ends, so its start is seen in the status:
        # the interpreter leaves IDLE. Sent once more if the task has not taken it in 10 s.
        def started():
            return s.interp_state != linuxcnc.INTERP_IDLE or s.current_line > 0
        c.auto(linuxcnc.AUTO_RUN, 0)
        try:
            wait(started, 10, "starting the program")
        except TimeoutError:
            c.auto(linuxcnc.AUTO_RUN, 0)
            wait(started, 20, "starting the program (AUTO_RUN sent twice)")
        # While it runs: a halt of the cut (dexelmill.halted) is said at once, with the programme's
        # line; the programme runs on to its end (a halted model never holds the machine).
        run_start = time.time()
        halt_seen = [False, 0.0]

        def done_or_halted():
            now = time.time()
            if not halt_seen[0] and now - halt_seen[1] > 0.25:
                halt_seen[1] = now
                r = subprocess.run(["halcmd", "-s", "getp", "dexelmill.halted"], capture_output=True, text=True)
                if r.returncode == 0 and r.stdout.strip() == "TRUE":
                    halt_seen[0] = True
                    print(f"dexelmill-hil: the cut HALTED at programme line {s.motion_line} "
                          f"({now - run_start:.1f} s into the programme); the programme runs on", flush=True)
            return s.interp_state == linuxcnc.INTERP_IDLE

        wait(done_or_halted, timeout, "running the program")
        s.poll()
        check_errors()
        if errors:
            raise RuntimeError(f"LinuxCNC error: {errors[0]}")
        time.sleep(0.3)  # let the recorder drain the last periods
    except TimeoutError as exc:
        status, message = 2, str(exc)
    except Exception as exc:  # noqa: BLE001 - any failure ends the run with a status
        status, message = 1, str(exc)
    finally:
        if recorder is not None:
            recorder.terminate()
            try:
                recorder.wait(5)
            except subprocess.TimeoutExpired:
                recorder.kill()
        with open(status_file, "w") as f:
            f.write(f"{status}\n{message}\n")
        try:
            c.state(linuxcnc.STATE_ESTOP)
        except Exception:  # noqa: BLE001
            pass
    sys.exit(status)


if __name__ == "__main__":
    main()
