#!/usr/bin/env bash
# Fresh machine to first result: installs what is missing, builds, and fits the
# drag polar of a bundled real flight (a Boeing 777-300ER climb out of Paris).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
build=${STE_BUILD_DIR:-$root/build}
"$build/apps/ste_fit" "$root/data/examples/B77W_394a01_202110071303_climb.csv" --out "$root/out/example" "$@"
echo "wrote $root/out/example/summary.json and steps.csv"
