#!/usr/bin/env bash
# ste_sim says when its true e lies outside ste_fit's default prior of e
# (uniform on [0.85, 0.99]): on stderr and in truth.json's notes. --e 0.799
# (OpenAP's e of the B738) is outside; --e 0.92 and the default are inside.
set -euo pipefail
sim=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$sim" --type B738 --flights 1 --seed 1 --e 0.799 --out "$dir/out" 2>"$dir/err" >/dev/null || fail "ste_sim --e 0.799"
grep -q "note: true e 0.799 lies outside ste_fit's default prior of e, uniform on \[0.85, 0.99\]" "$dir/err" ||
  fail "no note on stderr: $(cat "$dir/err")"
grep -q "lies outside ste_fit's default prior of e" "$dir/out/truth.json" || fail "no note in truth.json"

"$sim" --type B738 --flights 1 --seed 1 --e 0.92 --out "$dir/in" 2>"$dir/err2" >/dev/null || fail "ste_sim --e 0.92"
if grep -q "outside" "$dir/err2" "$dir/in/truth.json"; then fail "a note for e = 0.92, inside the prior"; fi
"$sim" --type B738 --flights 1 --seed 1 --out "$dir/default" 2>"$dir/err3" >/dev/null || fail "ste_sim (default e)"
if grep -q "outside" "$dir/err3" "$dir/default/truth.json"; then fail "a note for the default e"; fi
echo "ok"
