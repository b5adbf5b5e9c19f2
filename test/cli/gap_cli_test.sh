#!/usr/bin/env bash
# ste_gap from the command line: bad options exit 64 naming the problem, a missing
# input names the file, and a run on a bundled real climb writes gap.json with the
# documented keys and a verdict from the vocabulary; --plots writes valid PNGs that
# report.md links when gnuplot is on PATH, and says how to get it (exit 0, the
# diagnosis written) when it is not; --holdout on one flight says there is nothing
# to withhold.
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
"$gap" -q --holdout-folds 1 --out "$dir/o8" "$ex" 2>"$dir/e8"
[ $? -eq 64 ] || fail "--holdout-folds 1: exit code"
echo "ok"
