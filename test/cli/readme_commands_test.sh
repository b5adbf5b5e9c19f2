#!/usr/bin/env bash
# The README's commands run as written: every line of a code block that starts
# with `build/apps/` is run from the source root, with the tools of this build
# and its `--out` directories moved under the test's work directory. Each must
# exit 0, and a run with --out must leave its summary.json there.
#   readme_commands_test.sh <apps-dir> <source-root> <work-dir>
set -euo pipefail
apps=$1 root=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$root"
mapfile -t commands < <(awk '/^```/ {inblock = !inblock; next} inblock && /^build\/apps\// {print}' README.md)
[ ${#commands[@]} -ge 3 ] || { echo "README.md: found only ${#commands[@]} build/apps/ commands" >&2; exit 1; }
n=0
for line in "${commands[@]}"; do
  cmd=${line%%#*}                       # drop the trailing comment
  read -r -a words <<<"$cmd"
  words[0]=$apps/${words[0]#build/apps/}
  out=""
  for ((i = 1; i < ${#words[@]}; i++)); do
    if [ "${words[i]}" = "--out" ] && [ $((i + 1)) -lt ${#words[@]} ]; then
      words[i + 1]=$work/${words[i + 1]}
      out=${words[i + 1]}
    fi
  done
  n=$((n + 1))
  echo "== README command $n: ${cmd}"
  if ! "${words[@]}" >"$work/stdout_$n" 2>"$work/stderr_$n"; then
    echo "README command failed (exit $?): $cmd" >&2
    tail -20 "$work/stderr_$n" >&2
    exit 1
  fi
  if [ -n "$out" ]; then
    found=$(find "$out" -name summary.json | head -1)
    [ -n "$found" ] || { echo "README command wrote no summary.json under $out: $cmd" >&2; exit 1; }
  fi
done
echo "all $n README commands ran"
