#!/usr/bin/env bash
# Whole flights (--phases): the bundled A320 flight-recorder flight seen as
# ADS-B (its recorded mass ignored) is fitted from its climb and its idle
# descent, whose masses are tied by the fuel burned between them; the fitted
# masses are checked against the recorded ones (data this project did not
# generate), within 2.5 Laplace sd, with the burn between them from the fuel
# model and from the recorded fuel flow (--fuel-flow per-engine). The output carries the per-phase fits and
# validates against the schema; bad --phases values are usage errors.
#   whole_flight_test.sh <bin-dir> <source-dir> <scratch-dir>
set -uo pipefail
bin=$1 src=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
qar="$src/data/recorder/A320_qar2023_full.csv.gz"
climb="$src/data/examples/B744_7c4779_202007220528_climb.csv"

"$bin/ste_fit" -q "$qar" --phases climb,descent --ignore-recorded-mass --map-only --out "$dir/joint" ||
  fail "ste_fit --phases climb,descent"
"$bin/ste_fit" "$qar" --phases climb --ignore-recorded-mass --map-only --out "$dir/climb" > "$dir/climb.txt" 2>&1 ||
  fail "--phases climb"
# The climb-only fit of a whole flight says which phases it left unused, and how to add them.
grep -q "1 of 1 file also holds climb-high, descent, descent-low, not fitted: --phases climb,descent" "$dir/climb.txt" ||
  fail "no hint of the unused phases: $(cat "$dir/climb.txt")"
"$bin/ste_fit" "$climb" --map-only --out "$dir/b744" > "$dir/b744.txt" 2>&1 || fail "B744 climb"
! grep -q "also hold" "$dir/b744.txt" || fail "a climb file was said to hold more: $(cat "$dir/b744.txt")"
"$bin/ste_fit" -q "$qar" --phases climb,descent --ignore-recorded-mass --fuel-flow per-engine --map-only \
  --out "$dir/fuel" || fail "ste_fit --fuel-flow per-engine"
"$bin/ste_fit" -q "$qar" --phases climb-high --fuel-flow per-engine --map-only --out "$dir/high" ||
  fail "ste_fit --phases climb-high"
"$bin/ste_fit" -q "$qar" --phases climb,descent --ignore-recorded-mass --fuel-flow ignore --sample-thrust-factor \
  --map-only --out "$dir/sampled" || fail "ste_fit --sample-thrust-factor with descents"
"$bin/ste_fit" -q "$qar" --phases climb,descent --fuel-flow ignore --sample-thrust-factor --map-only \
  --out "$dir/sampled-known" || fail "ste_fit --sample-thrust-factor with descents and known masses"

python3 - "$dir" "$src/docs/schemas/summary.schema.json" <<'PY' || fail "whole-flight summary"
import json, sys, os
d, schema_path = sys.argv[1], sys.argv[2]
s = json.load(open(os.path.join(d, "joint/summary.json")))
fl = s["flights"]
assert [f["phase"] for f in fl] == ["climb", "descent"], [f["phase"] for f in fl]
assert "mass_tie" not in fl[0] and fl[1]["mass_tie"]["to_index"] == 1, fl[1].get("mass_tie")
for f in fl:  # the ADS-B view: the mass column was only compared
    dev = f["mass_kg"] - f["recorded_mass_kg"]
    assert abs(dev) < 2.5 * f["mass_sd_kg"], (f["name"], f["mass_kg"], f["recorded_mass_kg"], f["mass_sd_kg"])
m = s["map"]
assert m["converged"] and not m["e_on_prior_bound"], m
assert m["idle_thrust_level"] is not None and s["idle_thrust"]["prior"]["sampled"], m
sets = s["phase_sets"]
assert [x["phases"] for x in sets] == [["climb"], ["descent"], ["climb", "descent"]], sets
assert sets[2]["cd0"] == m["cd0"] and sets[2]["series"] == 2, sets[2]
# The ADS-B view: the descent alone does not identify its mass, so it is not compared.
desc = [x for x in sets if x["phases"] == ["descent"]][0]
assert not desc["mass_identified"] and not s["phase_agreement"]["available"], (desc, s["phase_agreement"])
assert all(x["mass_identified"] for x in sets if x["phases"] != ["descent"]), sets
# The joint fit is the better determined one: its C_D0 sd is below each phase's alone.
assert all(sets[2]["cd0_sd"] < x["cd0_sd"] for x in sets[:2]), sets
# Unstated, the fuelflow column is left alone and the flight says so.
assert fl[1]["mass_tie"]["burn_source"] == "fuel model", fl[1]["mass_tie"]
assert any("fuelflow column is not used" in w for w in fl[0]["warnings"]), fl[0]["warnings"]
# Per engine: the recorded burn ties the masses. The recorder's mass channel
# (measured apart from the flowmeters) falls between the two series' starts
# by the difference of their mean recorded masses plus half of each series'
# own burn; the tie must agree within 2 %, and tighten the descent's mass.
ff = json.load(open(os.path.join(d, "fuel/summary.json")))["flights"]
tie = ff[1]["mass_tie"]
assert tie["burn_source"] == "recorded fuel flow" and ff[0]["fuel_burn"]["source"] == "recorded fuel flow", tie
drop = (ff[0]["recorded_mass_kg"] + ff[0]["fuel_burn"]["burn_kg"] / 2) - (ff[1]["recorded_mass_kg"] + ff[1]["fuel_burn"]["burn_kg"] / 2)
assert abs(tie["burn_kg"] - drop) < 0.02 * drop, (tie, drop)
assert tie["burn_sd_kg"] < 0.1 * fl[1]["mass_tie"]["burn_sd_kg"], (tie, fl[1]["mass_tie"])
assert ff[1]["mass_sd_kg"] < fl[1]["mass_sd_kg"], (ff[1]["mass_sd_kg"], fl[1]["mass_sd_kg"])
for f in ff:
    assert abs(f["mass_kg"] - f["recorded_mass_kg"]) < 2.5 * f["mass_sd_kg"], (f["name"], f["mass_kg"], f["recorded_mass_kg"])
    assert not any("fuelflow column is not used" in w for w in f["warnings"]), f["warnings"]
# The climb above 10,000 ft says what it lacks; the climb and descent do not.
codes = lambda summary: [f["code"] for f in summary["findings"]]
assert "high_climb_unmodelled" in codes(json.load(open(os.path.join(d, "high/summary.json")))), "no climb-high finding"
assert "high_climb_unmodelled" not in codes(s), codes(s)
# A thrust level sampled beside descents drifts with the masses, unless the masses are known.
assert "sampled_level_with_descents" in codes(json.load(open(os.path.join(d, "sampled/summary.json"))))
assert "sampled_level_with_descents" not in codes(json.load(open(os.path.join(d, "sampled-known/summary.json"))))
assert "sampled_level_with_descents" not in codes(s), codes(s)
# The paper's window alone: one climb series, no per-phase fits.
c = json.load(open(os.path.join(d, "climb/summary.json")))
assert "phase_sets" not in c and [f["phase"] for f in c["flights"]] == ["climb"], c["flights"]
assert c["flights"][0]["phases_in_file"] == ["climb", "climb-high", "descent", "descent-low"], c["flights"][0]
b = json.load(open(os.path.join(d, "b744/summary.json")))
assert b["flights"][0]["phases_in_file"] == ["climb"], b["flights"][0]["phases_in_file"]
assert all(f["phases_in_file"] == s["flights"][0]["phases_in_file"] for f in s["flights"]), s["flights"]
try:
    import jsonschema
except ImportError:
    sys.exit(0)
errors = list(jsonschema.Draft202012Validator(json.load(open(schema_path))).iter_errors(s))
assert not errors, [e.message for e in errors[:5]]
PY

# Recovery on simulated whole flights (ste_sim --whole-flight, e and C_D0 away
# from the prior's centre, a flat prior on e): the climb alone leaves e on a
# bound; climb and idle descent together bring C_D0 and e back within 2.5
# Laplace sd of the truth.
[ -x "$bin/ste_sim" ] || { echo "ok (ste_sim not built: recovery skipped)"; exit 0; }
"$bin/ste_sim" -q --type A320 --flights 5 --seed 4 --whole-flight --e 0.72 --cd0 0.022 --out "$dir/sim" ||
  fail "ste_sim --whole-flight"
for ph in climb climb,descent; do
  "$bin/ste_fit" -q --manifest "$dir/sim/manifest.csv" --phases $ph --thrust-calibration none --e-prior uniform \
    --map-only --out "$dir/sim-$ph" || fail "ste_fit --phases $ph on simulated whole flights"
done
python3 - "$dir" <<'PY' || fail "recovery on simulated whole flights"
import json, sys, os
d = sys.argv[1]
climb = json.load(open(os.path.join(d, "sim-climb/summary.json")))["map"]
joint = json.load(open(os.path.join(d, "sim-climb,descent/summary.json")))
m = joint["map"]
assert climb["e_on_prior_bound"], ("the climb alone identified e", climb["e"])
assert not m["e_on_prior_bound"], m["e"]
assert abs(m["cd0"] - 0.022) < 2.5 * m["cd0_sd"], (m["cd0"], m["cd0_sd"])
assert abs(m["e"] - 0.72) < 2.5 * m["e_sd"], (m["e"], m["e_sd"])
assert m["e_sd"] < 0.115, m["e_sd"]  # narrower than the flat prior's sd, 0.4 / sqrt(12)
assert len(joint["flights"]) == 10 and sum(f["phase"] == "descent" for f in joint["flights"]) == 5
PY

out=$("$bin/ste_fit" -q "$qar" --fuel-flow per-cylinder --map-only 2>&1); rc=$?
[ $rc -eq 64 ] || fail "--fuel-flow per-cylinder exit $rc, expected 64"
case "$out" in *--fuel-flow*) ;; *) fail "--fuel-flow: message does not name the option: $out" ;; esac

# Bad values: usage errors naming the option.
for bad in "cruise" "climb,climb" "climb,,descent" ""; do
  out=$("$bin/ste_fit" -q "$climb" --phases "$bad" --map-only 2>&1); rc=$?
  [ $rc -eq 64 ] || fail "--phases '$bad' exit $rc, expected 64"
  case "$out" in *--phases*) ;; *) fail "--phases '$bad': message does not name the option: $out" ;; esac
done
out=$("$bin/ste_fit" -q "$climb" --phases climb,descent --model paper --map-only 2>&1); rc=$?
[ $rc -eq 64 ] || fail "--phases with --model paper exit $rc"
# A climb-only file asked for its descent alone has nothing to give: a data error naming the file.
out=$("$bin/ste_fit" -q "$climb" --phases descent --map-only 2>&1); rc=$?
[ $rc -eq 65 ] || fail "--phases descent on a climb file exit $rc, expected 65"
case "$out" in *B744_7c4779_202007220528_climb.csv*"no descent"*) ;; *) fail "message: $out" ;; esac
echo "ok"
