#!/usr/bin/env bash
# A memory limit that leaves no room for a thread (every thread stack of 16 GB
# against an address space of 8 GB) ends ste_fit with exit 71 and a message
# that names the limit: no abort ("terminate called"), no "internal error".
# Skipped (77) in a sanitizer build, whose shadow memory no such limit allows.
# Args: <ste_fit> <data dir> <work dir>
set -u
fit=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
if "$fit" --version | grep -q "sanitizers (address, undefined): on"; then
  echo "resource_limit_test: skipped in a sanitizer build"
  exit 77
fi
(
  ulimit -s 16000000 && ulimit -v 8000000 || exit 77
  exec "$fit" "$data/examples/B744_7c4779_202007220528_climb.csv" --chains 4 --warmup 100 --draws 100 -q \
    --out "$work/out"
) >"$work/stdout" 2>"$work/stderr"
rc=$?
[ $rc -eq 77 ] && { echo "resource_limit_test: cannot set the limits here"; exit 77; }
fail() { echo "resource_limit_test: $*" >&2; cat "$work/stderr" >&2; exit 1; }
[ $rc -eq 71 ] || fail "exit $rc, expected 71"
grep -q "the system refused a thread" "$work/stderr" || fail "no message naming the cause"
grep -q -E "terminate called|internal error" "$work/stderr" && fail "an abort or an internal error"
[ -e "$work/out" ] && fail "a failed first run left its output directory"
echo "resource_limit_test: ok"
