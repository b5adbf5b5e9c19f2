#!/usr/bin/env bash
# Times ste_gap on a simulated 10-flight set (A320, ADS-B only, one turn of
# 25 deg bank per flight so that the diagnosis has something to find): wall
# time, CPU time and peak memory from /usr/bin/time -v, against the target of
# one minute on 2 cores.
#   scripts/gap_bench.sh [--results-page] [build-dir] [flights] [seed]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# --results-page (first argument): the same run, its output written to docs/results/gap_bench.md with
# the command, commit, date and machine (scripts/write_results_page.py); also when the target
# is missed (exit 1).
if [ "${1:-}" = "--results-page" ]; then
  shift
  exec python3 "$root/scripts/write_results_page.py" --also-on-exit 1 --title "ste_gap run time" gap_bench -- "$0" "$@"
fi
build=${1:-${STE_BUILD_DIR:-$root/build}}
flights=${2:-10}
seed=${3:-7}
target_s=60
for tool in ste_sim ste_gap; do
  [ -x "$build/apps/$tool" ] || { echo "gap_bench: $build/apps/$tool not built (scripts/build.sh)" >&2; exit 66; }
done
[ -x /usr/bin/time ] || { echo "gap_bench: /usr/bin/time missing (Debian package time)" >&2; exit 69; }
work=$(mktemp -d "${TMPDIR:-/tmp}/gap_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$build/apps/ste_sim" --type A320 --flights "$flights" --seed "$seed" --effect bank=25,duration=120 \
  --out "$work/sim" >/dev/null
/usr/bin/time -v -o "$work/time.txt" "$build/apps/ste_gap" -q --out "$work/gap" "$work/sim"
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/time.txt")
user=$(awk -F': ' '/User time/ {print $2}' "$work/time.txt")
sys=$(awk -F': ' '/System time/ {print $2}' "$work/time.txt")
rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/time.txt")
# Elapsed is [h:]m:ss.ss
wall_s=$(echo "$wall" | awk -F: '{s = 0; for (i = 1; i <= NF; ++i) s = 60 * s + $i; print s}')
cpu_s=$(echo "$user $sys" | awk '{print $1 + $2}')
verdict=$(python3 -c "import json,sys; print('+'.join(json.load(open(sys.argv[1]))['verdict']['effects']))" "$work/gap/gap.json")
echo "ste_gap on $flights simulated A320 flights ($(nproc) cores):"
printf '  wall %.1f s, CPU %.1f s (user %s + sys %s), peak memory %.0f MB, verdict %s\n' \
  "$wall_s" "$cpu_s" "$user" "$sys" "$(echo "$rss" | awk '{print $1 / 1024}')" "$verdict"
if awk -v w="$wall_s" -v t="$target_s" 'BEGIN {exit !(w < t)}'; then
  echo "  target: under ${target_s} s wall: met"
else
  echo "  target: under ${target_s} s wall: missed"
  exit 1
fi
