#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for a bounded time.
#   scripts/fuzz.sh [seconds-per-target (default 60)] [target...]
# With STE_FUZZ_RUNS=N each target runs exactly N inputs from seed STE_FUZZ_SEED (default 1)
# instead of a time budget: the same binary explores the same inputs every time (CI).
# Corpora grow in build-fuzz/corpus/<name>/ (seeded by fuzz/make_corpus.sh); crashes land in
# build-fuzz/crashes/<name>/. Exit status: non-zero if any target found a crash.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(trajectory_csv preprocess manifest report_writers)
build=${STE_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${STE_JOBS:-2}
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (apt-get install -y clang libclang-rt-14-dev)" >&2; exit 69; }
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DSTE_FUZZ=ON -DSTE_BUILD_TESTS=OFF -DSTE_BUILD_APPS=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target $(printf 'fuzz_%s ' "${targets[@]}")
seeds=$build/seeds
rm -rf "$seeds"
"$root/fuzz/make_corpus.sh" "$seeds"
status=0
if [ -n "${STE_FUZZ_RUNS:-}" ]; then
  budget=(-runs="$STE_FUZZ_RUNS" -seed="${STE_FUZZ_SEED:-1}")
else
  budget=(-max_total_time="$secs")
fi
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t crashes=$build/crashes/$t
  mkdir -p "$corpus" "$crashes"
  echo "== fuzz_$t: ${budget[*]}"
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1} UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/fuzz/fuzz_$t" "$corpus" "$seeds/$t" "${budget[@]}" -max_len=65536 -timeout=10 \
      -rss_limit_mb=2048 -artifact_prefix="$crashes/" -print_final_stats=1 2>"$build/fuzz_$t.log" || status=1
  grep -E 'stat::number_of_executed_units|stat::peak_rss_mb|Done [0-9]+ runs' "$build/fuzz_$t.log" || true
  n=$(find "$crashes" -type f | wc -l)
  echo "   crashes/timeouts/ooms saved: $n ($crashes)"
  [ "$n" -eq 0 ] || status=1
done
exit $status
