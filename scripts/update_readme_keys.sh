#!/bin/bash
# Writes the key table of README.md (between the keys:begin / keys:end markers) from the one key
# table in src/keys.cpp: `dexelmill keys --format markdown`. A test checks that they agree.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/dexelmill}
table=$("$bin" keys --format markdown)
/usr/bin/python3 - "$table" <<'PY'
import sys
table = sys.argv[1] + "\n"
begin = "<!-- keys:begin (generated: dexelmill keys --format markdown) -->\n"
end = "<!-- keys:end -->"
s = open("README.md").read()
b, e = s.index(begin), s.index(end)
open("README.md", "w").write(s[: b + len(begin)] + table + s[e:])
PY
echo "README.md: key table written"
