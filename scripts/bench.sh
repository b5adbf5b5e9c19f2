#!/usr/bin/env bash
# Builds the benchmarks (build-bench/) and runs them on one core (taskset -c 0).
#   scripts/bench.sh [--results-page] [google-benchmark options...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# --results-page (first argument): the same run, its output written to docs/results/bench.md with
# the command, commit, date and machine (scripts/write_results_page.py).
if [ "${1:-}" = "--results-page" ]; then
  shift
  exec python3 "$root/scripts/write_results_page.py" --title "Micro-benchmarks (bench/map_bench)" bench -- "$0" "$@"
fi
"$root/scripts/install_deps.sh"
STE_BUILD_DIR="$root/build-bench" "$root/scripts/build.sh" -DSTE_BUILD_BENCHMARKS=ON -DSTE_BUILD_TESTS=OFF
pin=(); command -v taskset >/dev/null && pin=(taskset -c 0)
"${pin[@]}" "$root/build-bench/bench/map_bench" --benchmark_min_time=0.5 "$@"
