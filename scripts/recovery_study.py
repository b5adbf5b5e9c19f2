#!/usr/bin/env python3
"""Recovery study: simulate ADS-B climbs with ste_sim, fit them with ste_fit, compare with the truth.

What it does
  For each aircraft type and seed it simulates one set of climbs (``ste_sim``) with the true C_D0 of
  the paper's Table VIII (``cd0_clean`` in data/reference/paper_table_viii.csv), a
  true Oswald factor e drawn from ste_fit's default prior (Normal(0.80, 0.05) truncated to [0.6, 1.0])
  with random.Random("TYPE-SEED"),
  and ste_sim's default mass range (OEW + [0.3, 0.8] (MTOW - OEW)).  Flight i of a seed is the same
  whatever the number of flights, so the 1-flight set is the first flight of the 5-flight set: one
  simulation of max(--n-flights) flights is made and subset manifests are fitted.  Every set is fitted
  with each model (``--model paper`` and ``--model kinematic``), MAP only (``--map-only``) unless
  ``--sample`` is given (NUTS: --warmup 300 --draws 500 --chains 2, one sampler thread).

  "Effect" runs: for a few types (``--effect-types``, default A320 B738 B744 E190) the same seeds are
  simulated again with one unmodelled effect each (``--effects``, ste_sim's ``--effect`` syntax; the
  name ``none`` stands for the baseline, which is reused from the main runs), fitted as sets of
  ``--effect-n-flights`` flights (default 5 only, to keep the default study under ~15 min).

  A failed ste_sim or ste_fit (non-zero exit) is recorded (status column, failures.log with command and
  stderr) and the study goes on.  At most --jobs (default 2) processes run at a time.

How to run (from the repository root, after building ste_fit and ste_sim into build-study):
  python3 scripts/recovery_study.py                       # default: 20 types x 3 seeds x {1,5} flights
  python3 scripts/recovery_study.py --seeds 5 --sample    # more seeds, with the NUTS posterior
  python3 scripts/recovery_study.py --types A320,B744 --effects none,wind=20 --n-flights 5
  python3 scripts/recovery_study.py --results-page        # also docs/results/recovery.md, stamped
  Options: --help.  Binaries: --bin-dir (default build-study/apps, else $STE_BIN_DIR).

What it writes / prints
  OUT/runs.csv      one row per fit: type, seed, n_flights, model, effect, truth cd0/e/k, mean truth mass
                    (true mass averaged over the 3,000-10,000 ft rows, then over flights), MAP cd0/e/k,
                    cd0_sd/e_sd (Laplace), mean MAP mass, 90 % Laplace coverage flags (|est - truth| <=
                    1.645 sd), e-on-bound flag, MAP time, and with --sample the posterior mean/q05/q95,
                    q05-q95 coverage flags, rhat and ess_bulk.
  OUT/summary.md    the aggregated Markdown tables (also printed to stdout): per model x n_flights over
                    the baseline runs, and per model x effect over the effect types: bias (mean of
                    est - truth), spread (sd of est - truth), RMSE, relative bias of C_D0 and of mass [%],
                    90 % coverage of C_D0 and e, share of fits with e on a prior bound, median MAP time.
  OUT/failures.log  command, exit code and stderr of every failed run.
  OUT/runs/...      the simulated flights and each fit's summary.json.
  OUT defaults to out/study (gitignored).
  With --results-page the tables also go to docs/results/recovery.md, stamped (scripts/results_stamp.py).
"""

import argparse
import concurrent.futures as cf
import csv
import json
import math
import os
import random
import statistics
import subprocess
import sys
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import results_stamp  # noqa: E402

PAPER_TABLE = os.path.join(REPO, "data", "reference", "paper_table_viii.csv")
PAPER_TYPES = ("A319 A320 A321 A332 A333 A359 A388 B734 B737 B738 B739 B744 B748 B772 B77W B788 B789 "
               "E75L E190 E195").split()
DEFAULT_EFFECTS = "none,wind=20,temperature=10,derate=0.1,bank=25,config=0.02,fuelburn=1,lag=2"
E_MEAN, E_SD = 0.80, 0.05   # ste_fit's default prior of e: Normal(0.80, 0.05) truncated to [0.6, 1.0]
E_MIN, E_MAX = 0.6, 1.0
Z90 = 1.645                 # two-sided 90 % normal quantile
WINDOW_FT = (3000.0, 10000.0)

CSV_FIELDS = [
    "type", "seed", "n_flights", "model", "effect", "status", "exit_code",
    "truth_cd0", "truth_e", "truth_k", "truth_mass_kg",
    "est_cd0", "est_e", "est_k", "cd0_sd", "e_sd", "est_mass_kg", "mass_rel_err_pct",
    "cover90_cd0", "cover90_e", "e_on_bound", "converged", "map_s", "est_thrust_factor", "thrust_factor_sd",
    "post_cd0_mean", "post_cd0_q05", "post_cd0_q95", "post_e_mean", "post_e_q05", "post_e_q95",
    "post_mass_kg", "post_cover90_cd0", "post_cover90_e", "post_rhat_max", "post_ess_min", "sampling_s",
]


def model_args(spec):
    """ste_fit's arguments for a model spec: the simulator's physics has the thrust level f = 1, so
    every fit is told so (--thrust-calibration none) instead of taking the calibrated factor of real
    engines; NAME+f samples f with the prior log f ~ N(0, 0.1) (--thrust-factor-prior 1,0.1), whose
    recovery of the true f = 1 shows whether the free level biases the rest."""
    name, _, extra = spec.partition("+")
    if extra == "f":
        return ["--model", name, "--thrust-factor-prior", "1,0.1"]
    if extra:
        sys.exit(f"recovery_study: unknown model spec {spec} (NAME or NAME+f)")
    return ["--model", name, "--thrust-calibration", "none"]


def paper_cd0():
    with open(PAPER_TABLE, newline="") as f:
        return {r["typecode"]: float(r["cd0_clean"]) for r in csv.DictReader(f)}


def true_e(typ, seed):
    """True Oswald factor drawn from the fit's default prior, reproducible from (type, seed)."""
    rng = random.Random(f"{typ}-{seed}")
    while True:
        e = rng.gauss(E_MEAN, E_SD)
        if E_MIN <= e <= E_MAX:
            return e


def run(cmd, log_lock, failures_path):
    """Run a command; on failure append command, exit code and stderr to failures.log."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        with log_lock, open(failures_path, "a") as f:
            f.write(f"$ {' '.join(cmd)}\nexit {p.returncode}\n{p.stderr.strip()}\n\n")
    return p


def window_mean_mass(csv_path, masses):
    """Mean true mass over the rows inside the 3,000-10,000 ft window (truth masses are in row order)."""
    with open(csv_path, newline="") as f:
        alts = [float(r["altitude"]) if r["altitude"] else float("nan") for r in csv.DictReader(f)]
    sel = [m for a, m in zip(alts, masses) if WINDOW_FT[0] <= a <= WINDOW_FT[1]]
    return statistics.fmean(sel) if sel else statistics.fmean(masses)


def fnum(x):
    return float(x) if isinstance(x, (int, float)) and x is not None and math.isfinite(x) else None


def covers(est, sd, truth):
    if est is None or sd is None:
        return None
    return int(abs(est - truth) <= Z90 * sd)


def job(spec, args, lock):
    """One (type, seed, effect): simulate max(n_flights) flights, fit every subset with every model."""
    typ, seed, effect, cd0, e = spec
    n_flights = args.n_flights if effect == "none" else args.effect_n_flights
    tag = f"{typ}_s{seed}_{effect.replace('=', '').replace(',', '_')}"
    base = os.path.join(args.out, "runs", tag)
    sim_dir = os.path.join(base, "sim")
    failures = os.path.join(args.out, "failures.log")
    nmax = max(n_flights)
    cmd = [os.path.join(args.bin_dir, "ste_sim"), "--type", typ, "--flights", str(nmax), "--seed", str(seed),
           "--cd0", repr(cd0), "--e", repr(e), "--out", sim_dir,
           "--force"]  # the study owns the folder: a rerun finds its own manifests there
    if effect != "none":
        cmd += ["--effect", effect]
    common = {"type": typ, "seed": seed, "effect": effect, "truth_cd0": cd0, "truth_e": e}
    p = run(cmd, lock, failures)
    if p.returncode != 0:
        return [dict(common, n_flights=n, model=m, status="sim_failed", exit_code=p.returncode)
                for n in n_flights for m in args.models]
    with open(os.path.join(sim_dir, "truth.json")) as f:
        truth = json.load(f)
    common["truth_k"] = truth["polar"]["k"]
    flights = truth["flights"]
    flight_mass = [window_mean_mass(os.path.join(sim_dir, fl["file"]), fl["mass_kg"]) for fl in flights]
    rows = []
    for n in n_flights:
        man = os.path.join(sim_dir, f"manifest_n{n}.csv")
        with open(man, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["file", "typecode"])
            for fl in flights[:n]:
                w.writerow([fl["file"], typ])
        truth_mass = statistics.fmean(flight_mass[:n])
        for model in args.models:
            fit_dir = os.path.join(base, f"fit_{model}_n{n}")
            fcmd = [os.path.join(args.bin_dir, "ste_fit"), "--manifest", man, *model_args(model), "--out", fit_dir,
                    "-q"]
            if args.sample:
                fcmd += ["--warmup", str(args.warmup), "--draws", str(args.draws), "--chains", str(args.chains),
                         "--seed", str(seed), "--sampler-threads", "1"]
            else:
                fcmd += ["--map-only"]
            row = dict(common, n_flights=n, model=model, truth_mass_kg=truth_mass)
            fp = run(fcmd, lock, failures)
            row["exit_code"] = fp.returncode
            summ = os.path.join(fit_dir, "summary.json")
            if fp.returncode != 0 or not os.path.exists(summ):
                row["status"] = "fit_failed"
                rows.append(row)
                continue
            with open(summ) as f:
                s = json.load(f)
            row.update(extract(s, row))
            row["status"] = "ok"
            rows.append(row)
    return rows


def extract(s, row):
    mp = s["map"]
    out = {
        "est_cd0": fnum(mp.get("cd0")), "est_e": fnum(mp.get("e")), "est_k": fnum(mp.get("k")),
        "cd0_sd": fnum(mp.get("cd0_sd")), "e_sd": fnum(mp.get("e_sd")),
        "converged": int(bool(mp.get("converged"))), "map_s": fnum(s.get("timing", {}).get("map_s")),
        "est_thrust_factor": fnum(mp.get("thrust_factor")), "thrust_factor_sd": fnum(mp.get("thrust_factor_sd")),
    }
    masses = [fnum(f.get("mass_kg")) for f in s["flights"] if f.get("used", True)]
    masses = [m for m in masses if m is not None]
    if masses:
        out["est_mass_kg"] = statistics.fmean(masses)
        out["mass_rel_err_pct"] = 100.0 * (out["est_mass_kg"] / row["truth_mass_kg"] - 1.0)
    out["cover90_cd0"] = covers(out["est_cd0"], out["cd0_sd"], row["truth_cd0"])
    out["cover90_e"] = covers(out["est_e"], out["e_sd"], row["truth_e"])
    if out["est_e"] is not None:
        out["e_on_bound"] = int(min(out["est_e"] - E_MIN, E_MAX - out["est_e"]) < 1e-4)
    post = s.get("posterior")
    if post:
        pc, pe = post.get("cd0", {}), post.get("e", {})
        out.update({
            "post_cd0_mean": fnum(pc.get("mean")), "post_cd0_q05": fnum(pc.get("q05")),
            "post_cd0_q95": fnum(pc.get("q95")), "post_e_mean": fnum(pe.get("mean")),
            "post_e_q05": fnum(pe.get("q05")), "post_e_q95": fnum(pe.get("q95")),
            "sampling_s": fnum(s.get("timing", {}).get("sampling_s")),
        })
        pm = [fnum(m.get("mean")) for m in post.get("flight_mass_kg", [])]
        pm = [m for m in pm if m is not None]
        if pm:
            out["post_mass_kg"] = statistics.fmean(pm)
        for key, q05, q95, t in (("post_cover90_cd0", "post_cd0_q05", "post_cd0_q95", row["truth_cd0"]),
                                 ("post_cover90_e", "post_e_q05", "post_e_q95", row["truth_e"])):
            if out[q05] is not None and out[q95] is not None:
                out[key] = int(out[q05] <= t <= out[q95])
        diag = [post.get("cd0", {}), post.get("e", {})] + list(post.get("flight_mass_kg", []))
        rh = [fnum(d.get("rhat")) for d in diag if fnum(d.get("rhat")) is not None]
        es = [fnum(d.get("ess_bulk")) for d in diag if fnum(d.get("ess_bulk")) is not None]
        out["post_rhat_max"] = max(rh) if rh else None
        out["post_ess_min"] = min(es) if es else None
    return out


# ---------------------------------------------------------------- aggregation


def _vals(rows, f):
    return [f(r) for r in rows if f(r) is not None]


def _stats(d):
    """bias, spread, RMSE of a list of errors."""
    if not d:
        return None, None, None
    bias = statistics.fmean(d)
    sd = statistics.stdev(d) if len(d) > 1 else 0.0
    rmse = math.sqrt(statistics.fmean([x * x for x in d]))
    return bias, sd, rmse


def _fmt(x, spec):
    return "–" if x is None else format(x, spec)


def _share(rows, key):
    v = [r[key] for r in rows if r.get(key) is not None]
    return None if not v else 100.0 * sum(v) / len(v)


def map_row(label, rows):
    ok = [r for r in rows if r["status"] == "ok"]
    fail = len(rows) - len(ok)
    cb, cs, cr = _stats(_vals(ok, lambda r: r["est_cd0"] - r["truth_cd0"]))
    crel, _, _ = _stats(_vals(ok, lambda r: 100 * (r["est_cd0"] / r["truth_cd0"] - 1)))
    eb, es, er = _stats(_vals(ok, lambda r: r["est_e"] - r["truth_e"]))
    mb, ms, _ = _stats(_vals(ok, lambda r: r.get("mass_rel_err_pct")))
    t = _vals(ok, lambda r: r.get("map_s"))
    esd = _vals(ok, lambda r: r.get("e_sd"))
    return ("| " + " | ".join(label) + f" | {len(ok)}/{fail} | {_fmt(cb, '+.4f')} | {_fmt(cs, '.4f')} | "
            f"{_fmt(cr, '.4f')} | {_fmt(crel, '+.1f')} | {_fmt(eb, '+.3f')} | {_fmt(es, '.3f')} | {_fmt(er, '.3f')} | "
            f"{_fmt(_share(ok, 'e_on_bound'), '.0f')} | {_fmt(statistics.median(esd) if esd else None, '.3f')} | {_fmt(mb, '+.1f')} | {_fmt(ms, '.1f')} | "
            f"{_fmt(_share(ok, 'cover90_cd0'), '.0f')} | {_fmt(_share(ok, 'cover90_e'), '.0f')} | "
            f"{_fmt(statistics.median(t) if t else None, '.2f')} |")


MAP_HEAD = ("| ok/failed | C_D0 bias | C_D0 spread | C_D0 RMSE | C_D0 bias % | e bias | e spread | e RMSE | "
            "e on bound % | median e sd | mass bias % | mass spread % | cov90 C_D0 % | cov90 e % | median MAP s |")


def post_row(label, rows):
    ok = [r for r in rows if r["status"] == "ok" and r.get("post_cd0_mean") is not None]
    cb, cs, cr = _stats(_vals(ok, lambda r: r["post_cd0_mean"] - r["truth_cd0"]))
    eb, es, er = _stats(_vals(ok, lambda r: r["post_e_mean"] - r["truth_e"]))
    mb, ms, _ = _stats(_vals(ok, lambda r: None if r.get("post_mass_kg") is None
                             else 100 * (r["post_mass_kg"] / r["truth_mass_kg"] - 1)))
    rh = _vals(ok, lambda r: r.get("post_rhat_max"))
    ess = _vals(ok, lambda r: r.get("post_ess_min"))
    t = _vals(ok, lambda r: r.get("sampling_s"))
    return ("| " + " | ".join(label) + f" | {len(ok)} | {_fmt(cb, '+.4f')} | {_fmt(cs, '.4f')} | {_fmt(cr, '.4f')} | "
            f"{_fmt(eb, '+.3f')} | {_fmt(es, '.3f')} | {_fmt(mb, '+.1f')} | {_fmt(ms, '.1f')} | "
            f"{_fmt(_share(ok, 'post_cover90_cd0'), '.0f')} | {_fmt(_share(ok, 'post_cover90_e'), '.0f')} | "
            f"{_fmt(max(rh) if rh else None, '.3f')} | {_fmt(min(ess) if ess else None, '.0f')} | "
            f"{_fmt(statistics.median(t) if t else None, '.1f')} |")


POST_HEAD = ("| n | C_D0 bias | C_D0 spread | C_D0 RMSE | e bias | e spread | mass bias % | mass spread % | "
             "cov90 C_D0 % | cov90 e % | max rhat | min ess_bulk | median sampling s |")


def markdown(rows, args, elapsed):
    out = []
    base = [r for r in rows if r["effect"] == "none"]
    ntypes = len({r["type"] for r in base})
    out.append(f"## Recovery study: MAP (Laplace) — baseline, {ntypes} types x {len(args.seed_list)} seeds, "
               f"aggregated per model x flights per fit")
    out.append("")
    out.append("Errors are estimate - truth (mass: mean fitted mass / mean true mass - 1). cov90 = share of fits "
               f"with |MAP - truth| <= 1.645 Laplace sd. e on bound = MAP e within 1e-4 of {E_MIN} or {E_MAX}. "
               f"True e ~ N({E_MEAN}, {E_SD}) truncated to [{E_MIN}, {E_MAX}], the fit's prior, so a median e sd "
               f"near {E_SD} means the data add little to the prior of e.")
    out.append("")
    out.append("| model | flights " + MAP_HEAD)
    out.append("|" + "---|" * (2 + MAP_HEAD.count("|") - 1))
    for m in args.models:
        for n in args.n_flights:
            out.append(map_row([m, str(n)], [r for r in base if r["model"] == m and r["n_flights"] == n]))
        out.append(map_row([m, "all"], [r for r in base if r["model"] == m]))
    for m in args.models:
        fs = [r["est_thrust_factor"] for r in base if r["model"] == m and r.get("status") == "ok"
              and r.get("est_thrust_factor") is not None]
        if m.endswith("+f") and len(fs) >= 2:
            out.append("")
            out.append(f"Thrust level of {m} (true f = 1, prior log f ~ N(0, 0.1)): mean fitted f "
                       f"{statistics.fmean(fs):.4f}, spread {statistics.stdev(fs):.4f}, median "
                       f"{statistics.median(fs):.4f} over {len(fs)} baseline fits.")
    effects = [e for e in args.effects if e != "none"]
    if effects:
        et = [t for t in args.effect_types if t in args.type_list]
        out.append("")
        out.append(f"## Unmodelled effects: MAP — types {' '.join(et)}, {len(args.seed_list)} seeds, "
                   f"flights {'+'.join(map(str, args.effect_n_flights))} pooled")
        out.append("")
        out.append("| model | effect " + MAP_HEAD)
        out.append("|" + "---|" * (2 + MAP_HEAD.count("|") - 1))
        sub = [r for r in rows if r["type"] in et and r["n_flights"] in args.effect_n_flights]
        for m in args.models:
            for e in args.effects:
                out.append(map_row([m, e], [r for r in sub if r["model"] == m and r["effect"] == e]))
    if args.sample:
        out.append("")
        out.append("## Posterior (NUTS): posterior mean vs truth, q05-q95 coverage")
        out.append("")
        out.append("| model | effect " + POST_HEAD)
        out.append("|" + "---|" * (2 + POST_HEAD.count("|") - 1))
        for m in args.models:
            for e in args.effects:
                sel = [r for r in rows if r["model"] == m and r["effect"] == e]
                if sel:
                    out.append(post_row([m, e], sel))
    nfail = sum(r["status"] != "ok" for r in rows)
    out.append("")
    out.append(f"{len(rows)} fits ({nfail} failed) in {elapsed / 60:.1f} min wall with {args.jobs} parallel jobs.")
    return "\n".join(out) + "\n"


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in CSV_FIELDS})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--types", default=",".join(PAPER_TYPES), help="comma-separated types (default: the 20 paper types)")
    ap.add_argument("--seeds", type=int, default=3, help="number of seeds 1..N (default 3)")
    ap.add_argument("--seed-list", default=None, help="explicit comma-separated seeds (overrides --seeds)")
    ap.add_argument("--n-flights", default="1,5", help="flights per fit, comma-separated (default 1,5)")
    ap.add_argument("--models", default="paper,kinematic,kinematic+f",
                    help="model specs: NAME (f = 1, the simulator's physics) or NAME+f (f sampled, prior "
                         "log f ~ N(0, 0.1)); default paper,kinematic,kinematic+f")
    ap.add_argument("--effects", default=DEFAULT_EFFECTS,
                    help=f"comma-separated effects in ste_sim syntax, 'none' = baseline (default {DEFAULT_EFFECTS}); "
                         "effects with extra keys: separate them with ';' instead of ','")
    ap.add_argument("--effect-types", default="A320,B738,B744,E190", help="types of the effect runs")
    ap.add_argument("--effect-n-flights", default="5",
                    help="flights per fit in the effect runs (default 5, keeps the default study under ~15 min; "
                         "e.g. 1,5 for both)")
    ap.add_argument("--sample", action="store_true", help="also sample the posterior (NUTS)")
    ap.add_argument("--warmup", type=int, default=300)
    ap.add_argument("--draws", type=int, default=500)
    ap.add_argument("--chains", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=2, help="parallel processes (default 2)")
    ap.add_argument("--bin-dir", default=os.environ.get("STE_BIN_DIR", os.path.join(REPO, "build-study", "apps")))
    ap.add_argument("--out", default=os.path.join(REPO, "out", "study"))
    ap.add_argument("--results-page", action="store_true", help="also write docs/results/recovery.md, stamped")
    args = ap.parse_args()

    args.type_list = [t.strip() for t in args.types.split(",") if t.strip()]
    args.seed_list = ([int(s) for s in args.seed_list.split(",")] if args.seed_list
                      else list(range(1, args.seeds + 1)))
    args.n_flights = sorted({int(n) for n in args.n_flights.split(",")})
    args.models = [m.strip() for m in args.models.split(",") if m.strip()]
    sep = ";" if ";" in args.effects else ","
    args.effects = [e.strip() for e in args.effects.split(sep) if e.strip()]
    if "none" not in args.effects:
        args.effects.insert(0, "none")
    args.effect_types = [t.strip() for t in args.effect_types.split(",") if t.strip()]
    args.effect_n_flights = sorted({int(n) for n in args.effect_n_flights.split(",")})
    for b in ("ste_sim", "ste_fit"):
        if not os.access(os.path.join(args.bin_dir, b), os.X_OK):
            sys.exit(f"recovery_study: {b} not found in {args.bin_dir} (build it or pass --bin-dir)")

    cd0 = paper_cd0()
    os.makedirs(args.out, exist_ok=True)
    open(os.path.join(args.out, "failures.log"), "w").close()
    specs = []
    for typ in args.type_list:
        if typ not in cd0:
            sys.exit(f"recovery_study: {typ} is not in Table VIII")
        for seed in args.seed_list:
            for eff in args.effects:
                if eff == "none" or typ in args.effect_types:
                    specs.append((typ, seed, eff, cd0[typ], true_e(typ, seed)))

    lock = threading.Lock()
    t0 = time.time()
    rows = []
    done = 0
    with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        futs = [ex.submit(job, s, args, lock) for s in specs]
        for fut in cf.as_completed(futs):
            rows.extend(fut.result())
            done += 1
            print(f"\r[{done}/{len(specs)}] {time.time() - t0:6.0f} s", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    elapsed = time.time() - t0
    order = {t: i for i, t in enumerate(args.type_list)}
    rows.sort(key=lambda r: (args.effects.index(r["effect"]), order[r["type"]], r["seed"], r["n_flights"],
                             args.models.index(r["model"])))
    write_csv(os.path.join(args.out, "runs.csv"), rows)
    md = markdown(rows, args, elapsed)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(md)
    print(md)
    if args.results_page:
        path = results_stamp.write_page("recovery", md, title="Recovery study on simulated flights")
        print(f"recovery_study: wrote {os.path.relpath(path)}", file=sys.stderr)
    print(f"runs: {os.path.join(args.out, 'runs.csv')}; failures: {os.path.join(args.out, 'failures.log')}",
          file=sys.stderr)


if __name__ == "__main__":
    main()
