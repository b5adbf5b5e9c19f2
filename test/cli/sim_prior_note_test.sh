#!/usr/bin/env bash
# ste_sim says when its true e lies outside the bounds of ste_fit's default prior
# of e (Normal(0.8, 0.05) truncated to [0.6, 1]) or more than 2 sd from its mean:
# on stderr and in truth.json's notes. --e 0.55 is outside, --e 0.95 far from the
# mean; --e 0.82 and the default (the mean) draw no note.
set -euo pipefail
sim=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
prior="ste_fit's default prior of e, Normal(0.8, 0.05) truncated to \[0.6, 1\]"

"$sim" --type B738 --flights 1 --seed 1 --e 0.55 --out "$dir/out" 2>"$dir/err" >/dev/null || fail "ste_sim --e 0.55"
grep -q "note: true e 0.55 lies outside $prior: a default fit cannot recover it" "$dir/err" ||
  fail "no note on stderr: $(cat "$dir/err")"
grep -q "lies outside ste_fit's default prior of e" "$dir/out/truth.json" || fail "no note in truth.json"

"$sim" --type B738 --flights 1 --seed 1 --e 0.95 --out "$dir/far" 2>"$dir/err1" >/dev/null || fail "ste_sim --e 0.95"
grep -q "note: true e 0.95 lies more than 2 sd from the mean of $prior: a climb does not identify e" "$dir/err1" ||
  fail "no note for e = 0.95: $(cat "$dir/err1")"

"$sim" --type B738 --flights 1 --seed 1 --e 0.82 --out "$dir/in" 2>"$dir/err2" >/dev/null || fail "ste_sim --e 0.82"
if grep -q "note" "$dir/err2"; then fail "a note for e = 0.82, near the prior's mean: $(cat "$dir/err2")"; fi
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['notes'] == []" "$dir/in/truth.json" || fail "notes for e = 0.82"
"$sim" --type B738 --flights 1 --seed 1 --out "$dir/default" 2>"$dir/err3" >/dev/null || fail "ste_sim (default e)"
if grep -q "note" "$dir/err3"; then fail "a note for the default e: $(cat "$dir/err3")"; fi
echo "ok"
