#!/usr/bin/env bash
# Makes a virtual environment with the readers the draws are tested against
# (cmdstanpy and ArviZ, from PyPI) and prints its python. Idempotent. Prints
# nothing and exits 0 when there is no python3 with venv or no package index:
# the tests that need the readers then report themselves skipped.
#   scripts/python_readers.sh <venv-dir>
set -uo pipefail
venv=$1
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import cmdstanpy, arviz" 2>/dev/null; then
  command -v python3 >/dev/null || exit 0
  python3 -m venv "$venv" >/dev/null 2>&1 || exit 0
  "$venv/bin/pip" install -q --disable-pip-version-check cmdstanpy arviz >"$venv.log" 2>&1 || exit 0
fi
"$venv/bin/python" -c "import cmdstanpy, arviz" 2>/dev/null && echo "$venv/bin/python"
exit 0
