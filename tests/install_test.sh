#!/usr/bin/env bash
# `cmake --install` into a fresh prefix, then the installed program away from the checkout: no path
# of the checkout or the build tree is compiled into it, and what reads data (validate's cases and
# plots, run's plots, validate paths' programmes and Shapely reference) finds it under
# <prefix>/share/dexelmill. Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
prefix=$(mktemp -d)
work=$(mktemp -d)
trap 'rm -rf "$prefix" "$work"' EXIT
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
exe=$prefix/bin/dexelmill
for p in "$src" "$build"; do
  if grep -q -a -F "$p" "$exe"; then
    echo "FAIL: the installed program holds the path $p"
    exit 1
  fi
done
test -f "$prefix/share/dexelmill/tools/plot_run.py"
test -f "$prefix/share/dexelmill/adapters/linuxcnc/hil.toml"
cd "$work"  # away from the checkout
"$exe" run "$prefix/share/dexelmill/examples/table2.toml" --out "$work/run" > "$work/run.log"
test -s "$work/run/forces.png" || { echo "FAIL: run drew no forces.png (tools/ not found)"; cat "$work/run.log"; exit 1; }
"$exe" validate static --out "$work/static" > "$work/static.log"
ls "$work/static"/*.png > /dev/null || { echo "FAIL: validate static drew nothing"; cat "$work/static.log"; exit 1; }
if [ -f "$prefix/share/dexelmill/python/dexelmill/study.py" ]; then
  "$exe" study "$prefix/share/dexelmill/examples/table2.toml" --vary cutting.depth=0.01,0.03 \
    --set simulation.duration=0.6 --workers 1 --out "$work/study" --no-plot > "$work/study.log" 2>&1 \
    || { echo "FAIL: study from the install"; cat "$work/study.log"; exit 1; }
fi
echo "installed into $prefix: runs outside the checkout, no path of it compiled in"
echo "1 passed, 0 failed"
