#!/usr/bin/env bash
# Fresh machine to test results: installs what is missing, builds, runs ctest.
# Extra arguments go to ctest (e.g. -L unit, -LE slow).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
build=${STE_BUILD_DIR:-$root/build}
ctest --test-dir "$build" --output-on-failure -j "${STE_JOBS:-$(nproc)}" "$@"
