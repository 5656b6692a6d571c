#!/usr/bin/env bash
# Issue 13, item 8: the Makefile heals a failed first attempt. A configure that fails (here: the
# fuzz option with g++, which CMake refuses) leaves a CMakeCache.txt and no Makefile behind; `make
# configure` must then configure afresh instead of failing with "No rule to make target
# 'Makefile'", and a change of CMAKE_FLAGS must reach the cache. Configures only (no build).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
b="$tmp/build"

if cmake -S "$root" -B "$b" -DCMAKE_CXX_COMPILER=g++ -DDEXELMILL_FUZZ=ON > "$tmp/first.log" 2>&1; then
  echo "FAIL: the deliberately broken configure succeeded"; exit 1
fi
[[ -f "$b/CMakeCache.txt" && ! -f "$b/Makefile" ]] || { echo "FAIL: set-up: expected a cache and no Makefile"; exit 1; }

make -s -C "$root" BUILD="$b" CMAKE_FLAGS="-DCMAKE_BUILD_TYPE=Release -DDEXELMILL_BENCH=OFF" configure > "$tmp/second.log" 2>&1 \
  || { echo "FAIL: make configure did not recover:"; tail -20 "$tmp/second.log"; exit 1; }
[[ -f "$b/Makefile" ]] || { echo "FAIL: no Makefile after make configure"; exit 1; }
grep -q "^DEXELMILL_FUZZ:BOOL=OFF" "$b/CMakeCache.txt" || { echo "FAIL: the failed attempt's option survived"; exit 1; }
grep -q "^CMAKE_BUILD_TYPE:STRING=Release" "$b/CMakeCache.txt" || { echo "FAIL: build type not Release"; exit 1; }

make -s -C "$root" BUILD="$b" CMAKE_FLAGS="-DCMAKE_BUILD_TYPE=Debug -DDEXELMILL_BENCH=OFF" configure > "$tmp/third.log" 2>&1 \
  || { echo "FAIL: reconfigure with new flags failed"; tail -20 "$tmp/third.log"; exit 1; }
grep -q "^CMAKE_BUILD_TYPE:STRING=Debug" "$b/CMakeCache.txt" || { echo "FAIL: a change of CMAKE_FLAGS was ignored"; exit 1; }

# Unchanged flags: no configure at all.
out=$(make -s -C "$root" BUILD="$b" CMAKE_FLAGS="-DCMAKE_BUILD_TYPE=Debug -DDEXELMILL_BENCH=OFF" configure 2>&1)
[[ "$out" != *"configure: cmake"* ]] || { echo "FAIL: configured again with unchanged flags"; exit 1; }
echo "make recovers from a failed configure and follows CMAKE_FLAGS"
