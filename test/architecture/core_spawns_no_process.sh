#!/usr/bin/env bash
# The core library (ste::ste) starts no other process: it references none of
# the C library's process calls, which only the plots layer (ste::plots, the
# gnuplot runs) may use. A check on the archives' undefined symbols, so that it
# holds whatever a source file includes.
#   core_spawns_no_process.sh <nm> <libste_plots.a> <core component archive>...
set -uo pipefail
nm=$1 plots=$2
shift 2
[ $# -gt 0 ] || { echo "FAIL: no core component archive given"; exit 1; }
calls='popen|system|fork|vfork|execl|execle|execlp|execv|execve|execvp|posix_spawn|posix_spawnp'
for core in "$@"; do
  found=$("$nm" -u "$core" | awk '{print $NF}' | grep -Ex "($calls)(@.*)?" | sort -u)
  if [ -n "$found" ]; then
    echo "FAIL: the core library ($core) calls $(echo $found | tr '\n' ' ')(move it to src/plots/ or an app)"
    exit 1
  fi
done
# The check itself sees such calls where they are: the plots layer runs gnuplot.
"$nm" -u "$plots" | awk '{print $NF}' | grep -Eqx "popen(@.*)?" || { echo "FAIL: nm shows no popen in $plots"; exit 1; }
echo "ok: no process calls in the $# core components"
