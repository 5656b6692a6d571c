#!/bin/bash
# Writes the generated tables between their markers: docs/keys.md's scenario keys (dexelmill keys
# --format markdown) and docs/fmu.md's FMU variables, result values and flag bits
# (dexelmill_fmu_describe markdown), docs/outputs.md's output fields (dexelmill outputs --format
# markdown). Tests compare them.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
keys=$("$build/bin/dexelmill" keys --format markdown)
fmu=$("$build/bin/dexelmill_fmu_describe" markdown)
outputs=$("$build/bin/dexelmill" outputs --format markdown)
/usr/bin/python3 - "$keys" "$fmu" "$outputs" <<'PY'
import sys
for path, name, table in (("docs/keys.md", "keys", sys.argv[1]), ("docs/fmu.md", "fmu", sys.argv[2]),
                          ("docs/outputs.md", "outputs", sys.argv[3])):
    s = open(path).read()
    begin = s.index(f"<!-- {name}:begin")
    begin = s.index("-->\n", begin) + 4
    end = s.index(f"<!-- {name}:end -->")
    s = s[:begin] + table + "\n" + s[end:]
    open(path, "w").write(s)
PY
echo "docs/keys.md: key table; docs/fmu.md: FMU variables, result and flags; docs/outputs.md: output fields written"
