#!/usr/bin/env bash
# Sampling benchmark: ste_fit's default posterior run (4 chains x (500 warm-up +
# 2,000 draws), one thread per chain on the machine's cores) on
#   - the bundled real B744 climb (data/examples, 21 steps),
#   - the peers' simulated B744 climb (ste_sim --seed 1, 304 steps; bench/peers/run.sh uses the same),
#   - a simulated 10-flight B744 set (ste_sim --seed 11, as bench/peers),
# with each NUTS integrator (split, the default, and leapfrog). Prints one row per run:
# wall and CPU seconds of the whole ste_fit process (/usr/bin/time), the sampling
# seconds, gradient evaluations (all chains) and their rate, leapfrogs per draw,
# bulk ESS and ESS per second (wall) for C_D0 and e, the largest R-hat and the
# divergences.
#
#   bench/sampling_bench.sh [--results-page] [BUILD_DIR] [REPEATS]     # default build, 1
#
# Timing depends on what else runs on the machine; run it alone.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# --results-page (first argument): the same run, its output written to docs/results/sampling_bench.md with
# the command, commit, date and machine (scripts/write_results_page.py).
if [ "${1:-}" = "--results-page" ]; then
  shift
  exec python3 "$root/scripts/write_results_page.py" --markdown --title "Sampling benchmark" sampling_bench -- "$0" "$@"
fi
build=${1:-$root/build}
repeats=${2:-1}
apps="$build/apps"
for b in ste_fit ste_sim; do
  [ -x "$apps/$b" ] || { echo "sampling_bench: $apps/$b not found (build first: scripts/build.sh)" >&2; exit 2; }
done
command -v /usr/bin/time >/dev/null || { echo "sampling_bench: /usr/bin/time is needed (package time)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$apps/ste_sim" --type B744 --flights 1 --seed 1 --cd0 0.025 --e 0.92 --mass-range 360000,370000 \
  --out "$work/single" >/dev/null
"$apps/ste_sim" --type B744 --flights 10 --seed 11 --cd0 0.025 --e 0.92 --out "$work/fleet" >/dev/null

run() {  # name integrator inputs...
  local name=$1 integ=$2
  shift 2
  local out="$work/out_${name}_${integ}"
  rm -rf "$out"
  /usr/bin/time -f "%e %U %S" -o "$work/time" "$apps/ste_fit" "$@" --integrator "$integ" --out "$out" -q
  python3 - "$name" "$integ" "$out/summary.json" "$work/time" <<'PY'
import json, sys
name, integ, summary, timef = sys.argv[1:5]
wall, user, sys_s = (float(v) for v in open(timef).read().split()[-3:])
d = json.load(open(summary))
p, diag = d["posterior"], d["diagnostics"]
chains = diag["chains"]
grads = sum(c["gradient_evaluations"] for c in chains)
leap = sum(c["mean_leapfrogs"] for c in chains) / len(chains)
steps = d.get("steps_used", "")
rhat = max(p[k]["rhat"] for k in ("cd0", "e", "k"))
ess_c, ess_e = p["cd0"]["ess_bulk"], p["e"]["ess_bulk"]
samp = d["timing"]["sampling_s"]
print(f"| {name} | {steps} | {integ} | {wall:.2f} | {user + sys_s:.2f} | {samp:.2f} | {grads} | "
      f"{grads / samp:,.0f} | {leap:.1f} | {ess_c:,.0f} | {ess_e:,.0f} | {ess_c / wall:,.0f} | {ess_e / wall:,.0f} | "
      f"{rhat:.3f} | {diag['divergences']} |")
PY
}

echo "| set | steps | integrator | wall s | CPU s | sampling s | gradients | gradients/s | leapfrogs/draw | bulk ESS C_D0 | bulk ESS e | ESS/s C_D0 | ESS/s e | max R-hat | divergences |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for ((i = 0; i < repeats; ++i)); do
  for integ in split leapfrog; do
    run example "$integ" "$root/data/examples/B744_7c4779_202007220528_climb.csv"
    run climb304 "$integ" "$work"/single/B744_*.csv
    run fleet10 "$integ" "$work"/fleet/B744_*.csv
  done
done
