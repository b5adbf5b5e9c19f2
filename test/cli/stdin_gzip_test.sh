#!/usr/bin/env bash
# Trajectories from standard input ("-", named <stdin>) and from .csv.gz files:
# the same fit as from the plain file; errors name <stdin> with line and column;
# a damaged .csv.gz names the file and exits 66 (unreadable input).
#   stdin_gzip_test.sh <bin-dir> <data-dir> <scratch-dir>
set -uo pipefail
bin=$1 data=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
ex="$data/examples/B744_7c4779_202007220528_climb.csv"
fit=("$bin/ste_fit" -q --map-only)
map_of() { /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['map']['cd0'], j['map']['e'], j['steps_used'])" "$1"; }

"${fit[@]}" "$ex" --out "$dir/plain" || fail "plain file"
"${fit[@]}" - --out "$dir/stdin" <"$ex" || fail "ste_fit - < file"
[ "$(map_of "$dir/plain/summary.json")" = "$(map_of "$dir/stdin/summary.json")" ] || fail "stdin fit differs from the file's"
/usr/bin/python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['flights'][0]; assert f['file']=='<stdin>' and f['name']=='<stdin>', f" \
  "$dir/stdin/summary.json" || fail "stdin flight not named <stdin>"

# A bad cell on line 5 of standard input: <stdin>:5:1.
{ head -4 "$ex"; echo "2020-07-22 06:01:00+00:00,$(head -5 "$ex" | tail -1 | cut -d, -f2-)"; tail -n +6 "$ex"; } >"$dir/back.csv"
"${fit[@]}" - --out "$dir/bad" <"$dir/back.csv" 2>"$dir/err"
[ $? -eq 65 ] || fail "bad stdin: exit code"
grep -q "<stdin>:5:1: timestamp goes backwards" "$dir/err" || fail "bad stdin message: $(cat "$dir/err")"

gzip -c "$ex" >"$dir/flight.csv.gz"
"${fit[@]}" "$dir/flight.csv.gz" --out "$dir/gz" || fail ".csv.gz file"
[ "$(map_of "$dir/plain/summary.json")" = "$(map_of "$dir/gz/summary.json")" ] || fail ".csv.gz fit differs from the file's"
mkdir -p "$dir/only_gz" && cp "$dir/flight.csv.gz" "$dir/only_gz/"
"${fit[@]}" "$dir/only_gz" --out "$dir/gzdir" || fail "directory of .csv.gz"
/usr/bin/python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['flights']; assert len(f)==1 and f[0]['name']=='flight', f" \
  "$dir/gzdir/summary.json" || fail "directory: the .csv.gz not listed"

# Damaged: the second half cut off.
size=$(stat -c %s "$dir/flight.csv.gz")
head -c $((size / 2)) "$dir/flight.csv.gz" >"$dir/cut.csv.gz"
"${fit[@]}" "$dir/cut.csv.gz" --out "$dir/cut" 2>"$dir/err"
[ $? -eq 66 ] || fail "truncated .csv.gz: exit code"
grep -q "cut.csv.gz: damaged or truncated gzip data" "$dir/err" || fail "truncated .csv.gz message: $(cat "$dir/err")"

# ste_gap reads standard input too.
"$bin/ste_gap" -q --effects bank --out "$dir/gap" - <"$ex" || fail "ste_gap - < file"
/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['files']==['<stdin>'], j['files']" \
  "$dir/gap/gap.json" || fail "ste_gap: stdin flight not named <stdin>"
echo "ok"
