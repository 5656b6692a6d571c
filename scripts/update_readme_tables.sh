#!/bin/bash
# Writes README.md's generated tables: the scenario keys (dexelmill keys --format markdown) and the
# FMU's variables (dexelmill_fmu_describe markdown), between their markers. Tests compare them.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
keys=$("$build/bin/dexelmill" keys --format markdown)
fmu=$("$build/bin/dexelmill_fmu_describe" markdown)
/usr/bin/python3 - "$keys" "$fmu" <<'PY'
import sys
s = open("README.md").read()
for name, table in (("keys", sys.argv[1]), ("fmu", sys.argv[2])):
    begin = s.index(f"<!-- {name}:begin")
    begin = s.index("-->\n", begin) + 4
    end = s.index(f"<!-- {name}:end -->")
    s = s[:begin] + table + "\n" + s[end:]
open("README.md", "w").write(s)
PY
echo "README.md: key table and FMU variables written"
