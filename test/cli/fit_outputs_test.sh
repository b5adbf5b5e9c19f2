#!/usr/bin/env bash
# What ste_fit writes for the bundled example: one name per flight in stdout,
# summary.json, steps.csv and the draws; steps.csv's timestamp is the flight's
# start plus time_s in ISO 8601 UTC; units follow the numbers they belong to;
# the drag-polar table says why its row is not a polar to trust, and a MAP that
# did not converge (unsampled) gives a row without numbers, marked failed.
#   fit_outputs_test.sh <ste_fit> <data-dir> <scratch-dir>
set -uo pipefail
fit=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
ex="$data/examples/B744_7c4779_202007220528_climb.csv"
"$fit" "$ex" --chains 2 --warmup 200 --draws 200 --out "$dir/out" >"$dir/stdout" 2>"$dir/stderr" || fail "ste_fit: $(cat "$dir/stderr")"
cat "$dir/stdout"
/usr/bin/python3 - "$dir/out" "$dir/stdout" <<'PY' || fail "outputs"
import csv, json, re, sys, datetime
out, stdout = sys.argv[1], open(sys.argv[2]).read()
s = json.load(open(f"{out}/summary.json"))
f = s["flights"][0]
name = "B744_7c4779_202007220528_climb"
assert f["name"] == name and f["index"] == 1, f
# stdout: the MAP and the posterior mass lines use the name; "kg" follows the masses, not the ESS.
assert re.search(rf"^  mass {name} = \d+ \+- \d+ kg$", stdout, re.M), "MAP mass line"
m = re.search(rf"^    mass {name} = \d+ \+- \d+ kg  \[\d+, \d+\] kg  R-hat [0-9.]+, ESS \d+$", stdout, re.M)
assert m, "posterior mass line"
assert not re.search(r"ESS \d+ kg", stdout), "unit after the ESS"
# One statement about e: never both "do not identify e" and "e is constrained".
assert not ("do not identify e" in stdout and "e is constrained" in stdout), "contradictory statements on e"
# steps.csv: flight = the name; timestamp = start + time_s.
rows = list(csv.DictReader(open(f"{out}/steps.csv")))
assert rows and all(r["flight"] == name for r in rows), rows[0]
start = datetime.datetime.fromtimestamp(f["start_epoch_s"], datetime.timezone.utc)
assert f["start_timestamp"] == start.strftime("%Y-%m-%dT%H:%M:%S.") + f"{start.microsecond // 1000:03d}Z", f["start_timestamp"]
hdr = open(f"{out}/steps.csv").readline().strip().split(",")
assert hdr.index("timestamp") == hdr.index("time_s") + 1, hdr
for r in rows:
    t = datetime.datetime.strptime(r["timestamp"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(tzinfo=datetime.timezone.utc)
    assert abs((t - start).total_seconds() - float(r["time_s"])) < 2e-3, (r["timestamp"], r["time_s"])
# The draws carry the name of flight 1 (mass_flight.1).
draws = open(f"{out}/draws_1.csv").read()
assert f"# flight.1 = {name}\n" in draws, "draws: no flight name"
header = next(l for l in draws.splitlines() if l.startswith("lp__"))
assert "mass_flight.1" in header.split(","), header
# Drag-polar table: a warning column; one flight is "few flights".
t = list(csv.DictReader(open(f"{out}/drag_polar_table.csv")))
assert len(t) == 1 and "warning" in t[0], t
assert "few flights" in t[0]["warning"], t[0]["warning"]
j = json.load(open(f"{out}/drag_polar_table.json"))
assert j["rows"][0]["warning"] == t[0]["warning"], j
PY
# A MAP stopped after one iteration, unsampled: exit 70, a "failed" row without numbers in every table.
"$fit" "$ex" --max-iterations 1 --global-start never --map-only -q --out "$dir/failed" 2>"$dir/stderr_failed"
rc=$?
[ $rc -eq 70 ] || fail "a MAP that did not converge: exit $rc, expected 70"
/usr/bin/python3 - "$dir/failed" <<'PY' || fail "failed-fit outputs"
import csv, json, sys
out = sys.argv[1]
assert json.load(open(f"{out}/summary.json"))["map"]["converged"] is False
t = list(csv.DictReader(open(f"{out}/drag_polar_table.csv")))
assert len(t) == 1 and t[0]["source"] == "failed", t
assert all(t[0][c] == "" for c in ("cd0_clean", "k", "e", "cd0_sd")), t[0]
assert "MAP not converged" in t[0]["warning"], t[0]["warning"]
j = json.load(open(f"{out}/drag_polar_table.json"))["rows"][0]
assert j["source"] == "failed" and j["cd0"]["clean"] is None and j["e"] is None, j
cmp = list(csv.DictReader(open(f"{out}/drag_polar_comparison.csv")))
assert cmp and all(r["fitted"] == "" and r["diff"] == "" for r in cmp), cmp[0]
md = open(f"{out}/drag_polar_report.md").read()
assert "fit failed: no polar" in md and "nan" not in md, md
PY
# The same MAP, then sampled from there: exit 70 (not 78), summary.json written with the
# posterior, and the table's row (from the draws) says the MAP did not converge.
"$fit" "$ex" --max-iterations 1 --global-start never --chains 2 --warmup 100 --draws 100 -q \
  --out "$dir/failed_sampled" 2>"$dir/stderr_failed_sampled"
rc=$?
[ $rc -eq 70 ] || fail "a MAP that did not converge, then sampled: exit $rc, expected 70"
/usr/bin/python3 - "$dir/failed_sampled" <<'PY' || fail "failed-then-sampled outputs"
import csv, json, sys
out = sys.argv[1]
s = json.load(open(f"{out}/summary.json"))
assert s["map"]["converged"] is False and s["posterior"]["draws_per_chain"] == 100, s["posterior"]
t = list(csv.DictReader(open(f"{out}/drag_polar_table.csv")))
assert t[0]["source"] == "posterior" and "MAP not converged" in t[0]["warning"], t[0]
PY
echo "ok"
