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
for tool in "$@"; do
  name=$(basename "$tool")
  out=$("$tool" --version 2>&1) || fail "$name --version: exit $?"
  echo "$out"
  [ "$(echo "$out" | head -1)" = "$name $version" ] || fail "$name: first line '$(echo "$out" | head -1)'"
  echo "$out" | grep -Eq "^commit: [^ ]+$" || fail "$name: no commit line"
  echo "$out" | grep -qx "build type: $build_type" || fail "$name: build type"
  echo "$out" | grep -qx "native arch (-march=native): $(onoff "$native")" || fail "$name: native arch"
  echo "$out" | grep -qx "sanitizers (address, undefined): $(onoff "$sanitize")" || fail "$name: sanitizers"
  echo "$out" | grep -qx "OpenMP: $(onoff "$openmp")" || fail "$name: OpenMP"
  echo "$out" | grep -q "^flags: " || fail "$name: no flags line"
  if [ -n "$head_commit" ]; then  # inside a checkout configure found a commit (HEAD may have moved since)
    commit=$(echo "$out" | sed -n 's/^commit: //p')
    [ "$commit" != unknown ] || fail "$name: commit unknown inside a git checkout"
  fi
done
echo "ok"
