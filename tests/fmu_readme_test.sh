#!/bin/bash
# docs/fmu.md's tables of the FMU's variables, result values and flag bits are the generated ones
# (dexelmill_fmu_describe markdown). Usage: fmu_readme_test.sh DESCRIBE DOC
set -euo pipefail
describe=$1
doc=$2
expected=$("$describe" markdown)
actual=$(/usr/bin/python3 - "$doc" <<'PY'
import sys
s = open(sys.argv[1]).read()
b = s.index("-->\n", s.index("<!-- fmu:begin")) + 4
print(s[b:s.index("<!-- fmu:end -->")], end="")
PY
)
if [ "$expected" != "$actual" ]; then
  diff <(echo "$expected") <(echo "$actual") || true
  echo "$doc: the FMU's tables are not the generated ones: run scripts/update_readme_tables.sh"
  exit 1
fi
echo "$doc: the FMU's tables are the generated ones"
