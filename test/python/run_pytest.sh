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
STE_BIN_DIR=$bin PYTHONDONTWRITEBYTECODE=1 exec "$py" -m pytest -q -p no:cacheprovider "$(basename "$file")"
