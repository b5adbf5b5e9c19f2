#!/usr/bin/env python3
"""Whole flights: how well the climb, the idle descent and both determine the masses, on simulated flights.

What it does
  Simulates 12 A320 whole flights (ste_sim --whole-flight, seed 4, cruise at 24,000 ft, C_D0 0.025, e 0.8,
  thrust level 1) and fits them by MAP with --thrust-calibration none (the simulator's thrust) from the
  climb alone, the idle descent alone and both, with the trajectory prior's normaliser (the default) and
  without it (--no-state-normaliser), first with no drag noise in the simulation and then with the noise
  sd 0.005 the model assumes (--cd-noise 0.005). For every fitted series it compares the fitted mass with
  the simulator's true mass averaged over the series' steps, and tabulates the mean error (kg and %),
  its spread over the flights, the mean error in Laplace sd (z), and the fitted C_D0 and e. Then, on the
  flights with drag noise, the same with the thrust level sampled under a prior log f ~ N(0, 0.05)
  (--thrust-factor-prior 1,0.05, the prior of the SBC): where the level trades against the masses.

  A descent measures the lift-to-drag ratio only: a mass s times larger with C_D0 and e s times larger
  scales every step's Delta C_D by s (docs/model.md, "A descent alone does not identify its mass"). The
  table shows where that leaves the descent's mass, and what the tie to the climb does.

  A failed run is recorded with its command and stderr and the script goes on.

How to run (from the repository root, after building the tools):
  python3 scripts/descent_mass_ridge.py                  # prints the table
  python3 scripts/descent_mass_ridge.py --results-page   # also docs/results/descent_mass.md
  Options: --help.  Binaries: --bin-dir (default build/apps).

What it prints
  A Markdown table (also OUT/descent_mass.md; OUT defaults to out/descent-mass, gitignored).
"""

import argparse
import bisect
import csv
import datetime
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results_stamp  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRUTH = {"cd0": 0.025, "e": 0.8}
SIM_ARGS = ["--type", "A320", "--flights", "12", "--seed", "4", "--whole-flight", "--cruise-alt", "24000",
            "--cd0", str(TRUTH["cd0"]), "--e", str(TRUTH["e"])]


run = results_stamp.run_tool


def epoch(text):
    try:
        return float(text)
    except ValueError:
        return datetime.datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp()


def true_masses(sim_dir):
    """file stem -> (observation times, true mass at each observation)."""
    with open(os.path.join(sim_dir, "truth.json")) as f:
        truth = json.load(f)
    out = {}
    for fl in truth["flights"]:
        with open(os.path.join(sim_dir, fl["file"])) as f:
            times = [epoch(r["timestamp"]) for r in csv.DictReader(f)]
        out[os.path.splitext(os.path.basename(fl["file"]))[0]] = (times, fl["mass_kg"])
    return out


def mass_errors(summary, truth):
    """phase -> [(fitted - true window mean, Laplace sd, true mean)] over the fitted series."""
    out = {}
    for fl in summary["flights"]:
        times, mass = truth[fl["name"].split(":")[0]]
        i = bisect.bisect_left(times, fl["start_epoch_s"])
        j = bisect.bisect_left(times, fl["start_epoch_s"] + fl["steps"] * fl["dt_s"])
        true_mean = statistics.mean(mass[i:max(j, i + 1)])
        out.setdefault(fl["phase"], []).append((fl["mass_kg"] - true_mean, fl["mass_sd_kg"], true_mean))
    return out


def rows_of(noise, normaliser, level, phases, s, truth):
    m = s["map"]
    f_txt = f"{m['thrust_factor']:.3f}" if level == "sampled" else "1 (held)"
    rows = []
    for phase, errs in mass_errors(s, truth).items():
        err = [e for e, _, _ in errs]
        pct = [100 * e / t for e, _, t in errs]
        z = [e / sd for e, sd, _ in errs if sd]
        rows.append([noise, normaliser, f_txt, phases, phase, f"{statistics.mean(err):+.0f}",
                     f"{statistics.mean(pct):+.1f}", f"{statistics.pstdev(err):.0f}",
                     f"{statistics.mean(z):+.2f}" if z else "–", f"{m['cd0']:.4f}", f"{m['e']:.3f}"])
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin-dir", default=os.environ.get("STE_BIN_DIR", os.path.join(REPO, "build", "apps")))
    ap.add_argument("--out", default=os.path.join(REPO, "out", "descent-mass"))
    ap.add_argument("--results-page", action="store_true", help="write docs/results/descent_mass.md")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    failures, rows = [], []
    for noise in ("0", "0.005"):
        sim = os.path.join(args.out, f"sim-noise{noise}")
        if not run([os.path.join(args.bin_dir, "ste_sim"), "-q", *SIM_ARGS, "--cd-noise", noise, "--out", sim,
                    "--force"], failures):
            continue
        truth = true_masses(sim)
        levels = [("held", ["--thrust-calibration", "none"])]
        if noise != "0":
            levels.append(("sampled", ["--thrust-factor-prior", "1,0.05"]))
        for level, level_args in levels:
            for normaliser, extra in (("yes", []), ("no", ["--no-state-normaliser"])):
                for phases in ("climb", "descent", "climb,descent"):
                    if level == "sampled" and phases == "descent":
                        continue  # the climb's thrust level does not enter a descent
                    out = os.path.join(args.out, f"fit-{noise}-{level}-{normaliser}-{phases}")
                    cmd = [os.path.join(args.bin_dir, "ste_fit"), "-q", "--manifest",
                           os.path.join(sim, "manifest.csv"), "--phases", phases, "--map-only", "--out", out,
                           *level_args, *extra]
                    if run(cmd, failures):
                        with open(os.path.join(out, "summary.json")) as f:
                            rows += rows_of(noise, normaliser, level, phases, json.load(f), truth)
    header = ["C_D noise sd", "normaliser", "thrust level f", "phases fitted", "series", "mass error kg", "error %",
              "spread kg", "mean z", "C_D0", "e"]
    body = (f"12 simulated A320 whole flights (`ste_sim {' '.join(SIM_ARGS)}`), truth C_D0 {TRUTH['cd0']}, "
            f"e {TRUTH['e']}, thrust level 1; MAP, the level held at 1 (`--thrust-calibration none`) or sampled "
            "(`--thrust-factor-prior 1,0.05`). Mass error: the fitted mass "
            "less the true mass averaged over the series' steps, mean over the flights; spread: its sd over the "
            "flights; z: the error in Laplace sd.\n\n"
            + "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
            + "\n".join("| " + " | ".join(r) + " |" for r in rows))
    results_stamp.publish("descent_mass", body, failures, args.out,
                          "Whole flights: the masses from the climb, the descent and both", args.results_page)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
