#!/usr/bin/env bash
# SIGINT during sampling: ste_fit exits 130, summary.json is written and says
# interrupted, the draws so far are saved, every chain cut to the same length
# (what summary.json's draws_per_chain and each config JSON's num_samples say,
# and stderr tells), and no temporary file is left.
# Args: <ste_fit> <data dir> <work dir>
set -u
fit=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$fit" "$data/examples/B738_3964e2_202110071202_climb.csv" --out "$work/out" --warmup 2000 --draws 100000 \
  --chains 2 --sampler-threads 2 -q 2>"$work/stderr" &
pid=$!
# Interrupt while sampling runs (the MAP takes under a second, a few seconds
# in a sanitizer build; the sampling far longer).
sleep 10
kill -INT "$pid"
wait "$pid"
rc=$?
fail() { echo "interrupt_test: $*" >&2; cat "$work/stderr" >&2; exit 1; }
[ "$rc" -eq 130 ] || fail "exit code $rc, expected 130"
[ -s "$work/out/summary.json" ] || fail "no summary.json"
grep -q '"interrupted": true' "$work/out/summary.json" || fail "summary.json not marked interrupted"
[ -s "$work/out/draws_1.csv" ] || fail "no draws_1.csv"
if ls "$work/out" | grep -q '\.tmp\.'; then fail "temporary files left: $(ls "$work/out")"; fi
grep -q "interrupted" "$work/stderr" || fail "no message on stderr"
grep -q "every chain cut to the [0-9]* draws all chains completed" "$work/stderr" || fail "no word on the cut"
python3 - "$work/out" <<'PY' || fail "chains of different lengths, or summary.json/config JSON disagree"
import json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
p = s["posterior"]
assert p["interrupted"] is True, p["interrupted"]
n = p["draws_per_chain"]
done = p["draws_completed_per_chain"]
assert len(done) == 2 and min(done) == n, (done, n)
for c in (1, 2):
    rows = [l for l in open(os.path.join(d, f"draws_{c}.csv")) if l.strip() and not l.startswith("#")]
    assert len(rows) - 1 == n, (c, len(rows) - 1, n)
    cfg = json.load(open(os.path.join(d, f"draws_{c}_config.json")))
    assert cfg["method"]["sample"]["num_samples"] == n, cfg["method"]["sample"]
PY
echo "interrupt_test: ok"
