#!/usr/bin/env bash
# Every JSON file the tools write starts with an integer schema_version (1);
# summary.json of the bundled example (MAP and posterior) and gap.json validate
# against docs/schemas/*.schema.json with Debian's python3-jsonschema, and the
# schemas reject a file without its required keys.
#   json_schema_test.sh <bin-dir> <source-dir> <scratch-dir>
set -uo pipefail
bin=$1 src=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3
$py -c "import jsonschema" 2>/dev/null || { echo "SKIP: python3-jsonschema not installed (scripts/install_deps.sh)"; exit 77; }
ex="$src/data/examples/B744_7c4779_202007220528_climb.csv"

"$bin/ste_fit" -q "$ex" --chains 2 --warmup 200 --draws 200 --out "$dir/fit" || fail "ste_fit"
"$bin/ste_fit" -q "$ex" --map-only --out "$dir/map" || fail "ste_fit --map-only"
"$bin/ste_gap" -q --effects bank,derate --out "$dir/gap" "$ex" || fail "ste_gap"
"$bin/ste_sim" -q --type A320 --flights 1 --seed 2 --out "$dir/sim" || fail "ste_sim"
"$bin/ste_logdensity" -q --export "$dir/ld" "$ex" || fail "ste_logdensity"

$py - "$src/docs/schemas" "$dir" <<'PY' || fail "schema check"
import json, sys, os, copy
import jsonschema
schemas, d = sys.argv[1], sys.argv[2]
def load(p):
    return json.load(open(p))
def first_key(p):
    pairs = json.load(open(p), object_pairs_hook=lambda kv: kv)
    return pairs[0]
files = ["fit/summary.json", "map/summary.json", "fit/drag_polar_table.json", "gap/gap.json", "sim/truth.json",
         "ld/model.json", "ld/points.json", "ld/logdensity.json"]
for f in files:
    k, v = first_key(os.path.join(d, f))
    assert k == "schema_version" and v == 1 and isinstance(v, int), (f, k, v)
summary = load(os.path.join(schemas, "summary.schema.json"))
gap = load(os.path.join(schemas, "gap.schema.json"))
for schema in (summary, gap):
    jsonschema.Draft202012Validator.check_schema(schema)
for f, schema in (("fit/summary.json", summary), ("map/summary.json", summary), ("gap/gap.json", gap)):
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(load(os.path.join(d, f))), key=str)
    assert not errors, (f, [e.message for e in errors[:5]])
assert "posterior" in load(os.path.join(d, "fit/summary.json"))
# The schemas hold: a file without a required key, or with a wrong type, fails.
s = load(os.path.join(d, "fit/summary.json"))
for broken in ({k: v for k, v in s.items() if k != "schema_version"}, dict(s, steps_used="many"),
               dict(s, flights=[{k: v for k, v in s["flights"][0].items() if k != "name"}])):
    assert list(jsonschema.Draft202012Validator(summary).iter_errors(broken)), "accepted a broken summary"
# Findings: coded, in the order of the warnings, one per warning; an unknown code fails.
for f in ("fit/summary.json", "map/summary.json"):
    t = load(os.path.join(d, f))
    assert t["warnings"] == [x["message"] for x in t["findings"]], f
assert s["findings"], "the bundled example's fit has findings (its thrust level is uncalibrated)"
bad = copy.deepcopy(s); bad["findings"][0]["code"] = "something_else"
assert list(jsonschema.Draft202012Validator(summary).iter_errors(bad)), "accepted an unknown finding code"
g = load(os.path.join(d, "gap/gap.json"))
g2 = copy.deepcopy(g); del g2["gap"]["before"]
assert list(jsonschema.Draft202012Validator(gap).iter_errors(g2)), "accepted a broken gap.json"
PY
echo "ok"
