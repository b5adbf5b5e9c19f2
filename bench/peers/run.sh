#!/usr/bin/env bash
# The peer benchmark: the paper's STE model in PyMC, NumPyro and Stan (pystan)
# against ste_fit, on the same model, data and sampler settings; one Markdown table.
#
#   bench/peers/run.sh                 # full settings: 4 chains, 500 warm-up, 2,000 draws
#   bench/peers/run.sh --quick         # smoke run: 1 chain, 100 + 100
#
# Options: --quick, --chains N, --warmup N, --draws N, --cap-min M (wall-clock cap of one peer
# run on the single flight, default 15), --cap-fleet-min M (on the 10-flight set, default 15),
# --no-stan, --no-fleet, --only-fleet, --no-kinematic, --keep (keep the results of earlier runs
# in DIR, e.g. the single flight's while the 10-flight set runs), --out DIR (default out/peers). Environment: STE_BUILD_DIR (engine
# build directory, default build/; built with scripts/build.sh when the binaries are missing),
# PYTHON (interpreter for the venv, default python3).
#
# Steps: venv from PyPI with the pinned bench/peers/requirements.txt (under DIR/venv), the engine
# binaries, data from ste_sim (a) one B744 climb and (b) ten, with known truth; the engine's
# export of each (ste_logdensity: model.json, observations.csv, points.json, logdensity.json);
# the agreement check of every peer's log density and gradient with the engine's (fails the run
# above 1e-8 relative); then every sampler run, each under /usr/bin/time -v and a cap; the table
# goes to stdout and DIR/table.md. The peers read the engine's preprocessing of the flight CSV
# (observations.csv), so every tool sees the same numbers.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
here="$root/bench/peers"
out="$root/out/peers"
chains=4 warmup=500 draws=2000 cap=15 cap_fleet=15 stan=1 fleet=1 kinematic=1 keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) chains=1 warmup=100 draws=100 ;;
    --chains) chains=$2; shift ;;
    --warmup) warmup=$2; shift ;;
    --draws) draws=$2; shift ;;
    --cap-min) cap=$2; shift ;;
    --cap-fleet-min) cap_fleet=$2; shift ;;
    --no-stan) stan=0 ;;
    --no-fleet) fleet=0 ;;
    --only-fleet) fleet=2 ;;
    --no-kinematic) kinematic=0 ;;
    --keep) keep=1 ;;
    --out) out=$(mkdir -p "$2" && cd "$2" && pwd); shift ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1 (see --help)" >&2; exit 64 ;;
  esac
  shift
done
mkdir -p "$out"
log() { echo "[peers $(date -u +%H:%M:%S)] $*" >&2; }

# 1. Python venv with the pinned versions.
venv="$out/venv"
py="$venv/bin/python"
stamp="$venv/.requirements"
if [ ! -x "$py" ] || ! cmp -s "$here/requirements.txt" "$stamp"; then
  log "creating the venv $venv (pinned requirements)"
  "${PYTHON:-python3}" -m venv "$venv"
  "$venv/bin/pip" install -q --upgrade pip >/dev/null
  "$venv/bin/pip" install -q -r "$here/requirements.txt"
  cp "$here/requirements.txt" "$stamp"
fi

# 2. Engine binaries.
build=${STE_BUILD_DIR:-$root/build}
apps="$build/apps"
if [ ! -x "$apps/ste_fit" ] || [ ! -x "$apps/ste_sim" ] || [ ! -x "$apps/ste_logdensity" ]; then
  log "building the engine in $build"
  STE_BUILD_DIR="$build" STE_JOBS=${STE_JOBS:-2} "$root/scripts/build.sh"
fi

# 3. Data with known truth.
data="$out/data"
truth_cd0=0.025 truth_e=0.92
mkdir -p "$data"
"$apps/ste_sim" --type B744 --flights 1 --seed 1 --cd0 $truth_cd0 --e $truth_e --mass-range 360000,370000 \
  --out "$data/single" >/dev/null
cases="single"
if [ $fleet != 0 ]; then
  "$apps/ste_sim" --type B744 --flights 10 --seed 11 --cd0 $truth_cd0 --e $truth_e --out "$data/fleet" >/dev/null
  cases="single fleet"
  [ $fleet = 2 ] && cases="fleet"
fi
echo "{\"schema_version\": 1, \"cd0\": $truth_cd0, \"e\": $truth_e}" >"$out/truth.json"
inputs() { ls "$data/$1"/B744_*.csv; }

# 4. The engine's export (MAP point and a perturbed one) and the agreement check.
[ $keep = 1 ] || rm -rf "$out/runs" "$out/agree" "$out/results"
mkdir -p "$out/runs" "$out/agree" "$out/results"
peers="pymc numpyro"
[ $stan = 1 ] && peers="$peers stan"
declare -A peer_name=([pymc]=PyMC [numpyro]=NumPyro [stan]=Stan)
for c in $cases; do
  "$apps/ste_logdensity" --model paper --e-prior paper --sigma-cd 0.005 --export "$out/export_$c" $(inputs $c) >&2
  for p in $peers; do
    log "agreement: ${peer_name[$p]} on $c"
    if ! (cd "$here" && XDG_CACHE_HOME="$out/cache-agree" "$py" "peer_$p.py" agree "$out/export_$c" "$out/agree/${c}__$p.json") 2>"$out/agree/${c}__$p.log"; then
      tail -5 "$out/agree/${c}__$p.log" >&2
      if [ "$p" = stan ] && ! grep -q "disagrees" "$out/agree/${c}__$p.log"; then
        echo "{\"case\": \"$c\", \"peer\": \"Stan\", \"status\": \"pystan could not build or run the model here\"}" \
          >"$out/agree/${c}__$p.json"
        continue
      fi
      echo "run.sh: ${peer_name[$p]} disagrees with the engine on $c (see $out/agree/${c}__$p.log)" >&2
      exit 1
    fi
    "$py" - "$out/agree/${c}__$p.json" "$c" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["case"] = sys.argv[2]; json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
  done
done

# 5. Runs, each capped and measured with /usr/bin/time -v.
# run CASE TOOL SETTING KIND CAP_MIN RESULT -- command...
run() {
  local case=$1 tool=$2 setting=$3 kind=$4 capm=$5 result=$6
  shift 7
  local tag="${case}__${tool}__${setting// /_}"
  [ "$kind" = map ] && tag="${tag}__map"
  log "$case: $tool $setting ($kind, cap $capm min)"
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  timeout --signal=TERM --kill-after=30 "$(awk "BEGIN{print $capm*60}")" \
    /usr/bin/time -v -o "$out/results/$tag.time" "$@" >"$out/results/$tag.log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  local status=ok
  [ $rc -eq 124 ] || [ $rc -eq 137 ] && status=timeout
  [ $rc -ne 0 ] && [ $status = ok ] && status="failed (exit $rc)"
  local peak
  peak=$(awk -F: '/Maximum resident set size/{print $2/1024}' "$out/results/$tag.time" 2>/dev/null || true)
  "$py" - "$out/runs/$tag.json" <<PY
import json
json.dump({"case": "$case", "tool": "$tool", "setting": "$setting", "kind": "$kind", "status": "$status",
           "cap_min": $capm, "wall_s": $t1 - $t0, "peak_mb": float("${peak:-nan}"),
           "result": "$result", "summary": "$result"}, open("$out/runs/$tag.json", "w"), indent=1)
PY
}

sampler_opts="--chains $chains --warmup $warmup --draws $draws --target-accept 0.8 --max-depth 10"
for c in $cases; do
  capm=$cap
  [ "$c" = fleet ] && capm=$cap_fleet
  r="$out/results"
  for th in 1 2; do
    set="$th thread"; [ $th = 2 ] && set="2 threads"
    run $c ste_fit "$set" sample "$capm" "$r/fit_${c}_t$th/summary.json" -- \
      "$apps/ste_fit" --model paper --e-prior paper --sigma-cd 0.005 $sampler_opts --sampler-threads $th --seed 1 -q \
      --out "$r/fit_${c}_t$th" $(inputs $c)
  done
  run $c ste_fit "1 thread" map "$capm" "$r/fit_${c}_map/summary.json" -- \
    "$apps/ste_fit" --model paper --e-prior paper --sigma-cd 0.005 --map-only -q --out "$r/fit_${c}_map" $(inputs $c)
  # The local solve alone (no NLopt global start), as find_MAP is a local L-BFGS-B solve.
  run $c ste_fit "local solve" map "$capm" "$r/fit_${c}_map_local/summary.json" -- \
    "$apps/ste_fit" --model paper --e-prior paper --sigma-cd 0.005 --map-only --global-start never -q \
    --out "$r/fit_${c}_map_local" $(inputs $c)
  run $c PyMC "find_MAP" map "$capm" "$r/pymc_${c}_map.json" -- \
    bash -c "cd '$here' && exec '$py' peer_pymc.py map '$out/export_$c' '$r/pymc_${c}_map.json'"
  run $c PyMC "cores=1" sample "$capm" "$r/pymc_${c}.json" -- \
    bash -c "cd '$here' && exec '$py' peer_pymc.py sample '$out/export_$c' '$r/pymc_${c}.json' $sampler_opts --cores 1"
  run $c NumPyro "sequential chains" sample "$capm" "$r/numpyro_${c}.json" -- \
    bash -c "cd '$here' && exec '$py' peer_numpyro.py sample '$out/export_$c' '$r/numpyro_${c}.json' $sampler_opts"
  if [ $stan = 1 ] && grep -q grad_max_rel_err "$out/agree/${c}__stan.json"; then
    rm -rf "$out/cache-$c"  # a cold httpstan cache: the model is compiled (and timed) in this run
    run $c Stan "pystan" sample "$capm" "$r/stan_${c}.json" -- \
      bash -c "cd '$here' && XDG_CACHE_HOME='$out/cache-$c' exec '$py' peer_stan.py sample '$out/export_$c' '$r/stan_${c}.json' $sampler_opts"
  fi
done
# (c) the engine alone on the kinematic model (per-flight mass), both data sets.
for c in $cases; do
  [ $kinematic = 1 ] || continue
  for th in 1 2; do
    set="$th thread"; [ $th = 2 ] && set="2 threads"
    run "$c-kinematic" ste_fit "$set" sample "$cap" "$out/results/kin_${c}_t$th/summary.json" -- \
      "$apps/ste_fit" --model kinematic --sigma-cd 0.005 $sampler_opts --sampler-threads $th --seed 1 -q \
      --out "$out/results/kin_${c}_t$th" $(inputs $c)
  done
done

# 6. The table.
{
  "$py" -c "import pymc, numpyro, jax, arviz; print(f'PyMC {pymc.__version__} (PyTensor {__import__(\"pytensor\").__version__})'); print(f'NumPyro {numpyro.__version__} (JAX {jax.__version__})'); print(f'ArviZ {arviz.__version__}')"
  "$py" -c "import importlib.metadata as m; print('pystan', m.version('pystan'), '(httpstan', m.version('httpstan') + ')')"
  "$apps/ste_fit" --help | awk 'NR == 1 {sub(":", "", $2); print "ste_fit", $2}'  # awk reads all: no SIGPIPE
} >"$out/versions.txt"
steps=$(for c in single fleet; do [ -f "$out/export_$c/model.json" ] || continue; "$py" -c "import json; m=json.load(open('$out/export_$c/model.json')); print('$c', sum(f['steps'] for f in m['flights']), 'steps', len(m['flights']), 'flight(s)')"; done | paste -sd ';' -)
echo "$chains chains, $warmup warm-up, $draws draws, target acceptance 0.8, max depth 10; caps $cap min (single), $cap_fleet min (fleet); data: $steps" >"$out/settings.txt"
"$py" "$here/table.py" "$out" "$out/table.md"
