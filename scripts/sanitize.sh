#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the library, apps and every test
# (build-asan/, RelWithDebInfo, -DSTE_SANITIZE=ON), then `ctest -LE slow` there (without the held-out tests).
#   scripts/sanitize.sh [extra ctest arguments]
# Any sanitizer report fails the run: ASan halts on the first error, UBSan is built with
# -fno-sanitize-recover, and LeakSanitizer is on wherever it works (not under ptrace).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${STE_ASAN_BUILD_DIR:-$root/build-asan}
jobs=${STE_JOBS:-2}
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTE_SANITIZE=ON \
  -DSTE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$jobs"

# LeakSanitizer cannot run under ptrace (some CI sandboxes); probe it with a sanitized binary.
leaks=1
probe=$build/apps/ste_fit
if ! ASAN_OPTIONS=detect_leaks=1 "$probe" --help >/dev/null 2>"$build/lsan_probe.log" ||
   grep -q "LeakSanitizer has encountered a fatal error" "$build/lsan_probe.log"; then
  leaks=0
  echo "sanitize.sh: LeakSanitizer unavailable here (see $build/lsan_probe.log); leak checking off" >&2
fi
export ASAN_OPTIONS="detect_leaks=$leaks:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
# The held-out tests run 6-9 diagnoses each (over 14 min each under ASan on 2 vCPUs); the same set
# fits and scores run here in the Diagnose tests.
# The Python package's tests load the package's own (unsanitized) build of the engine: not run here.
ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE '^(slow|python)$' -E 'Holdout\.' "$@"
