#!/usr/bin/env bash
# The layers of the library, bottom to top; a folder of src/ or include/ste/
# includes headers of its own layer and of layers below it only, and fit and
# sim (one layer) not each other. Layers:
#   0 physics diagnostics | 1 internal io trajectory | 2 mcmc | 3 aircraft model
#   4 fit sim | 5 gap | 6 plots | 7 services | 8 cli
# (ste/units.h and ste/build_info.h are for everyone.)
#   layers_test.sh <source-dir>
set -uo pipefail
root=$1
declare -A rank=([physics]=0 [diagnostics]=0 [internal]=1 [io]=1 [trajectory]=1 [mcmc]=2 [aircraft]=3 [model]=3
                 [fit]=4 [sim]=4 [gap]=5 [plots]=6 [services]=7 [cli]=8)
status=0
for from in "${!rank[@]}"; do
  for dir in "$root/include/ste/$from" "$root/src/$from"; do
    [ -d "$dir" ] || continue
    while IFS=: read -r file line text; do
      to=$(sed -E 's/.*#include "(ste\/)?([a-z_]+)\/.*/\2/' <<<"$text")
      [ -n "${rank[$to]+x}" ] || continue
      if [ "${rank[$to]}" -gt "${rank[$from]}" ] || { [ "${rank[$to]}" -eq 4 ] && [ "$from" != "$to" ] && [ "${rank[$from]}" -eq 4 ]; }; then
        echo "FAIL: ${file#$root/}:$line: $from (layer ${rank[$from]}) includes $to (layer ${rank[$to]})"
        status=1
      fi
    done < <(grep -rnE '#include "(ste/)?[a-z_]+/' "$dir")
  done
done
[ $status -eq 0 ] && echo "ok: every include follows the layers"
exit $status
