#!/usr/bin/env bash
# Same inputs, options and seed give identical outputs whatever the thread
# count: ste_fit with 1 and with 2 threads for the chains and inside each
# chain's gradient. Ceres's own threads (--threads) sum the residuals in an
# order that depends on scheduling: there the MAP agrees to the solver's
# tolerance, not bit for bit (checked last). Compared byte for byte
# are steps.csv, drag_polar_table.csv and every draws_<chain>.csv, and
# summary.json, all without their wall-clock lines (timings, command line).
# Args: <ste_fit> <data dir> <work dir>
set -u
fit=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
flight="$data/examples/B744_7c4779_202007220528_climb.csv"
for t in 1 2; do
  "$fit" "$flight" --out "$work/t$t" --chains 3 --warmup 150 --draws 150 --seed 42 --sampler-threads $t \
    --gradient-threads $t -q \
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
# --threads 2 (Ceres): the same MAP point to the solver's tolerance.
"$fit" "$flight" --out "$work/ceres2" --map-only --seed 42 --threads 2 -q ||
  { echo "reproducible_test: ste_fit failed with --threads 2" >&2; exit 1; }
python3 - "$work/t1/summary.json" "$work/ceres2/summary.json" <<'PY' || status=1
import json, sys
a, b = (json.load(open(p))["map"] for p in sys.argv[1:3])
for k in ("cd0", "e", "cost"):
    assert abs(a[k] - b[k]) <= 1e-6 * abs(a[k]), ("--threads 2 moved the MAP", k, a[k], b[k])
PY
[ $status -eq 0 ] && echo "reproducible_test: ok"
exit $status
