#!/usr/bin/env bash
# Same inputs, options and seed give identical outputs whatever the thread
# count: ste_fit with 1 and with 2 sampler threads. Compared byte for byte
# are steps.csv, drag_polar_table.csv and every draws_<chain>.csv, and
# summary.json, all without their wall-clock lines (timings, command line).
# Args: <ste_fit> <data dir> <work dir>
set -u
fit=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
flight="$data/examples/B744_7c4779_202007220528_climb.csv"
for t in 1 2; do
  "$fit" "$flight" --out "$work/t$t" --chains 3 --warmup 150 --draws 150 --seed 42 --sampler-threads $t -q \
    || { echo "reproducible_test: ste_fit failed with $t threads" >&2; exit 1; }
done
strip_times() { grep -v -E '"(read|preprocess|map|global_start|covariance|sampling|total|warmup)_s"|"command"|Elapsed Time|seconds \(' "$1"; }
status=0
for f in steps.csv drag_polar_table.csv draws_1.csv draws_2.csv draws_3.csv summary.json; do
  if ! diff <(strip_times "$work/t1/$f") <(strip_times "$work/t2/$f") >/dev/null; then
    echo "reproducible_test: $f differs between 1 and 2 threads" >&2
    diff <(strip_times "$work/t1/$f") <(strip_times "$work/t2/$f") | head -5 >&2
    status=1
  fi
done
# The comparison must have compared something: the draws hold 150 rows.
[ "$(grep -vc '^#' "$work/t1/draws_1.csv")" -eq 151 ] || { echo "reproducible_test: unexpected draws file" >&2; status=1; }
[ $status -eq 0 ] && echo "reproducible_test: ok"
exit $status
