#!/usr/bin/env bash
# Posterior interval coverage on simulated single flights: for each seed an
# A320 climb (true C_D0 0.023, true e drawn uniformly in 0.86-0.98 and fitted with the paper's
# prior of e, --e-prior paper; mass from
# the simulator's default range, no fuel burn), fitted with the kinematic model
# (--no-fuel-burn, to match), NUTS 2 x (300 + 400). Prints one row per seed:
#   seed cd0_q05 cd0_q95 covered e_q05 e_q95 covered mass_covered mass_rel_error divergences
# and the totals. Needs python3 (standard library) and a build in build/.
#   scripts/posterior_coverage.sh [--results-page] [n_seeds (default 24)] [work dir (default out/coverage)]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# --results-page (first argument): the same run, its output written to docs/results/posterior_coverage.md with
# the command, commit, date and machine (scripts/write_results_page.py).
if [ "${1:-}" = "--results-page" ]; then
  shift
  exec python3 "$root/scripts/write_results_page.py" --title "Posterior interval coverage" posterior_coverage -- "$0" "$@"
fi
n=${1:-24}
work=${2:-$root/out/coverage}
bin=${STE_BUILD_DIR:-$root/build}/apps
mkdir -p "$work"
for seed in $(seq 1 "$n"); do
  e=$(python3 -c "import random; r=random.Random($seed); print(round(r.uniform(0.86,0.98),4))")
  "$bin/ste_sim" --type A320 --flights 1 --seed "$seed" --cd0 0.023 --e "$e" --out "$work/s$seed" >/dev/null
  "$bin/ste_fit" "$work/s$seed" --e-prior paper --no-fuel-burn --warmup 300 --draws 400 --chains 2 --seed "$seed" \
    --out "$work/f$seed" -q 2>/dev/null || true
  python3 - "$work" "$seed" "$e" <<'PY'
import json, sys
work, seed, e = sys.argv[1], sys.argv[2], float(sys.argv[3])
j = json.load(open(f"{work}/f{seed}/summary.json")); t = json.load(open(f"{work}/s{seed}/truth.json"))
p = j["posterior"]; m = t["flights"][0]["mass_start_kg"]
c, ee, fm = p["cd0"], p["e"], p["flight_mass_kg"][0]
print(seed, "%.4f" % c["q05"], "%.4f" % c["q95"], int(c["q05"] <= 0.023 <= c["q95"]), "%.3f" % ee["q05"],
      "%.3f" % ee["q95"], int(ee["q05"] <= e <= ee["q95"]), int(fm["q05"] <= m <= fm["q95"]),
      round(fm["mean"] / m - 1, 4), j["diagnostics"]["divergences"])
PY
done | tee "$work/coverage.txt"
awk '{c+=$4; e+=$7; m+=$8; b+=$9; n++} END {printf "seeds %d: 90%% intervals cover C_D0 %d, e %d, mass %d; mean mass error %.1f %%\n", n, c, e, m, 100*b/n}' "$work/coverage.txt"
