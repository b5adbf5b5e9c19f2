#!/usr/bin/env bash
# Scaling of the kinematic model with the data: builds the benchmarks
# (build-bench/), runs bench/scaling_bench (100 to 1,000,000 time steps) and
# writes out/scaling/scaling.md (the table) and out/scaling/scaling.png (time
# per gradient and per step, memory per step, against the steps; needs gnuplot).
# With --results-page (first argument) the table and the plot also go to
# docs/results/scaling.md and docs/results/scaling.png, stamped with the command,
# commit, date and machine (scripts/results_stamp.py).
#   scripts/scaling.sh [--results-page] [--max-steps N] [--ess-max-steps N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/out/scaling"
page=0
argv=("$0" "$@")
if [ "${1:-}" = "--results-page" ]; then
  page=1
  shift
fi
mkdir -p "$out"
"$root/scripts/install_deps.sh"
STE_BUILD_DIR="$root/build-bench" "$root/scripts/build.sh" -DSTE_BUILD_BENCHMARKS=ON -DSTE_BUILD_TESTS=OFF
"$root/build-bench/bench/scaling_bench" "$@" | tee "$out/scaling.md.tmp"
mv "$out/scaling.md.tmp" "$out/scaling.md"
write_page() {  # the stamped page, with the plot when there is one
  [ "$page" = 1 ] || return 0
  python3 - "$out" "${argv[@]}" <<'PY'
import os, shutil, sys
out, argv = sys.argv[1], sys.argv[2:]
repo = os.path.dirname(os.path.dirname(os.path.abspath(out)))
sys.path.insert(0, os.path.join(repo, "scripts"))
import results_stamp
body = open(os.path.join(out, "scaling.md")).read()
png = os.path.join(out, "scaling.png")
if os.path.exists(png):
    os.makedirs(results_stamp.RESULTS_DIR, exist_ok=True)
    tmp = os.path.join(results_stamp.RESULTS_DIR, ".scaling.png.tmp")
    shutil.copyfile(png, tmp)
    os.replace(tmp, os.path.join(results_stamp.RESULTS_DIR, "scaling.png"))
    body += "\n![gradient time and cost per step against the number of steps](scaling.png)\n"
print("scaling.sh: wrote", results_stamp.write_page("scaling", body, title="Scaling with the data", argv=argv),
      file=sys.stderr)
PY
}
if ! command -v gnuplot >/dev/null; then
  echo "scaling.sh: gnuplot not found (apt-get install gnuplot-nox): no plot" >&2
  write_page
  exit 0
fi
# Table rows -> whitespace columns: steps, gradient ms (1 and 2 threads), ns/step, bytes/step.
awk -F'|' 'NR > 2 { gsub(/ /, ""); print $2, $8, $10, $9, $7 }' "$out/scaling.md" > "$out/scaling.dat"
gnuplot <<EOF
set terminal pngcairo size 900,420 font ",10"
set output "$out/scaling.png.tmp"
set multiplot layout 1,2
set logscale xy
set grid
set xlabel "time steps (simulated B744 climbs)"
set key top left
set title "one log density + gradient"
set ylabel "wall time [ms]"
plot "$out/scaling.dat" using 1:2 with linespoints title "1 thread", \
     "" using 1:3 with linespoints title "2 threads", \
     "" using 1:(\$1 * 4e-4) with lines dashtype 2 lw 2 title "0.4 us per step (linear)"
unset logscale y
set logscale y
set title "cost per time step"
set ylabel "ns per step (gradient) / bytes per step (model)"
plot "$out/scaling.dat" using 1:4 with linespoints title "gradient ns/step, 1 thread", \
     "" using 1:(\$1 >= 10000 ? \$5 : 1/0) with linespoints title "model bytes/step (RSS, from 10,000 steps)"
unset multiplot
EOF
mv "$out/scaling.png.tmp" "$out/scaling.png"
echo "wrote $out/scaling.md and $out/scaling.png"
write_page
