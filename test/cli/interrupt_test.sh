#!/usr/bin/env bash
# SIGINT during sampling: ste_fit exits 130, summary.json is written and says
# interrupted, the draws so far are saved, every chain cut to the same length
# (what summary.json's draws_per_chain and each config JSON's num_samples say,
# and stderr tells), and no temporary file is left. In a run over two types,
# the type after the interrupted one keeps its MAP result (found before any
# sampling): both summaries and both rows of the drag-polar table are written.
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

# Two types: the first one's sampling is interrupted; the second is written unsampled.
printf 'file\nB738_3964e2_202110071202_climb.csv\nB744_7c4779_202007220528_climb.csv\n' >"$work/manifest.csv"
cp "$data/examples/B738_3964e2_202110071202_climb.csv" "$data/examples/B744_7c4779_202007220528_climb.csv" "$work/"
"$fit" --manifest "$work/manifest.csv" --out "$work/two" --warmup 2000 --draws 100000 --chains 2 --sampler-threads 2 \
  -q 2>"$work/stderr" &
pid=$!
sleep 10
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 130 ] || fail "two types: exit code $rc, expected 130"
python3 - "$work/two" <<'PY' || fail "two types: the other type's MAP result is missing"
import csv, json, os, sys
d = sys.argv[1]
sampled = 0
for t in ("B738", "B744"):
    s = json.load(open(os.path.join(d, t, "summary.json")))
    assert s["interrupted"] is True, (t, s["interrupted"])
    assert s["map"]["converged"] is True, t
    sampled += "posterior" in s and s["posterior"] is not None
assert sampled == 1, sampled
rows = list(csv.DictReader(open(os.path.join(d, "drag_polar_table.csv"))))
assert sorted(r["typecode"] for r in rows) == ["B738", "B744"], rows
PY
grep -q "interrupted before sampling; its MAP result is written" "$work/stderr" || fail "two types: no word on the unsampled type"
echo "interrupt_test: ok"
