#!/usr/bin/env bash
# Every symbol of the library (namespace ste) that a component archive uses is
# defined in that archive or in the components below it that it names: the
# layers hold at the level of the objects, whatever a header declares. The
# build's link checks (cmake/SteHelpers.cmake) enforce the same; this test
# says which symbol breaks it, and checks itself on a wrong layering that must
# fail (a negative control).
#   component_symbols_test.sh <nm> <archive>=<allowed archive>,... ... -- <archive>=<allowed>,...
# Arguments before "--" must pass; the one after it must fail.
set -uo pipefail
nm=$1
shift
# Mangled names of ste:: symbols (_ZN3ste...; with cv-qualified or nested prefixes, _ZNK3ste...).
ste_symbols() { grep -E '^_ZN(K)?3ste' | sort -u; }
defined() { "$nm" --defined-only "$1" 2>/dev/null | awk 'NF >= 3 {print $3}' | ste_symbols; }
undefined() { "$nm" -u "$1" 2>/dev/null | awk '{print $NF}' | ste_symbols; }

# Prints the ste:: symbols <archive> uses and neither it nor its allowed archives define.
missing() {
  local spec=$1 archive=${1%%=*} allowed=${1#*=}
  local -a sources=("$archive")
  IFS=, read -r -a extra <<<"$allowed"
  [ -n "$allowed" ] && sources+=("${extra[@]}")
  comm -23 <(undefined "$archive") <(for a in "${sources[@]}"; do defined "$a"; done | sort -u)
}

status=0
negative=""
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then negative=$2; break; fi
  spec=$1
  shift
  name=$(basename "${spec%%=*}")
  out=$(missing "$spec")
  if [ -n "$out" ]; then
    echo "FAIL: $name uses symbols of a layer it does not link:"
    echo "$out" | head -20 | c++filt | sed 's/^/  /'
    status=1
  else
    echo "ok: $name"
  fi
done
if [ -z "$negative" ]; then echo "FAIL: no negative control given"; exit 1; fi
if [ -z "$(missing "$negative")" ]; then
  echo "FAIL: the negative control $(basename "${negative%%=*}") passed: the check cannot fail"
  status=1
else
  echo "ok: the negative control $(basename "${negative%%=*}") fails as it must"
fi
exit $status
