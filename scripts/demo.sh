#!/usr/bin/env bash
# The built-in default job of `make demo`: the paper's Table 2 chatter case and the stability lobe
# diagram with simulated points, the static, transient and end-mill validations, a pocket
# programme and the path validations (when LinuxCNC's rs274 is installed), all with plots.
# Usage: demo.sh DEXELMILL_BINARY OUT_DIR
set -euo pipefail
bin=${1:-build/bin/dexelmill}
out=${2:-out/demo}
mkdir -p "$out"
echo "== Table 2 at a = 30 mm, 600 rpm: regenerative chatter (Fig. 14)"
"$bin" run examples/table2.toml --set cutting.depth=0.03 --out "$out/table2_chatter"
echo
echo "== Stability lobes of Table 2: zoa, sdm, the dexel model in the time domain, and simulated points (Fig. 15/16)"
"$bin" validate lobes --out "$out/validate-lobes"
echo
echo "== Transient cuts, a = 10 mm and 30 mm (Fig. 13/14)"
"$bin" validate transient --out "$out/validate-transient"
echo
echo "== Static forces against the paper's section 3.1 (Eq. 14, Fig. 7-11)"
"$bin" validate static --out "$out/validate-static"
echo
echo "== Real end mills: helix and slices, runout, Kienzle's law, 2.5D depth, lobes with a helix"
"$bin" validate tool --out "$out/validate-tool"
echo
if [ -x /usr/bin/rs274 ]; then
  echo
  echo "== A 60 x 40 mm pocket read by LinuxCNC's interpreter, on the general workpiece"
  "$bin" run adapters/linuxcnc/hil.toml --gcode adapters/linuxcnc/gcode/pocket.ngc --out "$out/pocket"
  echo
  echo "== Any direction, arcs, programmes against exact and independent references"
  "$bin" validate paths --out "$out/validate-paths"
  echo "Pocket:        $out/pocket/workpiece.png   Paths: $out/validate-paths/report.md"
  echo
  echo "== The chatter control's offline twin: Table 2's slots, the 30 mm pass moved to a stable speed"
  "$bin" run adapters/linuxcnc/hil.toml --gcode adapters/linuxcnc/gcode/table2_slot.ngc --control --out "$out/control"
  echo "Control:       $out/control/control.png"
  echo
  echo "== A finishing pass at 5 % immersion: the stable speed from the lobes of the engagement cut"
  "$bin" run examples/finishing_pass.toml --control --out "$out/finishing_pass"
  echo "Finishing:     $out/finishing_pass/control.png"
fi
echo "Lobe diagram:  $out/validate-lobes/fig15.png   (report: $out/validate-lobes/report.md)"
echo "Low immersion: $out/validate-lobes/low_immersion_{up,down}.png"
echo "Chatter run:   $out/table2_chatter/forces.png"
echo "Transients:    $out/validate-transient/fig13_14.png"
echo "Static:        $out/validate-static/fig{7,8,9,10,11}.png"
echo "End mill:      $out/validate-tool/helix.png, tool.png   (report: $out/validate-tool/report.md)"
