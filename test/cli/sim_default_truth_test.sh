#!/usr/bin/env bash
# ste_sim's default truth lies inside ste_fit's default prior for every built-in
# type: the true e (truth.json polar.e, said to be the default in e_source) inside
# the bounds of the prior of e, C_D0 positive, no note of a truth outside the prior
# or far from its mean;
# --help says what the default e is. Each type flies a short climb (to 6,000 ft: the
# truth does not depend on the climb's length, and a small type such as the C550 does
# not reach the default end altitude within the simulator's time limit).
#   sim_default_truth_test.sh <ste_cli_library_defaults> <ste_sim> <work dir>
set -uo pipefail
lib=$1 sim=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$lib" >"$work/library" || fail "ste_cli_library_defaults"
e_min=$(awk '$1 == "ste_fit" && $2 == "--e-min" {print $3}' "$work/library")
e_max=$(awk '$1 == "ste_fit" && $2 == "--e-max" {print $3}' "$work/library")
"$sim" --help | tr -s ' \n' ' ' | grep -q "centre of ste_fit's default prior of e, Normal([0-9.]*, [0-9.]*) truncated to \[$e_min, $e_max\]" ||
  fail "--help does not say what the default e is"
# The known types, from the message for an unknown one.
"$sim" --type NONE --out "$work/none" >/dev/null 2>"$work/unknown"
types=$(sed -n 's/.*(known: \(.*\))$/\1/p' "$work/unknown" | tr -d ',')
[ "$(echo $types | wc -w)" -ge 20 ] || fail "no list of types: $(cat "$work/unknown")"
for t in $types; do
  "$sim" --type "$t" --flights 1 --seed 1 --end-alt 6000 --out "$work/$t" >/dev/null 2>"$work/err_$t" ||
    fail "$t: ste_sim with defaults: $(cat "$work/err_$t")"
  ! grep -q "outside" "$work/err_$t" || fail "$t: $(cat "$work/err_$t")"
  python3 - "$work/$t/truth.json" "$e_min" "$e_max" <<'PY' || fail "$t: default truth outside the default prior"
import json, sys
t = json.load(open(sys.argv[1]))
lo, hi = float(sys.argv[2]), float(sys.argv[3])
p = t["polar"]
assert lo < p["e"] < hi, (p["e"], lo, hi)
assert p["cd0"] > 0, p
assert p["e_source"].startswith("default"), p["e_source"]
assert t["notes"] == [], t["notes"]
PY
done
echo "ok: $(echo $types | wc -w) types"
