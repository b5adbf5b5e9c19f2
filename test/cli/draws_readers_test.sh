#!/usr/bin/env bash
# The draws of ste_fit as other tools read them. One fit (setup) is shared:
#   setup      simulate a B738 climb, fit it with 2 chains into <work>/fit
#   layout     plain parser: every draws_<c>.csv has draws_<c>_config.json beside it in
#              CmdStan's layout (method sample, num_samples = the CSV's rows, the CSV's own
#              name as output file, id = c), equal chain lengths, lp__ first
#   cmdstanpy  cmdstanpy.from_csv reads all chains from one CSV and from the directory
#   arviz      arviz.from_cmdstan reads the CSVs (chain x draw = 2 x draws)
# cmdstanpy and arviz exit 77 (skipped) when the module cannot be imported by $STE_PYTHON
# (default python3).
#   draws_readers_test.sh <mode> <ste_sim> <ste_fit> <work dir>
set -uo pipefail
mode=$1 sim=$2 fit=$3 work=$4
py=${STE_PYTHON:-python3}
draws=120
fail() { echo "FAIL: $*"; exit 1; }

case "$mode" in
setup)
  rm -rf "$work" && mkdir -p "$work"
  "$sim" --type B738 --flights 1 --seed 5 --out "$work/sim" >/dev/null 2>"$work/sim.err" ||
    fail "ste_sim: $(cat "$work/sim.err")"
  "$fit" -q "$work/sim" --out "$work/fit" --chains 2 --warmup 150 --draws $draws --seed 3 2>"$work/fit.err" ||
    fail "ste_fit: $(cat "$work/fit.err")"
  ;;
layout)
  python3 - "$work/fit" $draws <<'PY' || fail "layout"
import csv, json, os, sys
d, draws = sys.argv[1], int(sys.argv[2])
for c in (1, 2):
    name = f"draws_{c}.csv"
    cfg = json.load(open(os.path.join(d, f"draws_{c}_config.json")))
    rows = [l for l in open(os.path.join(d, name)) if l.strip() and not l.startswith("#")]
    header, body = rows[0].strip().split(","), rows[1:]
    assert header[0] == "lp__" and {"cd0", "e", "k"} <= set(header), header
    assert all(len(r.split(",")) == len(header) for r in body)
    assert len(body) == draws, (name, len(body))
    m = cfg["method"]
    assert m["value"] == "sample", m
    s = m["sample"]
    assert s["num_samples"] == len(body) and s["num_chains"] == 1 and s["thin"] == 1, s
    assert s["algorithm"]["value"] == "hmc" and s["algorithm"]["hmc"]["engine"]["value"] == "nuts", s
    assert cfg["id"] == c and cfg["output"]["file"] == name, cfg
    assert all(isinstance(cfg[k], str) for k in ("stan_major_version", "stan_minor_version", "stan_patch_version"))
    assert cfg["model_name"] == "ste_B738", cfg["model_name"]
    comments = {l.split("=")[0].strip("# ").strip(): l.split("=", 1)[1].strip()
                for l in open(os.path.join(d, name)) if l.startswith("#") and "=" in l}
    assert comments["file"] == name and comments["num_samples"] == str(len(body)), comments
PY
  ;;
cmdstanpy)
  "$py" -c "import cmdstanpy" 2>/dev/null || { echo "cmdstanpy not importable by $py: skipped"; exit 77; }
  "$py" - "$work/fit" $draws <<'PY' || fail "cmdstanpy"
import os, sys, warnings
import cmdstanpy
d, draws = sys.argv[1], int(sys.argv[2])
warnings.simplefilter("ignore", DeprecationWarning)
for path in (os.path.join(d, "draws_1.csv"), d):
    f = cmdstanpy.from_csv(path)
    assert f.chains == 2 and f.chain_ids == [1, 2], (path, f.chains, f.chain_ids)
    x = f.draws()
    assert x.shape[0] == draws and x.shape[1] == 2, x.shape
    cd0 = f.stan_variable("cd0")
    assert cd0.shape == (2 * draws,) and (cd0 > 0).all(), cd0.shape
    assert f.num_draws_sampling == draws
    assert f.divergences.shape == (2,)
print("cmdstanpy", cmdstanpy.__version__, "ok")
PY
  ;;
arviz)
  "$py" -c "import arviz" 2>/dev/null || { echo "arviz not importable by $py: skipped"; exit 77; }
  "$py" - "$work/fit" $draws <<'PY' || fail "arviz"
import glob, os, sys, warnings
warnings.simplefilter("ignore")
import arviz
d, draws = sys.argv[1], int(sys.argv[2])
idata = arviz.from_cmdstan(sorted(glob.glob(os.path.join(d, "draws_*.csv"))))
p = idata.posterior
assert p.sizes["chain"] == 2 and p.sizes["draw"] == draws, dict(p.sizes)
assert {"cd0", "e", "k"} <= set(p.data_vars), list(p.data_vars)
assert "diverging" in idata.sample_stats
print("arviz", arviz.__version__, "ok")
PY
  ;;
*) fail "unknown mode $mode" ;;
esac
echo "ok"
