#!/usr/bin/env bash
# `pip install --no-build-isolation .` into a fresh virtual environment that sees Debian's packages
# (numpy; Python's package index is not reachable), then `import dexelmill` and a short run.
set -euo pipefail
src=${1:?source directory}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
/usr/bin/python3 -m venv --system-site-packages "$dir/venv"
(cd "$src" && "$dir/venv/bin/pip" install --no-build-isolation --no-index . >"$dir/pip.log" 2>&1) || { tail -30 "$dir/pip.log"; exit 1; }
cd "$dir"
"$dir/venv/bin/python" - "$src" <<'PY'
import os, sys
import dexelmill
assert dexelmill.__file__.startswith(os.path.dirname(sys.executable).rsplit("/bin", 1)[0]), dexelmill.__file__
sc = dexelmill.Scenario.load(os.path.join(sys.argv[1], "examples", "table2.toml"), ["simulation.duration=0.6"])
r = dexelmill.run(sc)
# Table 2 at 10 mm after full immersion: Fx is -300 N (the paper's Fig. 13), within 1 %.
assert abs(r["fx"][-1] + 300.0) < 3.0, r["fx"][-1]
print("pip install --no-build-isolation: ok,", dexelmill.__file__)
PY
