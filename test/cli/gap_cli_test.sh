#!/usr/bin/env bash
# ste_gap from the command line: bad options exit 64 naming the problem, a missing
# input names the file, and a run on a bundled real climb writes gap.json with the
# documented keys and a verdict from the vocabulary; --plots writes valid PNGs that
# report.md links when gnuplot is on PATH, and says how to get it (exit 0, the
# diagnosis written) when it is not; --holdout on one flight says there is nothing
# to withhold; on the flight-recorder climb with the uncalibrated thrust the
# reference-polar check names the thrust level.
#   gap_cli_test.sh <ste_gap> <data-dir> <scratch-dir>
set -uo pipefail
gap=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }

"$gap" --effects wind,flaps --out "$dir/o1" "$data/examples/B744_7c4779_202007220528_climb.csv" 2>"$dir/e1"
[ $? -eq 64 ] || fail "unknown effect: exit code"
grep -q "'flaps'" "$dir/e1" || fail "unknown effect not named: $(cat "$dir/e1")"

"$gap" --validate --validate-types A320,B7X9 --out "$dir/o1b" 2>"$dir/e1b"
[ $? -eq 64 ] || fail "unknown --validate-types: exit code"
grep -q "unknown aircraft type 'B7X9'" "$dir/e1b" || fail "unknown validate type not named: $(cat "$dir/e1b")"

"$gap" --out "$dir/o2" 2>"$dir/e2"
[ $? -eq 64 ] || fail "no input: exit code"

"$gap" --out "$dir/o3" "$dir/does_not_exist.csv" 2>"$dir/e3"
code=$?
[ $code -ne 0 ] || fail "missing file: exit 0"
grep -q "does_not_exist.csv" "$dir/e3" || fail "missing file not named: $(cat "$dir/e3")"

"$gap" -q --effects bank,derate --out "$dir/o4" "$data/examples/B744_7c4779_202007220528_climb.csv" 2>"$dir/e4" \
  || fail "run on the B744 example: $(cat "$dir/e4")"
python3 - "$dir/o4/gap.json" <<'PY' || fail "gap.json content"
import json, sys
j = json.load(open(sys.argv[1]))
vocab = {"none", "wind", "temperature", "derate", "bank", "config", "fuelburn", "lag", "compressibility"}
for k in ("before", "after", "reference", "se", "significant"):
    assert k in j["gap"], k
v = j["verdict"]["effects"]
assert v and set(v) <= vocab, v
assert isinstance(j["where"], list) and isinstance(j["candidates"], list)
assert {c["effect"] for c in j["candidates"]} == {"bank", "derate"}, j["candidates"]
assert 0.0 <= j["verdict"]["shrink"] <= 1.0
assert j["wind_check"] == [], j["wind_check"]  # no TAS column in this file: nothing to check against
assert {"cd0", "e", "misfit_per_step", "parameters"} <= set(j["after_fit"]), j["after_fit"]
PY
[ -s "$dir/o4/report.md" ] || fail "report.md missing"

ex="$data/examples/B744_7c4779_202007220528_climb.csv"
pngs="misfit_altitude.png where.png candidates.png"
if command -v gnuplot >/dev/null 2>&1; then
  "$gap" -q --plots --effects bank,derate --out "$dir/o5" "$ex" 2>"$dir/e5" || fail "--plots run: $(cat "$dir/e5")"
  for p in $pngs; do
    [ -s "$dir/o5/$p" ] || fail "$p missing"
    [ "$(head -c 8 "$dir/o5/$p" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$p is not a PNG"
    grep -q "]($p)" "$dir/o5/report.md" || fail "report.md does not link $p"
  done
  ! grep -q "gnuplot" "$dir/e5" || fail "plot error with gnuplot present: $(cat "$dir/e5")"
fi
# gnuplot absent: PATH without it.
mkdir -p "$dir/empty_path"
PATH="$dir/empty_path" "$gap" -q --plots --effects bank --out "$dir/o6" "$ex" 2>"$dir/e6"
[ $? -eq 0 ] || fail "--plots without gnuplot: exit code (the diagnosis is still valid)"
grep -q "gnuplot not found: install gnuplot-nox" "$dir/e6" || fail "no gnuplot message: $(cat "$dir/e6")"
[ -s "$dir/o6/gap.json" ] || fail "--plots without gnuplot: gap.json missing"
for p in $pngs; do [ ! -e "$dir/o6/$p" ] || fail "$p written without gnuplot"; done
! grep -q "\.png)" "$dir/o6/report.md" || fail "report.md links plots that do not exist"

"$gap" -q --holdout --effects bank --out "$dir/o7" "$ex" 2>"$dir/e7" || fail "--holdout on one flight: $(cat "$dir/e7")"
grep -q "nothing to withhold" "$dir/o7/report.md" || fail "--holdout on one flight: no note"
[ ! -e "$dir/o7/holdout.json" ] || fail "holdout.json written for one flight"
# A flight with TAS: the wind check of its groundspeed-only view is in gap.json and report.md.
sim="$(dirname "$gap")/ste_sim"
if [ -x "$sim" ]; then
  "$sim" --type A320 --flights 1 --seed 3 --tas --effect wind=20 --out "$dir/sim_tas" >/dev/null || fail "ste_sim --tas"
  "$gap" -q --effects bank --out "$dir/o9" "$dir/sim_tas/A320_sim3_0.csv" 2>"$dir/e9" || fail "TAS run: $(cat "$dir/e9")"
  python3 - "$dir/o9/gap.json" <<'PY' || fail "wind_check content"
import json, sys
j = json.load(open(sys.argv[1]))
w = j["wind_check"]
assert len(w) == 1, w
for k in ("steps", "w0_mps", "w1_mps", "fitted_mean_mps", "fitted_mean_sd_mps", "measured_mean_mps",
          "mean_diff_mps", "rms_diff_mps", "zero_wind_rms_mps", "prior_sd_mps", "note"):
    assert k in w[0], k
assert w[0]["steps"] > 100 and w[0]["rms_diff_mps"] >= abs(w[0]["mean_diff_mps"]), w[0]
# 20 kt at 10,000 ft, linear in altitude: 3-10 m/s measured over the climb window
assert 2.0 < w[0]["measured_mean_mps"] < 10.5, w[0]
PY
  grep -q "## Wind check against measured airspeed" "$dir/o9/report.md" || fail "report.md: no wind check section"
fi

# The flight-recorder climb with its mass and the uncalibrated maximum-climb thrust: the level
# leaves no mark on the residuals, but C_D0 falls below every published clean value, and the
# reference-polar check names the thrust level. With the shipped calibration C_D0 is ordinary.
qar="$data/recorder/A320_qar2023_climb.csv"
"$gap" -q --thrust-calibration none --out "$dir/q1" "$qar" 2>"$dir/eq1" || fail "recorder climb: $(cat "$dir/eq1")"
"$gap" -q --out "$dir/q2" "$qar" 2>"$dir/eq2" || fail "recorder climb, calibrated: $(cat "$dir/eq2")"
python3 - "$dir/q1/gap.json" "$dir/q2/gap.json" <<'PY' || fail "reference polar on the recorder climb"
import json, sys
none, cal = (json.load(open(p)) for p in sys.argv[1:3])
rp = none["verdict"]["reference_polar"]
assert rp["applied"] and rp["base_cd0"] < rp["published_low"], rp
assert none["verdict"]["effects"][0] == "thrust" and none["verdict"]["basis"] == "reference polar", none["verdict"]
assert rp["candidate_cd0_with_reference"] > rp["base_cd0_with_reference"], rp
assert not cal["verdict"]["reference_polar"]["applied"], cal["verdict"]["reference_polar"]
assert cal["verdict"]["basis"] != "reference polar", cal["verdict"]
PY

"$gap" -q --holdout-folds 1 --out "$dir/o8" "$ex" 2>"$dir/e8"
[ $? -eq 64 ] || fail "--holdout-folds 1: exit code"
echo "ok"
