#!/usr/bin/env bash
# Fresh machine to first result: installs what is missing, builds, and fits the
# drag polar of a bundled real flight (the paper's type, a Boeing 747-400 climb
# out of Sydney, 10 s ADS-B updates): MAP point, then the NUTS posterior.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
build=${STE_BUILD_DIR:-$root/build}
"$build/apps/ste_fit" "$root/data/examples/B744_7c4779_202007220528_climb.csv" --out "$root/out/example" "$@"
echo "wrote $root/out/example/summary.json and steps.csv"
