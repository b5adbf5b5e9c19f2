#!/usr/bin/env bash
# Progress when stderr is a file: periodic lines of the MAP and the sampling
# stage with the elapsed time and an ETA; nothing with -q.
#   progress_test.sh <ste_fit> <data-dir> <scratch-dir>
set -uo pipefail
fit=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; cat "$dir/err" 2>/dev/null; exit 1; }
ex="$data/examples/B744_7c4779_202007220528_climb.csv"
run=(--chains 2 --warmup 300 --draws 300)
# No time floor between lines (STE_PROGRESS_SECONDS=0): every 10 % of the stage.
STE_PROGRESS_SECONDS=0 "$fit" "$ex" "${run[@]}" --out "$dir/out" >"$dir/out.txt" 2>"$dir/err" || fail "run: exit $?"
grep -q $'\r' "$dir/err" && fail "terminal redraws in a file"
grep -Eq '^ste_fit MAP: 100 % .*elapsed [0-9.]+ (s|min)' "$dir/err" || fail "no MAP line"
n=$(grep -Ec '^ste_fit B744 sampling: [0-9]+ % .*, elapsed [0-9].*, ETA [0-9]' "$dir/err")
[ "$n" -ge 5 ] || fail "$n periodic sampling lines with elapsed and ETA, expected at least 5"
grep -Eq '^ste_fit B744 sampling: 100 % .*elapsed' "$dir/err" || fail "no final sampling line"
# With the default floor of 10 s a short run shows only the end of each stage.
"$fit" "$ex" "${run[@]}" --out "$dir/out2" >/dev/null 2>"$dir/err" || fail "run 2: exit $?"
[ "$(grep -c '^ste_fit B744 sampling: ' "$dir/err")" -ge 1 ] || fail "no sampling line with the default floor"
# -q: nothing.
STE_PROGRESS_SECONDS=0 "$fit" -q "$ex" "${run[@]}" --out "$dir/out3" >"$dir/out.txt" 2>"$dir/err" || fail "-q run: exit $?"
[ ! -s "$dir/err" ] || fail "-q: stderr not empty"
[ ! -s "$dir/out.txt" ] || fail "-q: stdout not empty"
echo "ok"
