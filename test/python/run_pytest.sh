#!/usr/bin/env bash
# One file of the Python package's tests (python/tests/), run by the python of
# the environment scripts/python_package.sh made ($STE_PACKAGE_PYTHON, which
# scripts/test.sh exports). Exit 77 (skipped) without it.
#   run_pytest.sh <python/tests/test_x.py> <dir of the tools>
set -uo pipefail
file=$1
bin=$2
py=${STE_PACKAGE_PYTHON:-}
if [ -z "$py" ]; then
  echo "skipped: STE_PACKAGE_PYTHON is not set (scripts/test.sh sets it from scripts/python_package.sh)"
  exit 77
fi
cd "$(dirname "$file")" || exit 1
# the installed package is tested, never python/ste from the source tree (which has no compiled module)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
STE_BIN_DIR=$bin PYTHONDONTWRITEBYTECODE=1 "$py" -m pytest -q -rs -p no:cacheprovider "$(basename "$file")" | tee "$log"
status=${PIPESTATUS[0]}
# a file whose tests all skipped (an optional library missing) is a skipped test, not a passed one
if { [ "$status" -eq 0 ] || [ "$status" -eq 5 ]; } && ! grep -qE '[0-9]+ passed' "$log" && grep -qE '[0-9]+ skipped' "$log"; then exit 77; fi
exit "$status"
