#!/bin/bash
# Packs the FMUs: build/fmu/dexelmill-fmi2.fmu and dexelmill-fmi3.fmu, each with
#   modelDescription.xml   from the key table (dexelmill_fmu_describe)
#   binaries/linux64 (FMI 2) or binaries/x86_64-linux (FMI 3)/dexelmill.so
#   sources/               every file a C++20 compiler needs to rebuild the binary (sources/build.sh):
#                          dexelmill's sources and headers, and the headers of fmt, toml++ and Eigen it
#                          includes (found by the compiler's dependency list), with their licences
#   resources/             default.toml (the key table's defaults) and the example scenarios
#   documentation/         index.html: the variables, their units, start values and ranges
# Usage: scripts/fmu.sh BUILD_DIR SOURCE... (run from the repository; CMake's `fmu` target calls it).
set -euo pipefail
build=$(cd "$1" && pwd)
shift
sources=("$@")
cxx=${CXX:-c++}
flags="-std=c++20 -DFMT_HEADER_ONLY"
out=$build/fmu
mkdir -p "$out"

# The headers the sources include, from the compiler's dependency output.
deps=$(for f in "${sources[@]}" adapters/fmu/fmi2.cpp adapters/fmu/fmi3.cpp; do
  $cxx $flags -Iinclude -Iadapters/fmu -I/usr/include/eigen3 -M -MT x "$f"
done | tr ' \\' '\n\n' | grep -v '^x:$' | grep -v '^$' | sort -u)

for v in 2 3; do
  platform=$([ $v = 2 ] && echo linux64 || echo x86_64-linux)
  dir=$out/dexelmill-fmi$v
  rm -rf "$dir" "$out/dexelmill-fmi$v.fmu"
  mkdir -p "$dir/binaries/$platform" "$dir/sources/third_party/LICENSES" "$dir/resources" "$dir/documentation"
  cp "$build/fmu/binaries-fmi$v/dexelmill.so" "$dir/binaries/$platform/"
  src=$dir/sources
  files=("${sources[@]}" adapters/fmu/fmi$v.cpp)
  for f in "${files[@]}" adapters/fmu/exports.map; do install -D -m 644 "$f" "$src/$f"; done
  for d in $deps; do
    case $d in
      /usr/include/eigen3/*) install -D -m 644 "$d" "$src/third_party/${d#/usr/include/eigen3/}" ;;
      /usr/include/toml++/*|/usr/include/fmt/*) install -D -m 644 "$d" "$src/third_party/${d#/usr/include/}" ;;
      /*) ;;  # the C++ standard library and libc: the compiler's own
      *.cpp) ;;  # the sources were copied above
      adapters/fmu/fmi[23].h) [ "$d" = "adapters/fmu/fmi$v.h" ] && install -D -m 644 "$d" "$src/$d" ;;
      *) install -D -m 644 "$d" "$src/$d" ;;
    esac
  done
  for p in libfmt-dev:fmt libtomlplusplus-dev:toml++ libeigen3-dev:Eigen; do
    cp "/usr/share/doc/${p%%:*}/copyright" "$src/third_party/LICENSES/${p#*:}.txt"
  done
  cat > "$src/build.sh" <<SH
#!/bin/sh
# Rebuilds the FMU's binary from these sources with a C++20 compiler (g++ 12 or later) and nothing
# else: sh build.sh [OUTPUT] (default ../binaries/$platform/dexelmill.so).
set -e
cd "\$(dirname "\$0")"
\${CXX:-c++} -std=c++20 -O3 -DNDEBUG -fPIC -shared -fvisibility=hidden -fvisibility-inlines-hidden -fno-math-errno \\
  -DFMT_HEADER_ONLY -Iinclude -Iadapters/fmu -Ithird_party \\
  ${files[*]} \\
  -o "\${1:-../binaries/$platform/dexelmill.so}" -static-libstdc++ -static-libgcc -Wl,--no-undefined \\
  -Wl,--version-script=adapters/fmu/exports.map
SH
  if [ $v = 3 ]; then  # FMI 3's description of how to build the sources
    {
      echo '<?xml version="1.0" encoding="UTF-8"?>'
      echo '<fmiBuildDescription fmiVersion="3.0">'
      echo '  <BuildConfiguration modelIdentifier="dexelmill" description="C++20 (g++ 12 or later); see build.sh">'
      echo '    <SourceFileSet language="C++20" compilerOptions="-O3 -fvisibility=hidden -fno-math-errno">'
      for f in "${files[@]}"; do echo "      <SourceFile name=\"$f\"/>"; done
      echo '      <PreprocessorDefinition name="FMT_HEADER_ONLY"/>'
      echo '      <PreprocessorDefinition name="NDEBUG"/>'
      for i in include adapters/fmu third_party; do echo "      <IncludeDirectory name=\"$i\"/>"; done
      echo '    </SourceFileSet>'
      echo '  </BuildConfiguration>'
      echo '</fmiBuildDescription>'
    } > "$src/buildDescription.xml"
    "$build/bin/dexelmill_fmu_describe" 3 > "$dir/modelDescription.xml"
  else
    "$build/bin/dexelmill_fmu_describe" 2 "${files[@]}" > "$dir/modelDescription.xml"
  fi
  cat > "$dir/resources/default.toml" <<'TOML'
# The FMU's default scenario (used when the parameter scenario_file is empty): every key at the key
# table's default (`dexelmill keys`), i.e. the paper's Table 1 tool on a rigid structure. The FMU's
# parameters that differ from their start values override these keys; the inputs drive the tool.
TOML
  cp examples/*.toml "$dir/resources/"
  /usr/bin/python3 scripts/fmu_documentation.py "$dir/modelDescription.xml" "$dir/documentation/index.html"
  (cd "$dir" && /usr/bin/python3 -m zipfile -c "../dexelmill-fmi$v.fmu" modelDescription.xml binaries sources resources documentation)
  echo "fmu: $out/dexelmill-fmi$v.fmu ($(du -k "$out/dexelmill-fmi$v.fmu" | cut -f1) kB)"
done
