#!/usr/bin/env bash
# Fresh machine to test results: installs what is missing, builds, runs ctest.
# Extra arguments go to ctest (e.g. -L unit, -LE slow).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
build=${STE_BUILD_DIR:-$root/build}
# The draws are read back by cmdstanpy and ArviZ where a virtual environment
# with them can be made (otherwise those two tests report themselves skipped).
if [ -z "${STE_PYTHON:-}" ]; then
  STE_PYTHON=$("$root/scripts/python_readers.sh" "$build/python-readers")
  [ -n "$STE_PYTHON" ] && export STE_PYTHON || echo "test.sh: no cmdstanpy/ArviZ environment; their reader tests will skip"
fi
# The Python package, built against the engine just staged (its tests skip where no environment can be
# made; a package that does not build fails here).
if [ -z "${STE_PACKAGE_PYTHON:-}" ]; then
  STE_PACKAGE_PYTHON=$("$root/scripts/python_package.sh" "$build/python-package" "$build")
  [ -n "$STE_PACKAGE_PYTHON" ] && export STE_PACKAGE_PYTHON || echo "test.sh: no Python package environment; its tests will skip"
fi
ctest --test-dir "$build" --output-on-failure -j "${STE_JOBS:-$(nproc)}" "$@"
