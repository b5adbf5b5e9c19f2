#!/usr/bin/env bash
# Builds the benchmarks (build-bench/) and runs them on one core (taskset -c 0).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
STE_BUILD_DIR="$root/build-bench" "$root/scripts/build.sh" -DSTE_BUILD_BENCHMARKS=ON -DSTE_BUILD_TESTS=OFF
pin=(); command -v taskset >/dev/null && pin=(taskset -c 0)
"${pin[@]}" "$root/build-bench/bench/map_bench" --benchmark_min_time=0.5 "$@"
