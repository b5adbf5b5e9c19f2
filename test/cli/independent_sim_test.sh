#!/usr/bin/env bash
# ste_gap on flights it was not tuned to: a set from the independent simulator
# (validation/openap_sim: OpenAP physics, its own ADS-B noise with stale
# repeated values, a wind with a log profile and veer) and its effect-free twin.
#  - The twin reads `none` with no significant gap: the reference is scaled to
#    the data's own noise, which here is well above ste_sim's in altitude.
#  - On the wind set a per-flight ISA deviation passes the misfit tests, but
#    neither it nor a wind is named from ADS-B alone: they are reported as not
#    identifiable.
#   independent_sim_test.sh <ste_gap> <test-data-dir> <scratch-dir>
set -uo pipefail
gap=$1 data=$2/openap_sim dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run NAME: the set's flights, as the blind study runs them
  "$gap" -q --thrust-calibration none --type B738 --no-fuel-burn --out "$dir/$1" "$data/$1"/*.csv 2>"$dir/$1.err" \
    || fail "ste_gap on $1: $(cat "$dir/$1.err")"
}
run wind_b738_twin
run wind_b738
python3 - "$dir/wind_b738_twin/gap.json" "$dir/wind_b738/gap.json" <<'PY' || fail "verdicts"
import json, sys
twin, wind = (json.load(open(p)) for p in sys.argv[1:3])
g = twin["gap"]
assert twin["verdict"]["effects"] == ["none"], twin["verdict"]
assert not g["significant"], g
assert abs(g["before"]) < 2.5 * g["se"], g
# Stale altitudes: the data's short-range altitude noise is over twice the simulator's.
assert g["noise_ratio"]["altitude"] > 2.0, g["noise_ratio"]
v = wind["verdict"]
assert v["effects"][0] not in ("wind", "temperature"), v["effects"]
assert "temperature" in v["unidentified"] or "wind" in v["unidentified"], v
for c in wind["candidates"]:
    if c["effect"] in ("wind", "temperature"):
        assert c["not_identifiable"], c
    else:
        assert c["not_identifiable"] == "", c
PY
echo "independent simulator: twin none, wind set not named from ADS-B alone"
