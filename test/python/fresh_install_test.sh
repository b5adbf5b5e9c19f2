#!/usr/bin/env bash
# What a user does after the README's set-up command: `pip install .` into a
# new virtual environment (build isolation: scikit-build-core and nanobind
# from the package index), then the one-line fit. Runs where the package's
# tests run ($STE_PACKAGE_PYTHON set: a venv and an index exist), else 77.
#   fresh_install_test.sh <source-dir> <staged engine prefix> <work-dir>
set -uo pipefail
root=$1
prefix=$2
work=$3
[ -n "${STE_PACKAGE_PYTHON:-}" ] || { echo "skipped: STE_PACKAGE_PYTHON is not set"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
python3 -m venv "$work/venv" || exit 1
cd "$root" || exit 1
if ! "$work/venv/bin/pip" install -q --disable-pip-version-check . -C "cmake.define.CMAKE_PREFIX_PATH=$prefix" \
       -C "build-dir=$work/build" >"$work/pip.log" 2>&1; then
  echo "FAIL: pip install . did not install the package"
  tail -40 "$work/pip.log"
  exit 1
fi
cd "$work" && ln -s "$root/data" data || exit 1
cd "$work" || exit 1
cd0=$("$work/venv/bin/python" -c "import ste; print(ste.fit('data/examples/B744_7c4779_202007220528_climb.csv', map_only=True).cd0)") || exit 1
echo "cd0 $cd0"
"$work/venv/bin/python" -c "import math, sys; v = float(sys.argv[1]); sys.exit(0 if math.isfinite(v) and 0 <= v < 0.1 else 1)" "$cd0" ||
  { echo "FAIL: cd0 '$cd0' is not a drag coefficient"; exit 1; }
echo "ok: pip install . and the one-line fit work in a new environment"
