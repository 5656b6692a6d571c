#!/usr/bin/python3
"""CAM-style programmes on the solid block (examples/solid/*.ngc on examples/solid/block.toml): each runs
to its end without a halt, and the energy balance holds: a linear law with equal side and end
coefficients turns every removed cubic metre into k_t joules, so sum(torque * omega * dt) = k_t * V.
Within 1 % where every pass meets material the layers hold exactly (plunges, drilling, flat
passes: 0.4 % and 0.1 % measured); within 7 % where a pass cuts across a sloped floor left by a
ramp, a helix or an arc outside the XY plane: the side edges' material is resolved to the layers
(0.1-0.25 mm here), and the wedge of a layer below a ramp's floor, gone from the layer in plan, is
cut again by the next pass without a side force (5.5 % and 5.2 % measured). The volumes (from the
height field, not affected) are checked against tools/solid_reference.py by `dexelmill validate
paths` (group "solid", 0.5 %).
A ball-nose raster (examples/solid/ball_raster.ngc on examples/solid/ball.toml, 8000 rev/min): its
volume against tools/solid_reference.py's height map of 0.02 mm (0.5 %, the issue's bound; measured
-0.03 %), and the energy balance within 3 %: the corner's chips are the surfaces' exact distance,
above the linear theory the balance follows by O(f / R) (+1.5 % measured; tool_test.cpp's slots).

usage: solid_test.py BUILD_DIR
"""
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
KT, RPM = 7.0e8, 5000.0  # as examples/solid/block.toml and the programmes' S word
CASES = {  # programme: (energy balance bound (see above), scenario, spindle speed in rev/min)
    "plunge_pocket": (0.01, "block", RPM),
    "drill_slot": (0.01, "block", RPM),
    "ramp_pocket": (0.07, "block", RPM),
    "helix_pocket": (0.07, "block", RPM),
    "arcs_xz_yz": (0.07, "block", RPM),
    "ball_raster": (0.03, "ball", 8000.0),
}
# The ball's block as tools/solid_reference.py takes it (examples/solid/ball.toml's keys).
BALL_BLOCK = {"outline": [[0.0, 0.0], [0.02, 0.0], [0.02, 0.012], [0.0, 0.012]], "z": [-0.006, 0.0],
              "radius": 0.002, "corner_radius": 0.002, "units": "mm"}


def main(build):
    cli = os.path.join(build, "bin", "dexelmill")
    failed = []
    with tempfile.TemporaryDirectory(prefix="solid_test_") as tmp:
        for name, (energy_bound, scenario, rpm) in CASES.items():
            out = os.path.join(tmp, name)
            run = subprocess.run([cli, "run", os.path.join(ROOT, "examples", "solid", scenario + ".toml"), "--gcode",
                                  os.path.join(ROOT, "examples", "solid", name + ".ngc"), "--out", out, "--no-plot"],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                failed.append(f"{name}: dexelmill run exit {run.returncode}\n{run.stdout}{run.stderr}")
                continue
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            removed = s["workpiece_volume_initial_m3"] - s["workpiece_volume_final_m3"]
            energy = 0.0
            omega = rpm * 2.0 * math.pi / 60.0
            with open(os.path.join(out, "timeseries.csv")) as f:
                header = f.readline().strip().split(",")
                col, tcol = header.index("torque_nm"), header.index("t_s")
                t_prev = 0.0
                for line in f:
                    v = line.split(",")
                    t = float(v[tcol])
                    energy += float(v[col]) * omega * (t - t_prev)  # the cycle's torque over the cycle
                    t_prev = t
            balance = energy / (KT * removed)
            print(f"{name}: removed {removed * 1e9:.3f} mm^3, energy / (k_t V) = {balance:.4f}")
            if abs(balance - 1.0) > energy_bound:
                failed.append(f"{name}: energy balance {balance:.4f} (within {energy_bound} of 1 expected)")
            if scenario == "ball":
                block = os.path.join(tmp, "ball_block.json")
                with open(block, "w") as f:
                    json.dump(BALL_BLOCK, f)
                ref = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "tools", "solid_reference.py"), block,
                                      os.path.join(ROOT, "examples", "solid", name + ".ngc")],
                                     capture_output=True, text=True)
                if ref.returncode != 0:
                    failed.append(f"{name}: solid_reference.py exit {ref.returncode}: {ref.stderr}")
                    continue
                expected = json.loads(ref.stdout)["volume_removed_m3"]
                error = removed / expected - 1.0
                print(f"{name}: removed volume against the height-map reference {expected * 1e9:.3f} mm^3: "
                      f"{100.0 * error:+.3f} %")
                if abs(error) > 0.005:
                    failed.append(f"{name}: removed volume {100.0 * error:+.3f} % from the reference (0.5 %)")
    for f in failed:
        print("FAIL " + f)
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: solid_test.py BUILD_DIR")
    sys.exit(main(sys.argv[1]))
