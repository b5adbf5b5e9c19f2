#!/usr/bin/env bash
# Makes a virtual environment with the Python package `ste` built from
# python/ against the engine in the build directory, and prints its python.
# Idempotent (the package is rebuilt when the engine or python/ changed).
# When there is no python3 with venv or no package index for the build tools
# it prints nothing and exits 0 (the package's tests then report themselves
# skipped); a package that fails to build is an error (exit 1).
#   scripts/python_package.sh <venv-dir> [<build-dir>]
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv=$1
build=${2:-${STE_BUILD_DIR:-$root/build}}
[ -d "$build/prefix" ] || { echo "python_package.sh: no engine staged in $build/prefix (run scripts/build.sh)" >&2; exit 1; }
build=$(cd "$build" && pwd)
mkdir -p "$(dirname "$venv")"
venv=$(cd "$(dirname "$venv")" && pwd)/$(basename "$venv")
log=$venv.log
command -v python3 >/dev/null || { echo "python_package.sh: no python3" >&2; exit 0; }
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >/dev/null 2>&1 || { echo "python_package.sh: python3 has no venv" >&2; exit 0; }
fi
# The build tools and what the package and its tests use, from the package index.
# (arviz, matplotlib and dask.distributed are optional for users; the tests use them.)
if ! "$venv/bin/python" -c "import scikit_build_core, nanobind, numpy, pandas, pytest, arviz, matplotlib, dask.distributed, tqdm" 2>/dev/null; then
  "$venv/bin/pip" install -q --disable-pip-version-check "scikit-build-core>=0.10" "nanobind>=2.0" numpy pandas \
    pytest arviz matplotlib "dask[distributed]" tqdm >"$log" 2>&1 ||
    { echo "python_package.sh: no package index (see $log)" >&2; exit 0; }
fi
# Rebuilt when the engine's package or the package's sources are newer than the installed module.
stamp=$venv/.ste_package_stamp
if [ ! -f "$stamp" ] || [ -n "$(find "$build/prefix" "$root/python/src" "$root/python/ste" "$root/python/CMakeLists.txt" \
                                     "$root/pyproject.toml" -newer "$stamp" -type f 2>/dev/null | head -1)" ]; then
  if ! "$venv/bin/pip" install -q --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps \
         -C "cmake.define.CMAKE_PREFIX_PATH=$build/prefix" -C "build-dir=$build/python-package-build" \
         "$root" >>"$log" 2>&1; then
    echo "python_package.sh: the package did not build (see $log):" >&2
    tail -30 "$log" >&2
    exit 1
  fi
  touch "$stamp"
fi
echo "$venv/bin/python"
