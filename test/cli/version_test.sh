#!/usr/bin/env bash
# --version on every tool: exit 0, "<tool> <version>" first, then the commit and
# the build options, with the values CMake configured (passed in by ctest).
#   version_test.sh <version> <build type> <native ON|OFF> <sanitize ON|OFF> <openmp TRUE|FALSE> <source-dir> <tool>...
# In a git checkout the commit line is `git describe --always --dirty`'s commit (what configure saw).
set -uo pipefail
version=$1 build_type=$2 native=$3 sanitize=$4 openmp=$5 src=$6
shift 6
head_commit=$(git -C "$src" rev-parse --short=7 HEAD 2>/dev/null || true)
fail() { echo "FAIL: $*"; exit 1; }
onoff() { case "$1" in ON|on|TRUE|true|1|YES|yes) echo on ;; *) echo off ;; esac; }
native=$(onoff "$native") sanitize=$(onoff "$sanitize") openmp=$(onoff "$openmp")
# Each expected line is looked up in the output as text (here-strings: no pipe
# whose early close could fail the check under load); a miss prints what was there.
has_line() { grep -qx -- "$2" <<<"$1" || fail "$name: no line '$2' in: $(tr '\n' '|' <<<"$1")"; }
for tool in "$@"; do
  name=$(basename "$tool")
  out=$("$tool" --version 2>&1) || fail "$name --version: exit $?"
  echo "$out"
  first=${out%%$'\n'*}
  [ "$first" = "$name $version" ] || fail "$name: first line '$first'"
  grep -Eq "^commit: [^ ]+$" <<<"$out" || fail "$name: no commit line"
  has_line "$out" "build type: $build_type"
  has_line "$out" "native arch (-march=native): $native"
  has_line "$out" "sanitizers (address, undefined): $sanitize"
  has_line "$out" "OpenMP: $openmp"
  grep -q "^flags: " <<<"$out" || fail "$name: no flags line"
  if [ -n "$head_commit" ]; then  # inside a checkout configure found a commit (HEAD may have moved since)
    commit=$(sed -n 's/^commit: //p' <<<"$out")
    [ "$commit" != unknown ] || fail "$name: commit unknown inside a git checkout"
  fi
done
echo "ok"
