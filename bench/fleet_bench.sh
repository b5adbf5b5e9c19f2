#!/usr/bin/env bash
# Fleet-scale benchmark: one type with N simulated climbs fitted jointly with
# ste_fit's defaults (MAP, then 4 chains x (500 warm-up + 2,000 draws), split HMC)
# on 200 B738 climbs by default:
#   ste_sim --type B738 --flights N --seed 4 --e 0.92 --cd-noise 0.005 --end-alt 10600
# (true C_D0 0.019, e 0.92 inside the default prior of e, the Delta C_D noise the
# model assumes). Prints wall and CPU seconds and the peak resident memory of the
# whole ste_fit process (/usr/bin/time -v), the MAP and sampling seconds, gradient
# evaluations, step sizes and leapfrogs per draw, and the posterior of C_D0, e
# and the masses against the truth with R-hat and bulk ESS.
#
#   bench/fleet_bench.sh [--results-page] [BUILD_DIR] [FLIGHTS] [extra ste_fit options...]
#   bench/fleet_bench.sh build 200 --chains 2 --draws 200     # a shorter run
#
# Timing depends on what else runs on the machine; run it alone.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# --results-page (first argument): the same run, its output written to docs/results/fleet_bench.md with
# the command, commit, date and machine (scripts/write_results_page.py).
if [ "${1:-}" = "--results-page" ]; then
  shift
  exec python3 "$root/scripts/write_results_page.py" --title "Fleet-scale fit" fleet_bench -- "$0" "$@"
fi
build=${1:-$root/build}
flights=${2:-200}
shift $(( $# < 2 ? $# : 2 ))
apps="$build/apps"
for b in ste_fit ste_sim; do
  [ -x "$apps/$b" ] || { echo "fleet_bench: $apps/$b not found (build first: scripts/build.sh)" >&2; exit 2; }
done
[ -x /usr/bin/time ] || { echo "fleet_bench: /usr/bin/time is needed (package time)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$apps/ste_sim" --type B738 --flights "$flights" --seed 4 --e 0.92 --cd-noise 0.005 --end-alt 10600 \
  --out "$work/sim" >/dev/null
/usr/bin/time -v -o "$work/time" "$apps/ste_fit" "$work/sim" --out "$work/out" -q "$@"
python3 - "$work/out/summary.json" "$work/time" "$work/sim/truth.json" <<'PY'
import json, re, sys
summary, timef, truthf = sys.argv[1:4]
t = open(timef).read()
def field(name):
    return re.search(re.escape(name) + r":\s*(.+)", t).group(1).strip()
wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)")
parts = [float(x) for x in wall.split(":")]
wall_s = sum(v * 60 ** (len(parts) - 1 - i) for i, v in enumerate(parts))
cpu_s = float(field("User time (seconds)")) + float(field("System time (seconds)"))
rss_mib = int(field("Maximum resident set size (kbytes)")) / 1024
d = json.load(open(summary))
truth = json.load(open(truthf))
p, diag, tim = d["posterior"], d["diagnostics"], d["timing"]
chains = diag["chains"]
grads = sum(c["gradient_evaluations"] for c in chains)
# Matched by file name; the simulator holds the mass (no fuel burn), so its
# start mass is the flight's mean mass.
true_by_file = {f["file"]: f["mass_start_kg"] for f in truth["flights"]}
errs = [100 * (f["mass_posterior_kg"]["mean"] / true_by_file[f["file"].split("/")[-1]] - 1)
        for f in d["flights"] if f.get("used") and "mass_posterior_kg" in f]
mass_err = sum(errs) / len(errs) if errs else float("nan")
post_m = p["flight_mass_kg"]
print(f"steps {d.get('steps_used', '?')}, flights {len(post_m)}")
print(f"wall {wall_s:.0f} s, CPU {cpu_s:.0f} s, peak memory {rss_mib:.0f} MiB")
print(f"MAP {tim['map_s']:.1f} s, covariance {tim['covariance_s']:.1f} s, sampling {tim['sampling_s']:.0f} s")
print(f"gradients {grads:,} ({1e3 * tim['sampling_s'] / grads * len(chains):.1f} ms of sampling wall per gradient and chain)")
print("step sizes " + ", ".join(f"{c['step_size']:.3f}" for c in chains) +
      "; leapfrogs per draw " + ", ".join(f"{c['mean_leapfrogs']:.1f}" for c in chains) +
      f"; divergences {diag['divergences']}")
print(f"whitening centre {p['settings'].get('whitening_centre')} (e {p['settings'].get('whitening_centre_e')})")
tp = truth["polar"]
for k, true in (("cd0", tp.get("cd0")), ("e", tp.get("e"))):
    s = p[k]
    z = (s["mean"] - true) / s["sd"] if true is not None and s["sd"] else float("nan")
    print(f"{k}: {s['mean']:.5f} +- {s['sd']:.5f} (truth {true}, z {z:+.1f}), R-hat {s['rhat']:.3f}, "
          f"bulk ESS {s['ess_bulk']:,.0f}, tail ESS {s['ess_tail']:,.0f}")
rh = max(m["rhat"] for m in p["flight_mass_kg"])
ess = min(m["ess_bulk"] for m in p["flight_mass_kg"])
print(f"masses: mean error {mass_err:+.2f} %, max R-hat {rh:.3f}, min bulk ESS {ess:,.0f}")
PY
