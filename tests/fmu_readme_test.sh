#!/bin/bash
# README.md's table of FMU variables is the generated one (dexelmill_fmu_describe markdown).
set -euo pipefail
describe=$1
readme=$2
expected=$("$describe" markdown)
actual=$(/usr/bin/python3 - "$readme" <<'PY'
import sys
s = open(sys.argv[1]).read()
b = s.index("-->\n", s.index("<!-- fmu:begin")) + 4
print(s[b:s.index("<!-- fmu:end -->")], end="")
PY
)
if [ "$expected" != "$actual" ]; then
  diff <(echo "$expected") <(echo "$actual") || true
  echo "README.md's FMU variables are not the generated ones: run scripts/update_readme_tables.sh"
  exit 1
fi
echo "README.md's FMU variables: the generated table"
