#!/usr/bin/env bash
# One set of defaults: every default a tool's --help shows equals the library's
# (the option structs' default values, printed by ste_cli_library_defaults), the
# library's are the kinematic model and the split integrator, and runs without
# the options use them (summary.json of ste_fit, model.json of ste_logdensity).
#   defaults_test.sh <ste_cli_library_defaults> <bin dir with the tools> <work dir>
set -uo pipefail
lib=$1 bin=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$lib" >"$work/library" || fail "ste_cli_library_defaults"
[ "$(awk '$1 == "ste_fit" && $2 == "--model" {print $3}' "$work/library")" = kinematic ] || fail "library model"
[ "$(awk '$1 == "ste_fit" && $2 == "--integrator" {print $3}' "$work/library")" = split ] || fail "library integrator"

n=0
while read -r tool option value; do
  [ -f "$work/help_$tool" ] || "$bin/$tool" --help >"$work/help_$tool" 2>&1 || fail "$tool --help"
  # CLI11 shows a captured default as "  --option TYPE[:CHECK]=VALUE".
  shown=$(grep -E "^ +(-[a-zA-Z],)?$option( |=|$)" "$work/help_$tool" | head -1 | sed -n 's/^[^=]*=\([^ ]*\).*/\1/p')
  [ -n "$shown" ] || fail "$tool $option: --help shows no default ($(grep -E -- "$option" "$work/help_$tool" | head -1))"
  [ "$shown" = "$value" ] || fail "$tool $option: --help default '$shown', library default '$value'"
  n=$((n + 1))
done <"$work/library"
[ "$n" -ge 50 ] || fail "only $n defaults compared"

# Runs without the options use the library's defaults.
lib_of() { awk -v t="$1" -v o="$2" '$1 == t && $2 == o {print $3}' "$work/library"; }
"$bin/ste_sim" --type A320 --flights 1 --seed 1 --out "$work/sim" >/dev/null 2>&1 || fail "ste_sim"
"$bin/ste_fit" -q "$work/sim" --chains 1 --warmup 20 --draws 10 --out "$work/fit" 2>"$work/e_fit" ||
  fail "ste_fit: $(cat "$work/e_fit")"
"$bin/ste_logdensity" "$work/sim/A320_sim1_0.csv" --point observed --export "$work/ld" >/dev/null 2>"$work/e_ld" ||
  fail "ste_logdensity: $(cat "$work/e_ld")"
python3 - "$work" "$(lib_of ste_fit --model)" "$(lib_of ste_fit --integrator)" "$(lib_of ste_fit --metric)" \
  "$(lib_of ste_sim --e)" <<'PY' || fail "a run does not use the library's defaults"
import json, sys
w, model, integrator, metric, e = sys.argv[1:]
s = json.load(open(f"{w}/fit/summary.json"))
assert s["model"] == model, s["model"]
st = s["posterior"]["settings"]
assert st["integrator"] == integrator and st["metric"] == metric, st
assert json.load(open(f"{w}/ld/model.json"))["model"] == model
t = json.load(open(f"{w}/sim/truth.json"))
assert abs(t["polar"]["e"] - float(e)) < 1e-12, (t["polar"]["e"], e)
PY
echo "ok: $n defaults"
