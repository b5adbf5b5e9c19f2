#!/usr/bin/env bash
# -q/--quiet on every tool: a successful run prints nothing at all (no progress,
# no summary); an error still goes to stderr.
#   quiet_test.sh <bin-dir> <data-dir> <scratch-dir>
set -uo pipefail
bin=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
ex="$data/examples/B744_7c4779_202007220528_climb.csv"
silent() {  # silent <label> <command...>: exit 0 and no output
  local label=$1
  shift
  "$@" >"$dir/$label.out" 2>"$dir/$label.err" || fail "$label: exit $?: $(cat "$dir/$label.err")"
  [ ! -s "$dir/$label.out" ] || fail "$label: stdout not empty: $(cat "$dir/$label.out")"
  [ ! -s "$dir/$label.err" ] || fail "$label: stderr not empty: $(cat "$dir/$label.err")"
}
silent fit "$bin/ste_fit" -q "$ex" --chains 2 --warmup 100 --draws 100 --out "$dir/fit"
[ -s "$dir/fit/summary.json" ] || fail "ste_fit -q wrote no summary.json"
silent fit_long "$bin/ste_fit" --quiet "$ex" --map-only
# B738 with its default e (outside ste_fit's prior) would print a note without -q.
silent sim "$bin/ste_sim" -q --type B738 --flights 1 --seed 1 --out "$dir/sim"
[ -s "$dir/sim/truth.json" ] || fail "ste_sim -q wrote no truth.json"
silent gap "$bin/ste_gap" -q --effects bank --out "$dir/gap" "$ex"
silent logdensity "$bin/ste_logdensity" -q --export "$dir/ld" "$ex"
# Errors are not silenced.
"$bin/ste_fit" -q "$dir/missing.csv" --map-only >/dev/null 2>"$dir/err"
[ $? -eq 66 ] || fail "missing input under -q: exit code"
grep -q "missing.csv" "$dir/err" || fail "missing input under -q: no message"
echo "ok"
