#!/usr/bin/env bash
# ste_gap from the command line: bad options exit 64 naming the problem, a missing
# input names the file, and a run on a bundled real climb writes gap.json with the
# documented keys and a verdict from the vocabulary.
#   gap_cli_test.sh <ste_gap> <data-dir> <scratch-dir>
set -uo pipefail
gap=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }

"$gap" --effects wind,flaps --out "$dir/o1" "$data/examples/B744_7c4779_202007220528_climb.csv" 2>"$dir/e1"
[ $? -eq 64 ] || fail "unknown effect: exit code"
grep -q "'flaps'" "$dir/e1" || fail "unknown effect not named: $(cat "$dir/e1")"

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
PY
[ -s "$dir/o4/report.md" ] || fail "report.md missing"
echo "ok"
