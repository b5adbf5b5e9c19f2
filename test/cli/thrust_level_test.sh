#!/usr/bin/env bash
# The thrust level f (T = f T_max) on ste_fit and ste_sim: the calibrated
# default and what summary.json says of it, --thrust-calibration none, a
# sampled prior, a calibration record written and read back, bad values and a
# bad table refused, and recovery on simulated climbs whose true level is known
# (the level held at its truth gives the true C_D0; f = 1 instead is biased).
#   thrust_level_test.sh <bin dir> <repository root> <work dir>
set -uo pipefail
bin=$1 root=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
qar="$root/data/recorder/A320_qar2023_climb.csv"
b744="$root/data/examples/B744_7c4779_202007220528_climb.csv"

"$bin/ste_fit" "$qar" --map-only -q --out "$work/default" || fail "default fit"
"$bin/ste_fit" "$qar" --map-only -q --thrust-calibration none --out "$work/none" || fail "none"
"$bin/ste_fit" "$b744" --map-only -q --out "$work/b744" || fail "B744 default"
"$bin/ste_fit" "$qar" --map-only -q --thrust-factor-prior 1.2,0.1 --write-thrust-calibration "$work/cal.csv" \
  --out "$work/sampled" || fail "sampled prior with a calibration record"
python3 - "$work" "$root/data/thrust_calibration.csv" <<'PY' || fail "summary.json thrust keys"
import csv, json, sys
w, table = sys.argv[1], sys.argv[2]
rows = {r["engine"]: r for r in csv.DictReader(open(table))}
d = json.load(open(f"{w}/default/summary.json"))
tc = d["thrust_calibration"]
assert tc["source"] == "calibration" and tc["engine_matched"], tc
assert tc["record"]["engine"] == d["aircraft"]["engine"] == "CFM56-5B4", tc
assert not tc["factor_prior"]["sampled"], tc
assert abs(d["map"]["thrust_factor"] - float(rows["CFM56-5B4"]["factor"])) < 1e-12, d["map"]["thrust_factor"]
n = json.load(open(f"{w}/none/summary.json"))
assert n["thrust_calibration"]["source"] == "none" and n["map"]["thrust_factor"] == 1.0, n["thrust_calibration"]
# More thrust, more drag: the calibrated C_D0 lies above the uncalibrated one.
assert d["map"]["cd0"] > n["map"]["cd0"] + 0.005, (d["map"]["cd0"], n["map"]["cd0"])
b = json.load(open(f"{w}/b744/summary.json"))
assert not b["thrust_calibration"]["engine_matched"] and b["thrust_calibration"]["record"]["engine"] == "*", b
assert b["map"]["thrust_factor"] == float(rows["*"]["factor"])
s = json.load(open(f"{w}/sampled/summary.json"))
m = s["map"]
assert s["thrust_calibration"]["source"] == "prior" and s["thrust_calibration"]["factor_prior"]["sampled"]
assert m["thrust_factor_sd"] > 0 and -1 <= m["thrust_factor_corr_cd0"] <= 1, m
assert len(m["thrust_factor_corr_mass"]) == 1
rec = list(csv.DictReader(open(f"{w}/cal.csv")))
assert len(rec) == 1 and rec[0]["engine"] == "CFM56-5B4" and rec[0]["flights"] == "1" and rec[0]["types"] == "A320", rec
assert abs(float(rec[0]["factor"]) - m["thrust_factor"]) < 1e-3, (rec, m["thrust_factor"])
assert rec[0]["data_date"] == "2023-03-29", rec
PY
# The record reads back as a calibration table.
"$bin/ste_fit" "$qar" --map-only -q --thrust-calibration "$work/cal.csv" --out "$work/readback" || fail "read back"
# A record written inside --out is part of the run's set: the next run into that directory is
# not refused for it (it is the earlier run's file, listed in .ste_outputs).
for i in 1 2; do
  "$bin/ste_fit" "$qar" --map-only -q --thrust-factor-prior 1.2,0.1 --write-thrust-calibration "$work/inside/cal.csv" \
    --out "$work/inside" || fail "calibration record inside --out, run $i"
done
grep -qx "cal.csv" "$work/inside/.ste_outputs" || fail "the record inside --out is not in .ste_outputs"
# Without a recorded mass there is nothing to calibrate: exit 65, no file.
"$bin/ste_fit" "$root/data/recorder/A320_qar2023_climb_adsb.csv" --map-only -q --thrust-factor-prior 1.2,0.1 \
  --write-thrust-calibration "$work/none.csv" 2>"$work/e_nomass"
[ $? -eq 65 ] || fail "calibration without a recorded mass: exit code (expected 65)"
[ ! -e "$work/none.csv" ] || fail "a calibration record was written without a recorded mass"
grep -q "recorded mass" "$work/e_nomass" || fail "the reason names the missing recorded mass: $(cat "$work/e_nomass")"

# Bad values: usage errors (64); a bad table: file:line:column (65).
for bad in "1.2" "1.2,abc" "3,0.1" "1.2,-0.1" "1.2,0.1,3"; do
  "$bin/ste_fit" "$qar" --map-only -q --thrust-factor-prior "$bad" 2>/dev/null
  [ $? -eq 64 ] || fail "--thrust-factor-prior $bad: exit code (expected 64)"
done
"$bin/ste_fit" "$qar" --map-only -q --thrust-calibration none --sample-thrust-factor 2>/dev/null
[ $? -eq 64 ] || fail "--sample-thrust-factor with none: exit code (expected 64)"
printf 'engine,factor,log_sd\nCFM56-5B4,1.2,0.05\nX,9,0.1\n' >"$work/bad.csv"
"$bin/ste_fit" "$qar" --map-only -q --thrust-calibration "$work/bad.csv" 2>"$work/e_bad"
[ $? -eq 65 ] || fail "bad calibration table: exit code (expected 65)"
grep -q "bad.csv:3:2" "$work/e_bad" || fail "bad table message names file:line:column: $(cat "$work/e_bad")"

# ste_sim's thrust effect, and recovery: 16 A320 climbs at 1.15 times the model's thrust.
"$bin/ste_sim" --type A320 --flights 16 --seed 7 --effect thrust=1.15 --out "$work/sim" -q || fail "ste_sim thrust"
"$bin/ste_fit" --manifest "$work/sim/manifest.csv" --map-only -q --thrust-factor-prior 1.15,0 --out "$work/fit_true" ||
  fail "fit at the true level"
"$bin/ste_fit" --manifest "$work/sim/manifest.csv" --map-only -q --thrust-calibration none --out "$work/fit_one" ||
  fail "fit at f = 1"
# With its true level 1 and a free level, the fit must not be biased.
"$bin/ste_sim" --type A320 --flights 4 --seed 8 --out "$work/sim1" -q || fail "ste_sim"
"$bin/ste_fit" --manifest "$work/sim1/manifest.csv" --map-only -q --thrust-factor-prior 1,0.05 --out "$work/fit_free" ||
  fail "fit with a free level"
python3 - "$work" <<'PY' || fail "recovery"
import json, sys
w = sys.argv[1]
t = json.load(open(f"{w}/sim/truth.json"))
assert t["effect_specs"] == ["thrust=1.15"], t["effect_specs"]
assert all(abs(f["thrust_factor_effective"] - 1.15) < 1e-12 for f in t["flights"]), t["flights"][0]
cd0 = t["polar"]["cd0"]
at_truth = json.load(open(f"{w}/fit_true/summary.json"))["map"]
at_one = json.load(open(f"{w}/fit_one/summary.json"))["map"]
assert abs(at_truth["cd0"] - cd0) < 3 * at_truth["cd0_sd"], (at_truth["cd0"], at_truth["cd0_sd"], cd0)
assert cd0 - at_one["cd0"] > 3 * at_one["cd0_sd"], (at_one["cd0"], at_one["cd0_sd"], cd0)  # the level's bias
t1 = json.load(open(f"{w}/sim1/truth.json"))
free = json.load(open(f"{w}/fit_free/summary.json"))["map"]
assert abs(free["thrust_factor"] - 1.0) < 3 * free["thrust_factor_sd"], (free["thrust_factor"], free["thrust_factor_sd"])
assert abs(free["cd0"] - t1["polar"]["cd0"]) < 3 * free["cd0_sd"], (free["cd0"], free["cd0_sd"], t1["polar"]["cd0"])
PY
echo OK
