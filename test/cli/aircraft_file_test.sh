#!/usr/bin/env bash
# --aircraft FILE and --engines FILE on ste_sim, ste_fit, ste_logdensity and ste_gap:
# a user's table (the columns of data/aircraft.csv and data/engines.csv) adds a type
# with a new engine (XA20, an A320 with engine TESTFAN-X) and overrides one (the
# B738's wing area) without recompiling; a bad row is refused with file:line:column
# and exit 65 before anything runs.
#   aircraft_file_test.sh <bin dir with the tools> <data dir> <work dir>
set -uo pipefail
bin=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# The user's tables, made from the built-in rows.
{
  head -1 "$data/aircraft.csv"
  grep "^A320," "$data/aircraft.csv" | awk -F, -v OFS=, '{$1 = "XA20"; $2 = "Test A320 variant"; $11 = "TESTFAN-X"; print}'
  grep "^B738," "$data/aircraft.csv" | awk -F, -v OFS=, '{$2 = "Boeing 737-800 (user)"; $3 = 140; print}'
} >"$work/aircraft.csv"
{
  head -1 "$data/engines.csv"
  grep "^CFM56-5B4," "$data/engines.csv" | awk -F, -v OFS=, '{$1 = "TESTFAN-X"; $4 = 125000; print}'
} >"$work/engines.csv"
user=(--aircraft "$work/aircraft.csv" --engines "$work/engines.csv")
builtin_b738_area=$(grep "^B738," "$data/aircraft.csv" | cut -d, -f3)
[ "$builtin_b738_area" != 140 ] || fail "the override must differ from the built-in value"

# ste_sim: the new type only with the file; the override changes the B738.
"$bin/ste_sim" --type XA20 --flights 1 --out "$work/no_file" >/dev/null 2>"$work/e0"
[ $? -eq 78 ] || fail "ste_sim XA20 without --aircraft: exit code (expected 78)"
"$bin/ste_sim" "${user[@]}" --type XA20 --flights 1 --seed 2 --out "$work/sim_xa20" >/dev/null 2>"$work/e1" ||
  fail "ste_sim XA20: $(cat "$work/e1")"
"$bin/ste_sim" "${user[@]}" --type B738 --flights 1 --seed 2 --out "$work/sim_b738" >/dev/null 2>"$work/e2" ||
  fail "ste_sim B738: $(cat "$work/e2")"
python3 - "$work" "$builtin_b738_area" <<'PY' || fail "ste_sim truth.json"
import json, sys
w, builtin = sys.argv[1], float(sys.argv[2])
x = json.load(open(f"{w}/sim_xa20/truth.json"))
assert x["typecode"] == "XA20" and x["engine"] == "TESTFAN-X", (x["typecode"], x["engine"])
b = json.load(open(f"{w}/sim_b738/truth.json"))
assert b["aircraft"]["wing_area_m2"] == 140 != builtin, b["aircraft"]
PY

# ste_fit: the new type's name and engine in summary.json.
"$bin/ste_fit" -q "${user[@]}" --map-only "$work/sim_xa20" --out "$work/fit" 2>"$work/e3" || fail "ste_fit XA20: $(cat "$work/e3")"
"$bin/ste_fit" -q --map-only "$work/sim_xa20" --out "$work/fit_builtin" 2>"$work/e4"
[ $? -eq 78 ] || fail "ste_fit XA20 without --aircraft: exit code (expected 78)"
python3 - "$work/fit/summary.json" <<'PY' || fail "ste_fit summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["type"] == "XA20", s["type"]
a = s["aircraft"]
assert a["name"] == "Test A320 variant" and a["engine"] == "TESTFAN-X", a
PY

# ste_logdensity: the overridden B738.
"$bin/ste_logdensity" "${user[@]}" --point observed "$work/sim_b738/B738_sim2_0.csv" --export "$work/ld" >/dev/null \
  2>"$work/e5" || fail "ste_logdensity B738: $(cat "$work/e5")"
python3 - "$work/ld/model.json" <<'PY' || fail "ste_logdensity model.json"
import json, sys
assert json.load(open(sys.argv[1]))["aircraft"]["wing_area_m2"] == 140
PY

# ste_gap: the new type is diagnosed.
"$bin/ste_gap" -q "${user[@]}" --effects bank --folds 2 --out "$work/gap" "$work/sim_xa20/XA20_sim2_0.csv" \
  2>"$work/e6" || fail "ste_gap XA20: $(cat "$work/e6")"
[ -s "$work/gap/gap.json" ] || fail "ste_gap: no gap.json"

# A bad row: line 3 (the B738 row), column 3 (wing_area_m2), in every tool.
sed '3s/^\([^,]*\),\([^,]*\),[^,]*,/\1,\2,wide,/' "$work/aircraft.csv" >"$work/bad.csv"
for run in "ste_sim --type B738 --out $work/bad_sim" "ste_fit --map-only $work/sim_b738 --out $work/bad_fit" \
           "ste_logdensity $work/sim_b738/B738_sim2_0.csv --export $work/bad_ld" \
           "ste_gap $work/sim_b738/B738_sim2_0.csv --out $work/bad_gap"; do
  set -- $run
  tool=$1
  shift
  "$bin/$tool" "$@" --aircraft "$work/bad.csv" --engines "$work/engines.csv" >/dev/null 2>"$work/e_bad"
  code=$?
  [ $code -eq 65 ] || fail "$tool with a bad row: exit code $code (expected 65): $(cat "$work/e_bad")"
  grep -q "bad.csv:3:3: 'wide' in column 'wing_area_m2' is not a number" "$work/e_bad" ||
    fail "$tool: the bad row is not named by file:line:column: $(cat "$work/e_bad")"
done
"$bin/ste_fit" --map-only "$work/sim_b738" --out "$work/missing_fit" --aircraft "$work/nope.csv" >/dev/null 2>"$work/e7"
[ $? -eq 66 ] || fail "ste_fit with a missing --aircraft file: exit code (expected 66)"
echo "ok"
