#!/usr/bin/env python3
"""Simulation-based calibration (Talts et al. 2018) of the STE model on simulated ADS-B climbs.

What it does
  For each replicate r = 1..N it draws the parameters from the fit's own prior,
      C_D0 ~ Normal(MU, SD) truncated to C_D0 > 0    (ste_fit --cd0-prior MU --cd0-prior-sd SD)
      e    ~ Normal(0.80, 0.05) truncated to [0.6, 1.0] (ste_fit's default; --e-prior MEAN,SD|uniform,
             --e-min/--e-max)
      mass ~ Normal((MTOW+OEW)/2, (MTOW-OEW)/2) truncated to [OEW, MTOW]   (per flight, the built-in prior)
      f    ~ LogNormal(0, S) truncated to [0.5, 2] with --thrust-log-sd S > 0 (default 0.05): the thrust
             level, simulated with ste_sim --effect thrust=f and sampled by the fit with
             --thrust-factor-prior 1,S; S = 0 holds it at 1 (--thrust-calibration none)
  simulates --flights climbs of --type with those values (ste_sim, its ADS-B observation model: irregular
  updates, 25 ft / 1 kt / 64 ft/min quantisation, noise; drag-coefficient noise of sd --sim-cd-noise
  (default 0.005, the fit's sigma_cd) held over 1 s; no unmodelled effect, no fuel burn), fits them
  with ste_fit (NUTS, --chains x (--warmup + --draws), --no-fuel-burn to match the simulation) and records
  the rank of each true value among L = --rank-draws draws thinned evenly from the pooled chains.
  If the fit is calibrated, every parameter's ranks are uniform on {0..L}.

  --whole-flight: the flights are whole flights (ste_sim --whole-flight: climb, cruise, idle descent) with
  the idle thrust level drawn from the fit's prior, log f_idle ~ Normal(0, 0.4) truncated to [0.1, 5]
  (ste_sim --idle-thrust), fitted with --phases climb,descent and fuel burn (whole flights burn fuel
  throughout); the ranks are those of C_D0, e, f_idle and each flight's climb mass (its true mass averaged
  over the fitted window). The descents' masses follow from the tie, whose burn is the fit's own cruise
  model, not the simulator's fuel law: the check calibrates the fit under that tie.

  Uniformity test: Pearson chi-square over --bins equal bins of the rank, df = bins - 1; the p-value and
  the bin counts are printed per parameter. A p-value below 0.01 rejects calibration. The same runs give
  the coverage of the central 90 % posterior interval (expected 0.90; its binomial sd sqrt(0.09 / N) is
  printed) and how far the posterior contracts from the prior (1 - posterior sd / prior sd): near 0
  means prior-dominated (not identified by the data), near 1 well identified.

  A simulation the aircraft cannot fly (ste_sim exit 78, e.g. a heavy mass with a high drag) is redrawn
  with the next random state and counted: the test then calibrates the prior restricted to flyable
  climbs, which the report states.

How to run (from the repository root, after scripts/build.sh):
  python3 scripts/sbc.py                          # A320, 100 replicates of one flight, kinematic model
  python3 scripts/sbc.py --model paper --replicates 60
  python3 scripts/sbc.py --flights 3 --replicates 40
  python3 scripts/sbc.py --flights 3 --replicates 30 --results-page   # also docs/results/sbc.md
  Options: --help. Binaries: --bin-dir (default build/apps).

What it writes
  OUT/ranks.csv   one row per replicate: truth and rank of each parameter, q05/q95, divergences, max R-hat
  OUT/summary.md  the table printed to stdout
  OUT/ranks.png   rank histograms with the 99 % band of a uniform histogram (if gnuplot is installed)
  OUT defaults to out/sbc-<model>-<flights> (gitignored).
  docs/results/sbc.md (with --results-page; --results-name NAME for another page): the table, stamped
                  (scripts/results_stamp.py).
"""

import argparse
import csv
import glob
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import results_stamp  # noqa: E402


def chi2_sf(x, k):
    """Upper tail P(X > x) of a chi-square with k degrees of freedom (regularised incomplete gamma)."""
    a, z = 0.5 * k, 0.5 * x
    if z <= 0:
        return 1.0
    if z < a + 1:  # series for the lower part
        term = s = 1.0 / a
        n = a
        while abs(term) > 1e-15 * abs(s):
            n += 1
            term *= z / n
            s += term
        return max(0.0, 1.0 - s * math.exp(-z + a * math.log(z) - math.lgamma(a)))
    # continued fraction for the upper part (Lentz)
    b, c, d = z + 1 - a, 1e300, 1.0 / (z + 1 - a)
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1.0 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return math.exp(-z + a * math.log(z) - math.lgamma(a)) * h


def truncated_normal(rng, mu, sd, lo, hi):
    while True:
        x = rng.gauss(mu, sd)
        if lo < x < hi:
            return x


def truncated_normal_sd(mu, sd, lo, hi):
    """sd of Normal(mu, sd) truncated to [lo, hi]."""
    a, b = (lo - mu) / sd, (hi - mu) / sd
    phi = lambda z: math.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)
    Phi = lambda z: 0.5 * math.erfc(-z / math.sqrt(2))
    z = Phi(b) - Phi(a)
    m = (phi(a) - phi(b)) / z
    return sd * math.sqrt(1 + (a * phi(a) - b * phi(b)) / z - m * m)


def read_draws(fit_dir):
    cols, rows = None, []
    for path in sorted(glob.glob(os.path.join(fit_dir, "draws_*.csv"))):
        with open(path) as f:
            lines = [l for l in f if not l.startswith("#") and l.strip()]
        header = lines[0].strip().split(",")
        cols = header
        for l in lines[1:]:
            rows.append([float(v) for v in l.strip().split(",")])
    return cols, rows


def true_window_mass(sim_dir, flight):
    """A whole flight's true mass averaged over a fitted series' window: ste_sim's truth at its
    observation times (truth.json flights[0].mass_kg, one per row of the CSV) inside the window."""
    import datetime
    truth = json.load(open(os.path.join(sim_dir, "truth.json")))["flights"][0]
    path = os.path.join(sim_dir, truth["file"])
    with open(path) as f:
        times = [datetime.datetime.fromisoformat(r["timestamp"]).timestamp() for r in csv.DictReader(f)]
    t0 = flight["start_epoch_s"]
    t1 = t0 + (flight["steps"] - 1) * flight["dt_s"]
    inside = [m for t, m in zip(times, truth["mass_kg"]) if t0 <= t <= t1]
    return sum(inside) / len(inside)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--type", default="A320")
    ap.add_argument("--model", default="kinematic", choices=["kinematic", "paper"])
    ap.add_argument("--flights", type=int, default=1)
    ap.add_argument("--replicates", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cd0-prior", type=float, default=0.025)
    ap.add_argument("--cd0-prior-sd", type=float, default=0.005)
    ap.add_argument("--e-prior", default="0.80,0.05", help="MEAN,SD (truncated Normal) or uniform")
    ap.add_argument("--e-min", type=float, default=0.6)
    ap.add_argument("--e-max", type=float, default=1.0)
    ap.add_argument("--thrust-log-sd", type=float, default=0.05,
                    help="sd of log f of the thrust level's prior (0: f held at 1)")
    ap.add_argument("--sim-cd-noise", type=float, default=0.005,
                    help="sd of ste_sim's drag-coefficient noise (1 s intervals); 0.005 is the fit's sigma_cd, so "
                         "the simulated Delta C_D noise is the one the model assumes (0: noise-free physics)")
    ap.add_argument("--whole-flight", action="store_true", help="whole flights, fitted with --phases climb,descent")
    ap.add_argument("--chains", type=int, default=4)
    ap.add_argument("--warmup", type=int, default=300)
    ap.add_argument("--draws", type=int, default=250)
    ap.add_argument("--rank-draws", type=int, default=99)
    ap.add_argument("--bins", type=int, default=10)
    ap.add_argument("--bin-dir", default=os.path.join(REPO, "build", "apps"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--results-page", action="store_true", help="also write the table to docs/results/sbc.md, stamped")
    ap.add_argument("--results-name", default="sbc", help="page name under docs/results/ (default sbc)")
    a = ap.parse_args()
    if a.e_prior == "uniform":
        e_mu = e_sd = None
    else:
        try:
            e_mu, e_sd = (float(x) for x in a.e_prior.split(","))
        except ValueError:
            ap.error("--e-prior must be MEAN,SD or uniform")
    if not (0 <= a.thrust_log_sd <= 0.5):
        ap.error("--thrust-log-sd must be in [0, 0.5]")
    out = a.out or os.path.join(REPO, "out", f"sbc-{a.model}-{a.flights}")
    os.makedirs(out, exist_ok=True)
    sim, fit = os.path.join(a.bin_dir, "ste_sim"), os.path.join(a.bin_dir, "ste_fit")
    for exe in (sim, fit):
        if not os.access(exe, os.X_OK):
            sys.exit(f"sbc.py: {exe} not found; run scripts/build.sh first")

    # The type's mass prior, read from a one-off fit summary is circular; take it from ste_fit's table.
    ac = None
    with open(os.path.join(REPO, "data", "aircraft.csv")) as f:
        for row in csv.DictReader(f):
            if row["typecode"] == a.type:
                ac = row
    if ac is None:
        sys.exit(f"sbc.py: unknown type {a.type}")
    oew, mtow = float(ac["oew_kg"]), float(ac["mtow_kg"])
    m_mu, m_sd = 0.5 * (mtow + oew), 0.5 * (mtow - oew)

    # Whole flights: series 2i+1 is flight i's climb, 2i+2 its descent (the --phases order, one each).
    series_of = (lambda i: 2 * i + 1) if a.whole_flight else (lambda i: i + 1)
    params = ["cd0", "e"] + [f"mass_flight.{series_of(i)}" for i in range(a.flights)]
    if a.whole_flight:
        params.append("idle_thrust_level")
    prior_sd = {"cd0": a.cd0_prior_sd,
                "e": (a.e_max - a.e_min) / math.sqrt(12) if e_sd is None
                else truncated_normal_sd(e_mu, e_sd, a.e_min, a.e_max)}
    if a.whole_flight:  # LogNormal(0, 0.4); its truncation to [0.1, 5] is far out
        prior_sd["idle_thrust_level"] = math.sqrt((math.exp(0.16) - 1) * math.exp(0.16))
    if a.thrust_log_sd > 0:
        params.append("thrust_factor")
        s2 = a.thrust_log_sd ** 2
        prior_sd["thrust_factor"] = math.sqrt((math.exp(s2) - 1) * math.exp(s2))
    rng = random.Random(a.seed)
    records, redrawn, failed = [], 0, 0
    t0 = time.time()
    for r in range(1, a.replicates + 1):
        for attempt in range(20):
            cd0 = truncated_normal(rng, a.cd0_prior, a.cd0_prior_sd, 0.0, math.inf)
            e = (rng.uniform(a.e_min, a.e_max) if e_sd is None
                 else truncated_normal(rng, e_mu, e_sd, a.e_min, a.e_max))
            masses = [truncated_normal(rng, m_mu, m_sd, oew, mtow) for _ in range(a.flights)]
            level = (math.exp(truncated_normal(rng, 0.0, a.thrust_log_sd, math.log(0.5), math.log(2.0)))
                     if a.thrust_log_sd > 0 else 1.0)
            idle = (math.exp(truncated_normal(rng, 0.0, 0.4, math.log(0.1), math.log(5.0)))
                    if a.whole_flight else 1.0)
            sim_seed = rng.randrange(1 << 30)
            sdir, fdir = os.path.join(out, "runs", f"s{r}"), os.path.join(out, "runs", f"f{r}")
            shutil.rmtree(sdir, ignore_errors=True)
            # ste_sim draws each flight's mass in --mass-range; one flight per call fixes it exactly.
            ok = True
            for i, m in enumerate(masses):
                p = subprocess.run([sim, "--type", a.type, "--flights", "1", "--seed", str(sim_seed + i), "--cd0",
                                    f"{cd0:.8g}", "--e", f"{e:.8g}", "--mass-range", f"{m:.3f},{m:.3f}",
                                    "--cd-noise", f"{a.sim_cd_noise:.8g}", "--out", os.path.join(sdir, str(i))]
                                   + (["--effect", f"thrust={level:.8g}"] if a.thrust_log_sd > 0 else [])
                                   + (["--whole-flight", "--idle-thrust", f"{idle:.8g}"] if a.whole_flight else []),
                                   capture_output=True, text=True)
                if p.returncode != 0:
                    ok = False
                    break
            if ok:
                break
            redrawn += 1
        files = sorted(glob.glob(os.path.join(sdir, "*", "*.csv")))
        files = [f for f in files if not f.endswith("manifest.csv")]
        cmd = [fit, *files, "--type", a.type, "--model", a.model, "--cd0-prior", str(a.cd0_prior), "--cd0-prior-sd",
               str(a.cd0_prior_sd), "--e-prior", a.e_prior, "--e-min", str(a.e_min), "--e-max", str(a.e_max),
               "--chains", str(a.chains),
               "--warmup", str(a.warmup), "--draws", str(a.draws), "--seed", str(r), "--out", fdir, "-q"]
        if a.model == "kinematic" and not a.whole_flight:  # whole flights burn fuel throughout
            cmd.append("--no-fuel-burn")
        if a.whole_flight:
            cmd += ["--phases", "climb,descent"]
        cmd += (["--thrust-factor-prior", f"1,{a.thrust_log_sd:g}"] if a.thrust_log_sd > 0
                else ["--thrust-calibration", "none"])
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode not in (0, 70) or not os.path.exists(os.path.join(fdir, "summary.json")):
            failed += 1
            print(f"replicate {r}: ste_fit exit {p.returncode}: {p.stderr.strip()[:200]}", file=sys.stderr)
            continue
        cols, rows = read_draws(fdir)
        summary = json.load(open(os.path.join(fdir, "summary.json")))
        truth = {"cd0": cd0, "e": e, "thrust_factor": level, "idle_thrust_level": idle}
        # Paper model: per-step masses; its flight mass is the mean over steps of flight i.
        for i, m in enumerate(masses):
            truth[f"mass_flight.{series_of(i)}"] = (true_window_mass(os.path.join(sdir, str(i)), summary["flights"][2 * i])
                                                    if a.whole_flight else m)
        if a.whole_flight and [f["phase"] for f in summary["flights"]] != ["climb", "descent"] * a.flights:
            failed += 1
            print(f"replicate {r}: the flights did not give one climb and one descent each", file=sys.stderr)
            continue
        step = max(1, len(rows) // a.rank_draws)
        thinned = rows[::step][: a.rank_draws]
        rec = {"replicate": r}
        for name in params:
            if name in cols:
                idx = [cols.index(name)]
            else:  # per-step masses (paper model): the flight's mean step mass
                fi = name.split(".")[1]
                idx = [j for j, c in enumerate(cols) if c.startswith(f"mass_step.{fi}.")]
            vals = sorted(sum(row[j] for j in idx) / len(idx) for row in rows)
            thin = [sum(row[j] for j in idx) / len(idx) for row in thinned]
            rec[f"{name}_truth"] = truth[name]
            rec[f"{name}_rank"] = sum(v < truth[name] for v in thin)
            rec[f"{name}_q05"] = vals[int(0.05 * (len(vals) - 1))]
            rec[f"{name}_q95"] = vals[int(0.95 * (len(vals) - 1))]
            mean = sum(vals) / len(vals)
            rec[f"{name}_sd"] = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
        diag = summary.get("diagnostics", {})
        rec["divergences"] = diag.get("divergences", 0)
        post = summary.get("posterior", {})
        rec["rhat_max"] = max(post.get("cd0", {}).get("rhat", 1), post.get("e", {}).get("rhat", 1))
        records.append(rec)
        el = time.time() - t0
        print(f"\rreplicate {r}/{a.replicates}  {el:.0f} s elapsed, ~{el / r * (a.replicates - r):.0f} s left",
              end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    if not records:
        sys.exit("sbc.py: no replicate finished")

    with open(os.path.join(out, "ranks.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(records[0].keys()))
        w.writeheader()
        w.writerows(records)

    n, L, B = len(records), a.rank_draws, a.bins
    lines = [f"SBC of the {a.model} model, {a.type}, {a.flights} flight(s) per replicate: {n} replicates "
             f"({failed} fits failed, {redrawn} unflyable prior draws redrawn), "
             f"NUTS {a.chains} x ({a.warmup} + {a.draws}), ranks among L = {L} thinned draws, {B} bins; "
             f"prior C_D0 ~ N({a.cd0_prior}, {a.cd0_prior_sd}), "
             f"e ~ {'U' if e_sd is None else f'N({e_mu}, {e_sd}) truncated to '}[{a.e_min}, {a.e_max}], "
             f"mass ~ built-in prior, "
             f"{f'log f ~ N(0, {a.thrust_log_sd:g}) on [0.5, 2]' if a.thrust_log_sd > 0 else 'f = 1'}; "
             f"{'whole flights (climb, cruise, idle descent; log f_idle ~ N(0, 0.4)), --phases climb,descent; ' if a.whole_flight else ''}"
             f"simulated C_D noise sd {a.sim_cd_noise:g}; {time.time() - t0:.0f} s.", "",
             "| parameter | chi-square p | bin counts | 90 % coverage | mean contraction | verdict |",
             "|---|---|---|---|---|---|"]
    hist_rows = []
    for name in params:
        ranks = [rec[f"{name}_rank"] for rec in records]
        counts = [0] * B
        for rk in ranks:
            counts[min(B - 1, rk * B // (L + 1))] += 1
        expected = [n * len([x for x in range(L + 1) if min(B - 1, x * B // (L + 1)) == b]) / (L + 1)
                    for b in range(B)]
        chi2 = sum((c - ex) ** 2 / ex for c, ex in zip(counts, expected))
        p = chi2_sf(chi2, B - 1)
        cover = sum(rec[f"{name}_q05"] <= rec[f"{name}_truth"] <= rec[f"{name}_q95"] for rec in records) / n
        if name.startswith("mass"):
            psd = m_sd
        else:
            psd = prior_sd[name]
        contraction = sum(1 - rec[f"{name}_sd"] / psd for rec in records) / n
        verdict = "calibrated" if p >= 0.01 else "NOT calibrated"
        verdict += ", prior-dominated" if contraction < 0.3 else ", identified"
        lines.append(f"| {name} | {p:.3f} | {' '.join(map(str, counts))} | {cover:.2f} "
                     f"(+- {math.sqrt(0.09 / n):.2f}) | {contraction:.2f} | {verdict} |")
        hist_rows.append((name, counts, expected))
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(text)
    if a.results_page:
        path = results_stamp.write_page(a.results_name, text, title="Simulation-based calibration")
        print(f"sbc.py: wrote {os.path.relpath(path)}", file=sys.stderr)

    if shutil.which("gnuplot"):
        dat = os.path.join(out, "ranks.dat")
        with open(dat, "w") as f:
            for b in range(B):
                f.write(" ".join([str(b)] + [str(h[1][b]) for h in hist_rows]) + "\n")
        ex = n / B
        band = 2.576 * math.sqrt(ex * (1 - 1 / B))
        plots = []
        script = [f"set terminal pngcairo size {360 * len(hist_rows)},320", f"set output '{out}/ranks.png'",
                  f"set multiplot layout 1,{len(hist_rows)} title 'SBC rank histograms ({a.model}, {n} replicates)'",
                  "set style fill solid 0.6", "set boxwidth 0.9", "set xlabel 'rank bin'", "set ylabel 'count'",
                  f"set yrange [0:{max(max(h[1]) for h in hist_rows) + band + 2:.0f}]"]
        for i, h in enumerate(hist_rows):
            script.append(f"set title '{h[0]}'")
            script.append(f"plot '{dat}' using 1:{i + 2} with boxes notitle lc rgb '#4477aa', "
                          f"{ex - band} with lines dt 2 lc rgb 'gray' notitle, {ex} with lines lc rgb 'black' notitle, "
                          f"{ex + band} with lines dt 2 lc rgb 'gray' notitle")
        script.append("unset multiplot")
        subprocess.run(["gnuplot"], input="\n".join(script), text=True, capture_output=True)


if __name__ == "__main__":
    main()
