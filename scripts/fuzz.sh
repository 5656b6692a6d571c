#!/usr/bin/env bash
# Runs every libFuzzer target of BUILD (configured with -DDEXELMILL_FUZZ=ON) for SECONDS each on a
# copy of its seed corpus in fuzz/corpus/<target>; fails on the first finding, leaving the input
# that caused it in out/fuzz/<target>/ (turn it into a regression test).
set -euo pipefail
build=${1:-build-fuzz}
seconds=${2:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
status=0
shopt -s nullglob
targets=("$build"/bin/fuzz_*)
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz targets in $build/bin (configure with -DDEXELMILL_FUZZ=ON)"; exit 1
fi
for exe in "${targets[@]}"; do
  name=$(basename "$exe")
  target=${name#fuzz_}
  work="$root/out/fuzz/$target"
  rm -rf "$work"
  mkdir -p "$work/corpus"
  cp -r "$root/fuzz/corpus/$target/." "$work/corpus/"
  echo "fuzz: $target for ${seconds} s"
  if ! "$exe" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=4096 \
      -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" > "$work/log.txt" 2>&1; then
    echo "fuzz: $target FAILED; the input is in $work/, the log in $work/log.txt:"
    tail -40 "$work/log.txt"
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/log.txt" | sed "s/^/fuzz: $target /"
  fi
done
if [[ $status -eq 0 ]]; then
  echo "fuzz: all targets ran ${seconds} s without a finding"
fi
exit $status
