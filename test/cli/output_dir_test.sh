#!/usr/bin/env bash
# An existing --out: a run into a directory that holds an earlier run's outputs
# leaves none of the earlier run's files that it does not write itself (a 2-chain
# run after a 4-chain run leaves no draws_3.csv); a directory holding files the
# tool did not write is refused (exit 73, naming a file) unless --force, which
# keeps them. For ste_sim, ste_fit and ste_gap.
#   output_dir_test.sh <ste_sim> <ste_fit> <ste_gap> <work dir>
set -uo pipefail
sim=$1 fit=$2 gap=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# ste_sim: 3 flights, then 1 into the same directory.
"$sim" --type A320 --flights 3 --seed 2 --out "$work/sim" >/dev/null 2>"$work/e1" || fail "ste_sim 3: $(cat "$work/e1")"
[ -s "$work/sim/A320_sim2_2.csv" ] || fail "ste_sim: no third flight"
"$sim" --type A320 --flights 1 --seed 2 --out "$work/sim" >/dev/null 2>"$work/e2" || fail "ste_sim 1: $(cat "$work/e2")"
[ -s "$work/sim/A320_sim2_0.csv" ] || fail "ste_sim: first flight missing"
for f in A320_sim2_1.csv A320_sim2_2.csv; do [ ! -e "$work/sim/$f" ] || fail "ste_sim left the stale $f"; done
[ "$(grep -c A320_sim2_ "$work/sim/manifest.csv")" -eq 1 ] || fail "ste_sim: manifest"
# ... refuses a directory with a file it did not write, unless --force.
mkdir -p "$work/mixed" && echo "mine" >"$work/mixed/notes.txt"
"$sim" --type A320 --flights 1 --out "$work/mixed" >/dev/null 2>"$work/e3"
[ $? -eq 73 ] || fail "ste_sim into a foreign directory: exit code (expected 73)"
grep -q "notes.txt" "$work/e3" || fail "ste_sim: the foreign file is not named: $(cat "$work/e3")"
grep -q -- "--force" "$work/e3" || fail "ste_sim: no word on --force: $(cat "$work/e3")"
[ ! -e "$work/mixed/truth.json" ] || fail "ste_sim wrote into a foreign directory"
"$sim" --type A320 --flights 1 --out "$work/mixed" --force >/dev/null 2>"$work/e4" || fail "ste_sim --force"
[ -s "$work/mixed/truth.json" ] && [ -s "$work/mixed/notes.txt" ] || fail "ste_sim --force: outputs or the foreign file"

# ste_fit: 4 chains, then 2 chains into the same directory.
args=(-q "$work/sim" --warmup 30 --draws 20 --seed 1)
"$fit" "${args[@]}" --chains 4 --out "$work/fit" 2>"$work/e5" || fail "ste_fit 4 chains: $(cat "$work/e5")"
[ -s "$work/fit/draws_4.csv" ] && [ -s "$work/fit/draws_4_config.json" ] || fail "ste_fit: no fourth chain"
"$fit" "${args[@]}" --chains 2 --out "$work/fit" 2>"$work/e6" || fail "ste_fit 2 chains: $(cat "$work/e6")"
for f in draws_3.csv draws_4.csv draws_3_config.json draws_4_config.json; do
  [ ! -e "$work/fit/$f" ] || fail "ste_fit left the stale $f"
done
for f in draws_1.csv draws_2.csv summary.json steps.csv drag_polar_table.csv; do
  [ -s "$work/fit/$f" ] || fail "ste_fit: $f missing"
done
# ... a MAP-only run removes the draws.
"$fit" "${args[@]}" --map-only --out "$work/fit" 2>"$work/e7" || fail "ste_fit --map-only: $(cat "$work/e7")"
! ls "$work/fit" | grep -q "^draws_" || fail "ste_fit --map-only left draws: $(ls "$work/fit")"
# ... an output directory inside ste_sim's is another run's: ste_sim may write its parent again.
"$sim" --type A320 --flights 2 --seed 2 --out "$work/sim2" >/dev/null 2>&1 || fail "ste_sim sim2"
"$fit" -q "$work/sim2" --map-only --out "$work/sim2/fit" 2>"$work/e10" || fail "ste_fit into sim2/fit: $(cat "$work/e10")"
"$sim" --type A320 --flights 1 --seed 2 --out "$work/sim2" >/dev/null 2>"$work/e10" ||
  fail "ste_sim beside a fit: $(cat "$work/e10")"
[ -s "$work/sim2/fit/summary.json" ] || fail "ste_sim removed a nested run's outputs"
[ ! -e "$work/sim2/A320_sim2_1.csv" ] || fail "ste_sim left its stale second flight beside a fit"
# ... refuses ste_sim's directory (its files are not ste_fit's), unless --force.
"$fit" "${args[@]}" --map-only --out "$work/sim" 2>"$work/e8"
[ $? -eq 73 ] || fail "ste_fit into ste_sim's directory: exit code (expected 73)"
grep -q "ste_fit did not write" "$work/e8" || fail "ste_fit: no message: $(cat "$work/e8")"
[ ! -e "$work/sim/summary.json" ] || fail "ste_fit wrote into a foreign directory"
"$fit" "${args[@]}" --map-only --force --out "$work/sim" 2>"$work/e9" || fail "ste_fit --force: $(cat "$work/e9")"
[ -s "$work/sim/summary.json" ] && [ -s "$work/sim/truth.json" ] || fail "ste_fit --force: outputs or the foreign files"

# ste_gap: two types (one folder each), then one type: the folders go.
"$sim" --type B738 --flights 1 --seed 4 --out "$work/sim_b738" >/dev/null 2>&1 || fail "ste_sim B738"
gargs=(-q --effects bank --folds 2)
"$gap" "${gargs[@]}" --out "$work/gap" "$work/sim/A320_sim2_0.csv" "$work/sim_b738/B738_sim4_0.csv" 2>"$work/e11" ||
  fail "ste_gap two types: $(cat "$work/e11")"
[ -s "$work/gap/A320/gap.json" ] && [ -s "$work/gap/B738/gap.json" ] || fail "ste_gap: per-type folders missing"
"$gap" "${gargs[@]}" --out "$work/gap" "$work/sim/A320_sim2_0.csv" 2>"$work/e12" || fail "ste_gap one type: $(cat "$work/e12")"
[ -s "$work/gap/gap.json" ] || fail "ste_gap: gap.json missing"
[ ! -e "$work/gap/A320" ] && [ ! -e "$work/gap/B738" ] || fail "ste_gap left the earlier run's folders: $(ls "$work/gap")"
mkdir -p "$work/gap_mixed" && echo "x" >"$work/gap_mixed/notes.txt"
"$gap" "${gargs[@]}" --out "$work/gap_mixed" "$work/sim/A320_sim2_0.csv" 2>"$work/e13"
[ $? -eq 73 ] || fail "ste_gap into a foreign directory: exit code (expected 73)"
grep -q "notes.txt" "$work/e13" || fail "ste_gap: the foreign file is not named: $(cat "$work/e13")"
echo "ok"
