#!/usr/bin/env bash
# Configures and builds the project (Release) into build/ (or $STE_BUILD_DIR).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${STE_BUILD_DIR:-$root/build}
jobs=${STE_JOBS:-$(nproc)}
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j "$jobs"
# The CMake package staged beside the build (headers, archives, config), which
# the Python package (pip install ./python) and other projects build against.
cmake --install "$build" --prefix "$build/prefix" >/dev/null
