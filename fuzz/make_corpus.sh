#!/usr/bin/env bash
# Seed corpora for the fuzz targets from the bundled data: small chunks (header + a few
# rows) of data/examples/*.csv, dialect variants, and a few manifests.
#   fuzz/make_corpus.sh <out-dir>     -> <out-dir>/{trajectory_csv,preprocess,manifest,report_writers}/
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: make_corpus.sh <out-dir>}
mkdir -p "$out/trajectory_csv" "$out/preprocess" "$out/manifest" "$out/report_writers"
i=0
for f in "$root"/data/examples/*.csv; do
  base=$(basename "$f" .csv)
  header=$(head -n 1 "$f")
  for rows in 3 12 40; do
    for start in 2 100; do
      chunk="$out/trajectory_csv/${base}_${start}_${rows}.csv"
      { echo "$header"; sed -n "${start},$((start + rows - 1))p" "$f"; } > "$chunk"
    done
  done
  # Dialects: semicolons with decimal commas, CRLF + BOM, epoch seconds.
  { echo "$header"; sed -n 2,13p "$f"; } | tr ',.' ';,' > "$out/trajectory_csv/${base}_semicolon.csv"
  { printf '\xEF\xBB\xBF'; { echo "$header"; sed -n 2,13p "$f"; } | sed 's/$/\r/'; } \
    > "$out/trajectory_csv/${base}_bom_crlf.csv"
  i=$((i + 1))
done
# Preprocess seeds: whole climbs decimated to about 60 rows (they cross the low fuzz window).
for f in "$root"/data/examples/*.csv; do
  base=$(basename "$f" .csv)
  awk 'NR == 1 || (NR % 5 == 0 && NR <= 300)' "$f" > "$out/preprocess/${base}_every5.csv"
  sed -n 1,40p "$f" > "$out/preprocess/${base}_head40.csv"
done
cp "$out"/trajectory_csv/*_3.csv "$out/preprocess/" 2>/dev/null || true
# Manifests referring to the scratch files the target creates (a.csv, sub/b.csv).
printf 'file,typecode\na.csv,A319\nsub/b.csv,B738\n' > "$out/manifest/two.csv"
printf 'typecode;file;note\nA320;"sub/b.csv";"x, y"\n\n' > "$out/manifest/semicolon.csv"
printf '\xEF\xBB\xBFfile\r\na.csv\r\nmissing.csv\r\n' > "$out/manifest/missing.csv"
printf 'file,typecode\n,A319\n' > "$out/manifest/empty_cell.csv"
printf 'path\na.csv\n' > "$out/manifest/no_file_column.csv"
# Report writers: NUL-separated texts (a typecode, file names, notes), some not UTF-8.
printf 'A320\0data/A320_sim1_0.csv\0wind: note\0' > "$out/report_writers/plain"
printf 'B7\xff44\0fl\xc3\x28ight.csv\0\xed\xa0\x80 surrogate\0\xf4\x90\x80\x80 beyond\0"quoted, cell"\n' \
  > "$out/report_writers/invalid_utf8"
printf '\xe2\x82\xac\0\xf0\x9f\x9b\xab\0|md|table|\0<b>\0' > "$out/report_writers/valid_multibyte"
count() { find "$1" -type f | wc -l; }
echo "corpus: $(count "$out/trajectory_csv") trajectory, $(count "$out/preprocess") preprocess, $(count "$out/manifest") manifest, $(count "$out/report_writers") report-writer seeds in $out"
