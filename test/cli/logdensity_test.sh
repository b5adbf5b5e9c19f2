#!/usr/bin/env bash
# ste_logdensity: the export of the paper's and the kinematic model on a bundled
# B744 climb parses and is consistent (layout, bounds, observations per step,
# two distinct points inside the bounds), and the exported gradient matches
# central finite differences of the hook's own log density at point B, for every
# parameter, evaluated by a second call with --points. B, not A: A is the MAP point,
# where the gradient is zero to the solver's tolerance, and a relative comparison
# there measures only the rounding of the differences.
#   logdensity_test.sh <ste_logdensity> <data-dir> <scratch-dir>
set -uo pipefail
hook=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
csv="$data/examples/B744_7c4779_202007220528_climb.csv"

"$hook" --export "$dir/none" 2>"$dir/e0"
[ $? -eq 64 ] || fail "no input: exit code"

for model in paper kinematic; do
  out="$dir/$model"
  "$hook" --model "$model" --point map --export "$out" "$csv" >"$dir/o_$model" 2>"$dir/e_$model" \
    || fail "$model export: $(cat "$dir/e_$model")"
  # Central differences at A, one pair of points per parameter, in one call.
  python3 - "$out" "$model" <<'PY' || fail "$model: export content or finite-difference points"
import csv, json, math, sys
d, model = sys.argv[1], sys.argv[2]
m = json.load(open(f"{d}/model.json"))
p = json.load(open(f"{d}/points.json"))
ld = json.load(open(f"{d}/logdensity.json"))
names = m["layout"]
n = len(names)
assert m["model"] == model and m["n_parameters"] == n == len(m["bounds"]) == len(set(names)), "layout"
assert names[:2] == ["cd0", "e"], names[:2]
for k in ("wing_area_m2", "aspect_ratio", "n_engines"):
    assert m["aircraft"][k] > 0, k
assert m["thrust"]["reference_thrust_N"] > 0 and 0 < m["thrust"]["cruise_mach"] < 1
assert m["priors"]["e"]["lower"] < m["priors"]["e"]["upper"] and m["priors"]["mass"]["sd"] > 0
assert abs(m["sigma_cd"] - 0.005) < 1e-15
rows = list(csv.DictReader(open(f"{d}/observations.csv")))
steps = sum(f["steps"] for f in m["flights"])
assert len(rows) == steps > 10, (len(rows), steps)
state = "V" if model == "paper" else "h"
assert all(f"state.{r['flight']}.{r['step']}.{state}" in set(names) for r in rows), "a step without its state"
# Flights and steps are counted from 1, as in the draws' mass_flight.<n> and summary.json's flights[].index.
assert {int(r["flight"]) for r in rows} == set(range(1, len(m["flights"]) + 1)), "flights not counted from 1"
assert min(int(r["step"]) for r in rows) == 1, "steps not counted from 1"
A, B = p["points"]["A"], p["points"]["B"]
assert len(A) == len(B) == n and A != B
for x in (A, B):
    for v, (lo, hi) in zip(x, m["bounds"]):
        assert (lo is None or v > lo) and (hi is None or v < hi), (v, lo, hi)
for k in ("A", "B"):
    e = ld["points"][k]
    assert math.isfinite(e["logp"]) and len(e["grad"]) == n
assert abs(ld["logp_A_minus_B"] - (ld["points"]["A"]["logp"] - ld["points"]["B"]["logp"])) < 1e-9
assert ld["sampler_target_gradient_max_rel_diff"] < 1e-8, ld["sampler_target_gradient_max_rel_diff"]
fd = {}
for i in range(n):
    h = 1e-5 * max(abs(B[i]), 1e-2)
    for s in (1, -1):
        x = list(B)
        x[i] += s * h
        fd[f"{i}{'+' if s > 0 else '-'}"] = x
json.dump({"layout": names, "points": fd}, open(f"{d}/fd_points.json", "w"))
PY
  "$hook" --model "$model" --points "$out/fd_points.json" --export "$out/fd" "$csv" >/dev/null 2>"$dir/f_$model" \
    || fail "$model --points: $(cat "$dir/f_$model")"
  python3 - "$out" <<'PY' || fail "$model: gradient against central differences"
import json, sys
d = sys.argv[1]
A = json.load(open(f"{d}/points.json"))["points"]["B"]
g = json.load(open(f"{d}/logdensity.json"))["points"]["B"]["grad"]
fd = json.load(open(f"{d}/fd/logdensity.json"))["points"]
worst, where = 0.0, -1
gmax = max(abs(v) for v in g)
for i in range(len(A)):
    h = 1e-5 * max(abs(A[i]), 1e-2)
    num = (fd[f"{i}+"]["logp"] - fd[f"{i}-"]["logp"]) / (2 * h)
    err = abs(num - g[i]) / max(abs(g[i]), 1e-6 * gmax, 1e-3)
    if err > worst:
        worst, where = err, i
print(f"max relative error of the gradient against central differences: {worst:.2e} (parameter {where})")
assert worst < 1e-4, worst
PY
done
echo "ok"
