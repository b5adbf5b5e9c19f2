#!/usr/bin/env bash
# ste_fit --export-openap DIR writes DIR/<type>.yml in OpenAP's drag-polar layout
# (aircraft, clean: cd0, k, e) carrying the fitted values of drag_polar_table.json,
# with their source and sd as comments; parsed with PyYAML where /usr/bin/python3
# has it, else line by line. An export inside --out is one of the run's outputs: a
# later run without it removes it.
#   openap_export_test.sh <ste_sim> <ste_fit> <work dir>
set -uo pipefail
sim=$1 fit=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

"$sim" --type B738 --flights 1 --seed 6 --out "$work/sim" >/dev/null 2>&1 || fail "ste_sim"
"$fit" -q --map-only "$work/sim" --out "$work/fit" --export-openap "$work/fit/openap" 2>"$work/e1" ||
  fail "ste_fit --export-openap: $(cat "$work/e1")"
yml="$work/fit/openap/b738.yml"
[ -s "$yml" ] || fail "no b738.yml: $(ls -R "$work/fit")"
"$py" - "$yml" "$work/fit/drag_polar_table.json" <<'PY' || fail "b738.yml content"
import json, re, sys
path, table = sys.argv[1], sys.argv[2]
text = open(path).read()
try:
    import yaml
    y = yaml.safe_load(text)
    how = "yaml"
except ImportError:  # line-based: "key: value", two-space nesting, '#' comments
    y, section = {}, None
    for line in text.splitlines():
        body = line.split("#", 1)[0].rstrip()
        if not body.strip():
            continue
        key, _, value = body.strip().partition(":")
        value = value.strip()
        if line.startswith("  "):
            y[section][key] = float(value)
        elif value:
            y[key] = value
        else:
            section = key
            y[section] = {}
    how = "lines"
assert set(y) == {"aircraft", "clean"}, y
assert y["aircraft"] == "Boeing 737-800", y["aircraft"]
row = [r for r in json.load(open(table))["rows"] if r["typecode"] == "B738"][0]
for key, fitted in (("cd0", row["cd0"]["clean"]), ("k", row["k"]), ("e", row["e"])):
    v = y["clean"][key]
    assert isinstance(v, float), (key, v)
    assert abs(v - fitted) <= 5e-7, (key, v, fitted)
for key in ("cd0", "k", "e"):
    assert re.search(r"^  %s: +[0-9.]+ +# MAP, Laplace, (sd [0-9.e-]+|sd not available)$" % key, text, re.M), key
print("parsed by", how)
PY
# A later run into the same --out without the export removes it.
"$fit" -q --map-only "$work/sim" --out "$work/fit" 2>"$work/e2" || fail "second ste_fit: $(cat "$work/e2")"
[ ! -e "$yml" ] || fail "the earlier run's export was left"
echo "ok"
