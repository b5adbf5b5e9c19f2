#!/usr/bin/env bash
# The whole-or-nothing promise of --out under faults and concurrency:
#  - a full file system (an LD_PRELOAD shim failing writes after N bytes, at
#    several N) and a failing rename: exit 73, a message naming the path and
#    the cause, and the earlier run's set exactly as it was (same files, same
#    bytes, no staging directory left), for ste_fit, ste_sim and ste_gap;
#  - a run killed with SIGKILL mid-sampling: the earlier set unchanged, and the
#    next run completes and leaves no staging directory;
#  - two runs into one --out: the second is refused at once (exit 73) while the
#    first holds it, and the first's set is complete and its own.
# Args: <ste_fit> <ste_sim> <ste_gap> <shim.so> <data dir> <work dir>
set -u
fit=$1 sim=$2 gap=$3 shim=$4 data=$5 work=$6
rm -rf "$work" && mkdir -p "$work"
flight="$data/examples/B744_7c4779_202007220528_climb.csv"
# Under AddressSanitizer the shim is preloaded ahead of the sanitizer runtime.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"
status=0
fail() { echo "output_fault_test: $*" >&2; status=1; }

# A listing with checksums of every file under a directory (hidden ones included).
snapshot() { (cd "$1" && find . -type f | LC_ALL=C sort | xargs -r sha256sum); }
no_staging() { ! find "$1" -name '.ste_staging.*' | grep -q .; }

# Runs a faulty command and checks: exit 73, the message, the set unchanged.
# Args: <label> <out dir> <env assignment> <command...>
check_fault() {
  local label=$1 out=$2 fault=$3
  shift 3
  local before after rc
  before=$(snapshot "$out")
  env LD_PRELOAD="$shim" "$fault" "$@" >/dev/null 2>"$work/err"
  rc=$?
  [ $rc -eq 73 ] || fail "$label: exit $rc, expected 73 ($(head -c 300 "$work/err"))"
  grep -q "$(basename "$out")" "$work/err" || fail "$label: the message does not name the output path: $(head -c 300 "$work/err")"
  grep -q -E "No space left on device|Input/output error" "$work/err" ||
    fail "$label: the message does not give the cause: $(head -c 300 "$work/err")"
  grep -q "\.ste_staging\." "$work/err" && fail "$label: the message shows the staging path: $(head -c 300 "$work/err")"
  grep -q "internal error" "$work/err" && fail "$label: internal error: $(head -c 300 "$work/err")"
  after=$(snapshot "$out")
  [ "$before" == "$after" ] || fail "$label: the earlier set changed: $(diff <(echo "$before") <(echo "$after") | head -5)"
  no_staging "$out" || fail "$label: a staging directory was left behind"
}

# ste_fit: an earlier complete run, then faults at several points of the output stage.
fit_args=("$flight" --warmup 100 --draws 100 -q --plots)
"$fit" "${fit_args[@]}" --chains 2 --seed 3 --out "$work/fit" >/dev/null 2>&1 || fail "ste_fit: the earlier run failed"
total=$(cat "$work"/fit/*.csv "$work"/fit/*.json | wc -c)
for n in 0 5000 60000 $((total - 2000)); do
  check_fault "ste_fit, disk full after $n bytes" "$work/fit" STE_FAULT_WRITE_BYTES=$n "$fit" "${fit_args[@]}" \
    --chains 3 --seed 3 --out "$work/fit"
done
check_fault "ste_fit, rename fails" "$work/fit" STE_FAULT_RENAME=1 "$fit" "${fit_args[@]}" --seed 3 --out "$work/fit"
# A first run that fails leaves no directory.
env LD_PRELOAD="$shim" STE_FAULT_WRITE_BYTES=0 "$fit" "${fit_args[@]}" --seed 3 --out "$work/fit_new" >/dev/null 2>&1
[ -e "$work/fit_new" ] && fail "ste_fit: a failed first run left $work/fit_new"

# ste_sim.
"$sim" --type A320 --flights 3 --seed 5 --out "$work/sim" >/dev/null 2>&1 || fail "ste_sim: the earlier run failed"
for n in 0 20000; do
  check_fault "ste_sim, disk full after $n bytes" "$work/sim" STE_FAULT_WRITE_BYTES=$n "$sim" --type A320 \
    --flights 4 --seed 6 --out "$work/sim"
done

# ste_gap (one flight, a short diagnosis).
gap_args=("$work/sim/A320_sim5_0.csv" --out "$work/gap" -q)
"$gap" "${gap_args[@]}" >/dev/null 2>&1 || fail "ste_gap: the earlier run failed"
check_fault "ste_gap, disk full" "$work/gap" STE_FAULT_WRITE_BYTES=100 "$gap" "${gap_args[@]}"

# SIGKILL mid-sampling: the earlier set unchanged; the next run completes.
long_args=("$data/examples/B738_3964e2_202110071202_climb.csv" --chains 2 --warmup 2000 --draws 100000 --seed 4 -q)
before=$(snapshot "$work/fit")
"$fit" "${long_args[@]}" --out "$work/fit" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do find "$work/fit" -maxdepth 1 -name '.ste_staging.*' | grep -q . && break; sleep 0.1; done
sleep 1
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
[ "$before" == "$(snapshot "$work/fit")" ] || fail "SIGKILL: the earlier set changed"
"$fit" "${fit_args[@]}" --seed 3 --out "$work/fit" >/dev/null 2>&1 || fail "SIGKILL: the next run failed"
no_staging "$work/fit" || fail "SIGKILL: the killed run's staging directory is still there after the next run"

# Two runs into one directory.
"$fit" "${long_args[@]}" --out "$work/fit" >/dev/null 2>"$work/first.err" &
pid=$!
for _ in $(seq 100); do find "$work/fit" -maxdepth 1 -name '.ste_staging.*' | grep -q . && break; sleep 0.1; done
"$fit" "${fit_args[@]}" --seed 99 --out "$work/fit" >/dev/null 2>"$work/second.err"
rc=$?
[ $rc -eq 73 ] || fail "concurrent: the second run exited $rc, expected 73"
grep -q "another run" "$work/second.err" || fail "concurrent: no message: $(head -c 300 "$work/second.err")"
# The first run, interrupted, writes its set (marked interrupted) and exits 130.
sleep 1
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] || fail "concurrent: the first run exited $rc, expected 130: $(head -c 300 "$work/first.err")"
grep -q '"seed": 4' "$work/fit/summary.json" || fail "concurrent: summary.json is not the first run's"
grep -q '"interrupted": true' "$work/fit/summary.json" || fail "concurrent: summary.json is not the interrupted run's"
grep -q -- '--seed 99' "$work/fit/summary.json" && fail "concurrent: the second run's summary is in the set"
n=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['posterior']['draws_per_chain'])" "$work/fit/summary.json")
[ "$(grep -vc '^#' "$work/fit/draws_2.csv")" -eq $((n + 1)) ] || fail "concurrent: draws_2.csv is not the first run's"
[ -e "$work/fit/draws_3.csv" ] && fail "concurrent: a stale draws_3.csv"
no_staging "$work/fit" || fail "concurrent: a staging directory was left behind"

[ $status -eq 0 ] && echo "output_fault_test: ok"
exit $status
