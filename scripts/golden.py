#!/usr/bin/python3
"""The golden set: outputs a refactoring must keep bit for bit (issue 22's redesign, and any change
that says it changes no behaviour). Each case is one `dexelmill` command; its output files are
hashed (SHA-256) into tests/golden/manifest.json.

    scripts/golden.py record [BUILD]    runs every case, writes the manifest
    scripts/golden.py compare [BUILD]   runs them again; exit 1 naming each output that changed

The forces and positions come with 17 significant digits (`run --exact`), so a hash that holds
means every bit of every cycle holds. The hot path is compiled twice (x86-64-v3 with FMA, and the
default) and picked at load time; fused multiply-adds round differently, so the manifest keeps the
hashes per path and a CPU of the other kind compares against its own (recorded on such a CPU) or
skips with a message. Timings (RTF, summary.json's cpu time) are not part of it.
"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MANIFEST = os.path.join(ROOT, "tests", "golden", "manifest.json")
HIL = "adapters/linuxcnc/hil.toml"
GCODE = "adapters/linuxcnc/gcode/"
RUN = ["timeseries.csv", "workpiece.csv"]

# (name, arguments of dexelmill, output files, needs rs274)
CASES = [
    ("table1", ["run", "examples/table1.toml", "--exact"], RUN, False),
    ("table1_n4", ["run", "examples/table1_n4.toml", "--exact"], RUN, False),
    ("table1_paper_scheme", ["run", "examples/table1_n4.toml", "--exact", "--set", "simulation.scheme=paper"], RUN, False),
    ("table2_10mm", ["run", "examples/table2.toml", "--exact"], RUN, False),
    ("table2_30mm", ["run", "examples/table2.toml", "--exact", "--set", "cutting.depth=0.03"], RUN, False),
    ("table2_double_shot", ["run", "examples/table2.toml", "--exact", "--set", "structure.integrator=double-shot",
                            "--set", "simulation.duration=0.8"], RUN, False),
    ("low_immersion", ["run", "examples/low_immersion.toml", "--exact", "--set", "simulation.duration=0.3"], RUN, False),
    ("modal_xy", ["run", "examples/modal_xy.toml", "--exact"], RUN, False),
    ("helix_runout_kienzle", ["run", "examples/table1_n4.toml", "--exact", "--set", "tool.helix_deg=30",
                              "--set", "tool.runout_offset=1e-5", "--set", "cutting.mt=0.25", "--set", "cutting.mr=0.3",
                              "--set", "cutting.kte=2e4", "--set", "simulation.duration=1.2"], RUN, False),
    ("general_straight", ["run", "examples/table2.toml", "--exact", "--set", "workpiece.model=general",
                          "--set", "simulation.duration=0.8"], RUN, False),
    ("clockwise_direction", ["run", "examples/table1_n4.toml", "--exact", "--set", "spindle.direction=cw",
                             "--set", "path.direction_deg=90", "--set", "workpiece.model=general",
                             "--set", "path.start=[0.1, -0.06]"], RUN, False),
    ("substeps", ["run", "examples/table1_n4.toml", "--exact", "--set", "spindle.rpm=20000",
                  "--set", "simulation.max_angle_per_step_deg=3"], RUN, False),
    ("pocket", ["run", HIL, "--gcode", GCODE + "pocket.ngc", "--exact"], RUN, True),
    ("contour", ["run", HIL, "--gcode", GCODE + "contour.ngc", "--exact"], RUN, True),
    ("slot_programme", ["run", HIL, "--gcode", GCODE + "table2_slot.ngc", "--exact"], RUN, True),
    ("control_twin", ["run", HIL, "--gcode", GCODE + "adaptive_ramp.ngc", "--exact", "--control"],
     RUN + ["control.csv"], True),
    # The solid block: helical entries (flat end mill, end edges on the height field) and a ball
    # nose's raster (the corner's edges).
    ("solid_helix_pocket", ["run", "examples/solid/block.toml", "--gcode", "examples/solid/helix_pocket.ngc", "--exact"],
     ["timeseries.csv"], True),
    ("solid_ball_raster", ["run", "examples/solid/ball.toml", "--gcode", "examples/solid/ball_raster.ngc", "--exact"],
     ["timeseries.csv"], True),
    ("lobes_zoa", ["lobes", "examples/table2.toml", "--rpm", "200:1000:10", "--method", "zoa"], ["lobes.csv"], False),
    ("lobes_sdm", ["lobes", "examples/table2.toml", "--rpm", "300:900:50", "--method", "sdm"], ["lobes.csv"], False),
    ("lobes_sdm_xy", ["lobes", "examples/modal_xy.toml", "--rpm", "4000:12000:2000", "--method", "sdm"], ["lobes.csv"],
     False),
    ("lobes_time_domain", ["lobes", "examples/table2.toml", "--rpm", "500:700:100", "--method", "time-domain",
                           "--jobs", "2"], ["lobes.csv"], False),
]


def cpu_path():
    try:
        flags = open("/proc/cpuinfo").read().split("flags", 1)[1].split("\n", 1)[0].split()
    except (OSError, IndexError):
        return "default"
    return "x86-64-v3" if {"avx2", "fma", "bmi2"} <= set(flags) else "default"


def have_rs274():
    return any(os.access(os.path.join(d, "rs274"), os.X_OK) for d in os.environ.get("PATH", "").split(":") + ["/usr/bin"])


def run_cases(build, names=None):
    cli = os.path.join(build, "bin", "dexelmill")
    hashes, skipped = {}, []
    with tempfile.TemporaryDirectory(prefix="dexelmill-golden-") as tmp:
        for name, args, files, needs_rs274 in CASES:
            if names and name not in names:
                continue
            if needs_rs274 and not have_rs274():
                skipped.append(name)
                continue
            out = os.path.join(tmp, name)
            t0 = time.perf_counter()
            r = subprocess.run([cli] + args + ["--no-plot", "--out", out], cwd=ROOT, capture_output=True, text=True)
            if r.returncode not in (0,):
                raise SystemExit(f"golden: case {name} failed (exit {r.returncode}):\n{r.stdout}{r.stderr}")
            for f in files:
                with open(os.path.join(out, f), "rb") as fh:
                    hashes[f"{name}/{f}"] = hashlib.sha256(fh.read()).hexdigest()
            print(f"  {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return hashes, skipped


def main(argv):
    if len(argv) < 2 or argv[1] not in ("record", "compare"):
        print(__doc__)
        return 2
    build = os.path.abspath(argv[2] if len(argv) > 2 else os.path.join(ROOT, "build"))
    path = cpu_path()
    manifest = json.load(open(MANIFEST)) if os.path.exists(MANIFEST) else {}
    if argv[1] == "record":
        hashes, skipped = run_cases(build)
        if skipped:
            raise SystemExit(f"golden: cannot record without rs274 (cases {', '.join(skipped)})")
        manifest[path] = hashes
        os.makedirs(os.path.dirname(MANIFEST), exist_ok=True)
        with open(MANIFEST, "w") as f:
            json.dump(manifest, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"golden: {len(hashes)} outputs of {len(CASES)} cases recorded for the {path} path in {MANIFEST}")
        return 0
    if path not in manifest:
        print(f"golden: no golden set for the {path} path (recorded: {', '.join(manifest) or 'none'}): skipped")
        return 0
    hashes, skipped = run_cases(build)
    want = manifest[path]
    changed = [k for k in sorted(want) if k in hashes and hashes[k] != want[k]]
    missing = [k for k in sorted(want) if k not in hashes and k.split("/")[0] not in skipped]
    extra = [k for k in sorted(hashes) if k not in want]
    for k in changed:
        print(f"CHANGED {k}")
    for k in missing + extra:
        print(f"NOT IN BOTH {k} (record the golden set again: scripts/golden.py record)")
    same = len(hashes) - len(changed) - len([k for k in extra])
    print(f"golden ({path}): {same} of {len(want)} outputs bit-identical"
          + (f"; skipped without rs274: {', '.join(skipped)}" if skipped else ""))
    print(f"{same} passed, {len(changed) + len(missing) + len(extra)} failed")
    return 1 if changed or missing or extra else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
