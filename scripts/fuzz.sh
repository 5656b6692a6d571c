#!/usr/bin/env bash
# Runs every libFuzzer target of BUILD (configured with -DDEXELMILL_FUZZ=ON) for SECONDS each on a
# copy of its seed corpus in fuzz/corpus/<target>, as many at a time as there are cores (each
# target is one process on one core); fails on any finding, leaving the input that caused it in
# out/fuzz/<target>/ (turn it into a regression test).
set -euo pipefail
build=${1:-build-fuzz}
seconds=${2:-60}
jobs=${FUZZ_JOBS:-$(nproc)}
root=$(cd "$(dirname "$0")/.." && pwd)
shopt -s nullglob
targets=("$build"/bin/fuzz_*)
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz targets in $build/bin (configure with -DDEXELMILL_FUZZ=ON)"; exit 1
fi
# One target; the fuzzer's exit status goes to out/fuzz/<target>/rc.
run_target() {
  local exe=$1 target work
  target=$(basename "$exe")
  target=${target#fuzz_}
  work="$root/out/fuzz/$target"
  rm -rf "$work"
  mkdir -p "$work/corpus"
  cp -r "$root/fuzz/corpus/$target/." "$work/corpus/"
  "$exe" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" > "$work/log.txt" 2>&1 && echo 0 > "$work/rc" ||
    echo $? > "$work/rc"
}
echo "fuzz: ${#targets[@]} targets for ${seconds} s each, ${jobs} at a time"
names=()
status=0
for exe in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
  name=$(basename "$exe"); name=${name#fuzz_}
  echo "fuzz: $name"
  run_target "$exe" &
  names+=("$name")
done
wait
for name in "${names[@]}"; do
  work="$root/out/fuzz/$name"
  if [[ "$(cat "$work/rc" 2>/dev/null)" == 0 ]]; then
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/log.txt" | sed "s/^/fuzz: $name /"  || true
  else
    echo "fuzz: $name FAILED; the input is in $work/, the log in $work/log.txt:"
    tail -40 "$work/log.txt"
    status=1
  fi
done
if [[ $status -eq 0 ]]; then
  echo "fuzz: all targets ran ${seconds} s without a finding"
fi
exit $status
