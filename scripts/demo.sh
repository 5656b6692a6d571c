#!/usr/bin/env bash
# The built-in default job of `make demo`: the paper's Table 1 cut and the static validation,
# with plots. Usage: demo.sh DEXELMILL_BINARY OUT_DIR
set -euo pipefail
bin=${1:-build/bin/dexelmill}
out=${2:-out/demo}
mkdir -p "$out"
echo "== Table 1, N = 4 (Fig. 11): constant slot force after full immersion"
"$bin" run examples/table1_n4.toml --out "$out/table1_n4"
echo
echo "== Static validation against the paper's section 3.1 (Eq. 14, Fig. 7-11)"
"$bin" validate static --out "$out/validate-static"
echo
echo "Plots: $out/table1_n4/forces.png, $out/validate-static/fig{7,8,9,10,11}.png"
echo "Report: $out/validate-static/report.md"
