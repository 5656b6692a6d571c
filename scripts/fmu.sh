#!/bin/bash
# Packs the FMUs: build/fmu/dexelmill-fmi2.fmu and dexelmill-fmi3.fmu, each with
#   modelDescription.xml   from the key table (dexelmill_fmu_describe)
#   binaries/linux64 (FMI 2) or binaries/x86_64-linux (FMI 3)/dexelmill.so
#   sources/               every file a C++20 compiler needs to rebuild the binary, laid out so that
#                          the importers' generic build works: every .cpp in sources/ compiled with
#                          `-I sources` and nothing else (FMPy adds only sources/ to the include path).
#                          dexelmill's headers under sources/dexelmill/, Eigen's and toml++'s under
#                          sources/ as they are installed, fmt under sources/third_party/fmt/ behind
#                          a header per fmt header the sources include that makes fmt header-only;
#                          the licences in sources/third_party/LICENSES/; sources/build.sh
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
      /usr/include/eigen3/*) install -D -m 644 "$d" "$src/${d#/usr/include/eigen3/}" ;;
      /usr/include/toml++/*) install -D -m 644 "$d" "$src/${d#/usr/include/}" ;;
      /usr/include/fmt/*) install -D -m 644 "$d" "$src/third_party/${d#/usr/include/}" ;;
      /*) ;;  # the C++ standard library and libc: the compiler's own
      *.cpp) ;;  # the sources were copied above
      include/dexelmill/*) install -D -m 644 "$d" "$src/${d#include/}" ;;
      adapters/fmu/fmi[23].h) [ "$d" = "adapters/fmu/fmi$v.h" ] && install -D -m 644 "$d" "$src/$d" ;;
      *) install -D -m 644 "$d" "$src/$d" ;;
    esac
  done
  # fmt header-only without a definition on the command line: sources/fmt/X.h for each fmt header
  # the sources include defines FMT_HEADER_ONLY and includes the real one.
  for h in $(cat "${files[@]}" | sed -n 's|^#include <fmt/\(.*\)>.*|\1|p' | sort -u); do
    mkdir -p "$src/fmt"
    printf '%s\n' "// Written by dexelmill's scripts/fmu.sh: fmt as a header-only library, so that the sources" \
      "// build with \`-I sources\` alone. The header itself is third_party/fmt/$h." "#pragma once" \
      "#ifndef FMT_HEADER_ONLY" "#define FMT_HEADER_ONLY" "#endif" "#include \"../third_party/fmt/$h\"" > "$src/fmt/$h"
  done
  for p in libfmt-dev:fmt libtomlplusplus-dev:toml++ libeigen3-dev:Eigen; do
    cp "/usr/share/doc/${p%%:*}/copyright" "$src/third_party/LICENSES/${p#*:}.txt"
  done
  cat > "$src/build.sh" <<SH
#!/bin/sh
# Rebuilds the FMU's binary from these sources with a C++20 compiler (g++ 12 or later) and nothing
# else: sh build.sh [OUTPUT] (default ../binaries/$platform/dexelmill.so). The only include path is
# this directory; an importer's generic build (every .cpp here, -I sources) works the same.
set -e
cd "\$(dirname "\$0")"
\${CXX:-c++} -std=c++20 -O3 -DNDEBUG -fPIC -shared -fvisibility=hidden -fvisibility-inlines-hidden -fno-math-errno \\
  -I. \\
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
      echo '      <PreprocessorDefinition name="NDEBUG" value="1"/>'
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
