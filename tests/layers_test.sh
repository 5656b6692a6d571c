#!/bin/bash
# The libraries' direction (issue 22 item 4), checked on the built archives and the sources:
#  - the real-time core (libdexelmill.a) needs nothing but Eigen and the C++ library: no undefined
#    reference to fmt (used header-only), toml++ or nlohmann::json, nor to the configuration or
#    the offline analysis;
#  - the stability solvers (libdexelmill_stability.a) need the core only: nothing of config,
#    toml++ or json; the C interface (libdexelmill_c.a: the HAL component) needs the core, config
#    and the stability solvers: no analysis symbol beyond those libdexelmill_stability.a defines;
#  - the core's sources include no header of config/, analysis/ or validation/ and none of fmt,
#    config's none of analysis/ or validation/, the analysis' none of validation/ (the validations
#    build on the analysis, not the other way round).
# usage: layers_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1
build=$2
fail=0
bad=$(nm -C -u "$build/libdexelmill.a" | grep -E 'fmt::|toml::|nlohmann::|dexelmill::config::|dexelmill::analysis::' | sort -u || true)
if [ -n "$bad" ]; then
  echo "libdexelmill.a (the core) refers to symbols outside it:"
  echo "$bad"
  fail=1
fi
bad=$(nm -C -u "$build/libdexelmill_config.a" | grep -E 'dexelmill::analysis::' | sort -u || true)
if [ -n "$bad" ]; then
  echo "libdexelmill_config.a refers to the analysis:"
  echo "$bad"
  fail=1
fi
bad=$(nm -C -u "$build/libdexelmill_stability.a" | grep -E 'toml::|nlohmann::|dexelmill::config::|dexelmill::Scenario' | sort -u || true)
if [ -n "$bad" ]; then
  echo "libdexelmill_stability.a refers to the configuration:"
  echo "$bad"
  fail=1
fi
stability_defined=$(nm -C --defined-only "$build/libdexelmill_stability.a" | grep -o 'dexelmill::analysis::[^(]*' | sort -u)
c_needs=$(nm -C -u "$build/libdexelmill_c.a" | grep -o 'dexelmill::analysis::[^(]*' | sort -u)
bad=$(comm -23 <(echo "$c_needs") <(echo "$stability_defined") | grep . || true)
if [ -n "$bad" ]; then
  echo "libdexelmill_c.a (the HAL component's library) needs analysis beyond the stability solvers:"
  echo "$bad"
  fail=1
fi
core_sources=$(cd "$src" && ls src/*.cpp src/*.hpp include/dexelmill/*.hpp | grep -v '^src/c_api.cpp$')
bad=$(cd "$src" && grep -ln '#include "dexelmill/\(config\|analysis\|validation\)/' $core_sources || true)
if [ -n "$bad" ]; then
  echo "core sources that include config/ or analysis/ headers:"
  echo "$bad"
  fail=1
fi
bad=$(cd "$src" && grep -ln '#include <fmt/' $core_sources || true)
if [ -n "$bad" ]; then
  echo "core sources that include fmt:"
  echo "$bad"
  fail=1
fi
bad=$(cd "$src" && grep -ln '#include "dexelmill/validation/' src/analysis/*.cpp src/analysis/*.hpp include/dexelmill/analysis/*.hpp || true)
if [ -n "$bad" ]; then
  echo "analysis sources that include validation/ headers:"
  echo "$bad"
  fail=1
fi
bad=$(cd "$src" && grep -ln '#include "dexelmill/\(analysis\|validation\)/' src/config/*.cpp include/dexelmill/config/*.hpp || true)
if [ -n "$bad" ]; then
  echo "config sources that include analysis/ headers:"
  echo "$bad"
  fail=1
fi
[ $fail -eq 0 ] && echo "layers: the core needs only Eigen; config and the stability solvers only the core; the C interface no analysis beyond the stability solvers"
exit $fail
