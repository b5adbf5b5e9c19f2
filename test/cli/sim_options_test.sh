#!/usr/bin/env bash
# ste_sim refuses option values outside their ranges with exit 64 and a message naming the
# option, before any work (an integration step of 1e-9 s used to run without bound).
set -euo pipefail
sim=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

expect_refused() {  # option value
  local rc=0
  timeout 10 "$sim" --type A319 --flights 1 "$1" "$2" --out "$dir/out" >/dev/null 2>"$dir/err" || rc=$?
  [ "$rc" -eq 64 ] || fail "$1 $2: exit $rc, expected 64"
  grep -q -- "^$1: " "$dir/err" || fail "$1 $2: message does not name the option: $(cat "$dir/err")"
  [ ! -e "$dir/out" ] || fail "$1 $2: output written"
}
expect_refused --dt 1e-9
expect_refused --dt 0
expect_refused --obs-interval 0
expect_refused --flights 0
expect_refused --flights 1000000
expect_refused --spacing -1
expect_refused --cd-noise-interval 0
expect_refused --seed -1
expect_refused --seed 99999999999999999999
"$sim" --type A319 --flights 1 --seed 18446744073709551615 --dt 0.5 --out "$dir/ok" >/dev/null 2>"$dir/err" ||
  fail "valid options refused: $(cat "$dir/err")"
echo "ok"
