#!/usr/bin/env python3
"""Whole flights: the drag polar from the climb alone, the idle descent alone and both together.

What it does
  1. Real whole flights.  For every row of REAL_DIR/manifest.csv with segment == full (--real-dir, the
     folder of the real-flight set), and for the bundled flight-recorder flight
     data/recorder/A320_qar2023_full.csv.gz (its mass column used; ignored, the ADS-B view; ignored with
     its fuel flow tying the climb's and the descent's masses, --fuel-flow per-engine; with and without
     its mass and the thrust level sampled under a wide prior away from the calibration,
     --thrust-factor-prior 1,0.3, to show which phase sets fix the level), runs
     ste_fit twice, MAP only:
       --phases climb           the paper's 3,000-10,000 ft window (the default)
       --phases climb,descent   the climbing runs of 3,000-10,000 ft and the idle descent above 10,000 ft,
                                the series of the flight tied by their mass; its summary.json carries the
                                fit of each phase alone beside the joint one (phase_sets)
     and tabulates C_D0, e (with its prior-to-Laplace contraction and whether it sits on a prior bound),
     the thrust level f (with its Laplace sd where sampled), the idle thrust level, the fitted masses (against the recorded ones for the recorder flight) and
     the agreement of the single-phase polars (phase_agreement).
  2. Simulated whole flights.  ste_sim --whole-flight, 5 A320 flights (seed 4) with C_D0 0.022 and e 0.72
     (away from the prior's centre), fitted by NUTS (4 chains x 1000 draws) from the climb alone and from
     climb and descent, under the default prior of e and a flat one: the posterior contraction of e and
     whether the 90 % intervals of C_D0 and e cover the truth.

  A failed run is recorded with its command and stderr and the script goes on.

How to run (from the repository root, after building the tools):
  python3 scripts/whole_flight_table.py --real-dir REAL                  # prints the tables
  python3 scripts/whole_flight_table.py --real-dir REAL --results-page   # docs/results/whole_flights.md
  Options: --help.  Binaries: --bin-dir (default build/apps).  Without --real-dir only the recorder flight
  and the simulated flights are run.

What it prints
  Markdown tables (also written to OUT/whole_flights.md; OUT defaults to out/whole, gitignored); each
  run's summary.json is kept under OUT/.
"""

import argparse
import csv
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results_stamp  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QAR = os.path.join(REPO, "data", "recorder", "A320_qar2023_full.csv.gz")
SIM_TRUTH = {"cd0": 0.022, "e": 0.72}


WIDE_LEVEL_SD = 0.3  # sd of log f of the rows that sample the thrust level


def fmt(x, spec, dash="–"):
    return dash if x is None else format(x, spec)


def pm(x, sd, spec):
    return fmt(x, spec) + ("" if sd is None else " ± " + format(sd, spec))


run = results_stamp.run_tool


def fit(bin_dir, inputs, out, phases, failures, extra=()):
    cmd = [os.path.join(bin_dir, "ste_fit"), "-q", *inputs, "--phases", phases, "--out", out, *extra]
    if not run(cmd, failures):
        return None
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def masses(s):
    out = []
    for f in s["flights"]:
        rec = f.get("recorded_mass_kg")
        txt = f"{f['phase']} {f['mass_kg']:.0f} ± {f['mass_sd_kg']:.0f}" if f["mass_sd_kg"] else \
            f"{f['phase']} {f['mass_kg']:.0f}"
        if rec:
            txt += f" (rec. {rec:.0f}, {100 * (f['mass_kg'] - rec) / rec:+.1f} %)"
        out.append(txt)
    return "; ".join(out)


def rows_of(name, base, joint):
    """One row for the paper's window, one per phase alone, one for the joint fit."""
    rows = []
    if base:
        m = base["map"]
        rows.append([name, "climb (paper window)", str(len(base["flights"])), pm(m["cd0"], m["cd0_sd"], ".4f"),
                     pm(m["e"], None if m["e_on_prior_bound"] else m["e_sd"], ".3f") + (" (bound)" if m["e_on_prior_bound"] else ""),
                     fmt(base["identifiability"]["e_contraction"], ".2f"), fmt(m.get("thrust_factor"), ".3f"), "–",
                     masses(base)])
    if joint:
        for s in joint.get("phase_sets", []):
            label = " + ".join(s["phases"]) + ("" if len(s["phases"]) == 1 else " (joint)")
            e_txt = pm(s["e"], s["e_sd"], ".3f") + (" (bound)" if s["e_on_prior_bound"] else "")
            level = ("–" if "climb" not in s["phases"] and "climb-high" not in s["phases"]
                     else pm(s["thrust_factor"], s.get("thrust_factor_sd"), ".3f"))
            rows.append([name, label, str(s["series"]), pm(s["cd0"], s["cd0_sd"], ".4f"), e_txt,
                         fmt(s["e_contraction"], ".2f"), level, fmt(s["idle_thrust_level"], ".2f"),
                         masses(joint) if len(s["phases"]) > 1 else f"mean {fmt(s['mean_mass_kg'], '.0f')}"])
        if not joint.get("phase_sets"):  # a flight with one phase only
            m = joint["map"]
            rows.append([name, "climb,descent (one phase found)", str(len(joint["flights"])),
                         pm(m["cd0"], m["cd0_sd"], ".4f"), pm(m["e"], m["e_sd"], ".3f"),
                         fmt(joint["identifiability"]["e_contraction"], ".2f"), fmt(m.get("thrust_factor"), ".3f"),
                         fmt(m.get("idle_thrust_level"), ".2f"), masses(joint)])
    return rows


def agreement(joint):
    a = (joint or {}).get("phase_agreement")
    return a["note"] if a else "–"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def real_section(args, failures):
    flights = []
    if args.real_dir:
        with open(os.path.join(args.real_dir, "manifest.csv")) as f:
            for r in csv.DictReader(f):
                if r.get("segment") == "full":
                    flights.append((r["flight_id"] + f" ({r['typecode']})", os.path.join(args.real_dir, r["file"]), []))
    flights.append(("A320 recorder flight, recorded mass used", QAR, ["--fuel-flow", "ignore"]))
    flights.append(("A320 recorder flight, ADS-B view (mass ignored)", QAR, ["--ignore-recorded-mass", "--fuel-flow", "ignore"]))
    flights.append(("A320 recorder flight, mass ignored, fuel flow used", QAR,
                    ["--ignore-recorded-mass", "--fuel-flow", "per-engine"]))
    # The thrust level sampled under a wide prior away from the calibration: what each phase set says of it.
    flights.append((f"A320 recorder flight, mass and fuel flow used, level f ~ LogNormal(log 1, {WIDE_LEVEL_SD})", QAR,
                    ["--fuel-flow", "per-engine", "--thrust-factor-prior", f"1,{WIDE_LEVEL_SD}"]))
    flights.append((f"A320 recorder flight, mass ignored, fuel flow used, level f ~ LogNormal(log 1, {WIDE_LEVEL_SD})",
                    QAR, ["--ignore-recorded-mass", "--fuel-flow", "per-engine", "--thrust-factor-prior",
                          f"1,{WIDE_LEVEL_SD}"]))
    rows, notes = [], []
    for i, (name, path, extra) in enumerate(flights):
        out = os.path.join(args.out, f"real{i}")
        base = fit(args.bin_dir, [path], out + "-climb", "climb", failures, ["--map-only", *extra])
        joint = fit(args.bin_dir, [path], out + "-joint", "climb,descent", failures, ["--map-only", *extra])
        rows += rows_of(name, base, joint)
        notes.append(f"- {name}: {agreement(joint)}")
    # The climb above 10,000 ft beside the others, on the flight whose mass and fuel flow are known.
    name = "A320 recorder flight, with climb-high (mass and fuel flow used)"
    high = fit(args.bin_dir, [QAR], os.path.join(args.out, "qar-high"), "climb,climb-high,descent", failures,
               ["--map-only", "--fuel-flow", "per-engine"])
    rows += rows_of(name, None, high)
    notes.append(f"- {name}: {agreement(high)}")
    header = ["flight", "phases", "series", "C_D0 ± sd", "e ± sd", "e contraction", "thrust level f", "idle level",
              "masses kg"]
    return table(header, rows) + "\n\nAgreement of the single-phase fits:\n\n" + "\n".join(notes)


def posterior_row(label, s, prior):
    p = s.get("posterior")
    if not p:
        return [label, prior, "–", "–", "–", "–", "–"]
    cover = lambda q, v: "yes" if q["q05"] <= v <= q["q95"] else "no"
    return [label, prior, pm(p["cd0"]["mean"], p["cd0"]["sd"], ".4f"), pm(p["e"]["mean"], p["e"]["sd"], ".3f"),
            fmt(s["identifiability"]["e_contraction"], ".2f"), cover(p["cd0"], SIM_TRUTH["cd0"]),
            cover(p["e"], SIM_TRUTH["e"])]


def sim_section(args, failures):
    sim = os.path.join(args.out, "sim")
    ok = run([os.path.join(args.bin_dir, "ste_sim"), "-q", "--type", "A320", "--flights", "5", "--seed", "4",
              "--whole-flight", "--cd0", str(SIM_TRUTH["cd0"]), "--e", str(SIM_TRUTH["e"]), "--out", sim, "--force"],
             failures)
    if not ok:
        return "ste_sim failed."
    rows = []
    for prior, prior_args in (("Normal(0.8, 0.05) (default)", []), ("flat on [0.6, 1]", ["--e-prior", "uniform"])):
        for phases in ("climb", "climb,descent"):
            out = os.path.join(args.out, f"sim-{phases}-{'flat' if prior_args else 'default'}")
            s = fit(args.bin_dir, ["--manifest", os.path.join(sim, "manifest.csv")], out, phases, failures,
                    ["--thrust-calibration", "none", "--chains", "4", "--draws", "1000", "--seed", "1", *prior_args])
            if s:
                rows.append(posterior_row(phases, s, prior))
    header = ["phases", "prior of e", "C_D0 posterior", "e posterior", "e contraction", "C_D0 in 90 %", "e in 90 %"]
    return (f"5 simulated A320 whole flights (`ste_sim --whole-flight --seed 4`), truth C_D0 {SIM_TRUTH['cd0']}, "
            f"e {SIM_TRUTH['e']}; NUTS 4 x 1000 draws; `--thrust-calibration none` (the simulator's thrust).\n\n"
            + table(header, rows))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--real-dir", help="folder of the real-flight set (manifest.csv with a segment column)")
    ap.add_argument("--bin-dir", default=os.environ.get("STE_BIN_DIR", os.path.join(REPO, "build", "apps")))
    ap.add_argument("--out", default=os.path.join(REPO, "out", "whole"))
    ap.add_argument("--results-page", action="store_true", help="write docs/results/whole_flights.md")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    failures = []
    body = ("Each whole flight fitted from the paper's climb window, then with `--phases climb,descent`: each "
            "phase alone and both together (MAP, Laplace sd). The masses of the joint fit are the climb's and "
            "the descent's; the contraction is 1 - (sd / prior sd)^2 of e.\n\n## Real whole flights\n\n"
            + real_section(args, failures) + "\n\n## Simulated whole flights\n\n" + sim_section(args, failures))
    results_stamp.publish("whole_flights", body, failures, args.out, "Whole flights: climb, idle descent and both",
                          args.results_page)


if __name__ == "__main__":
    main()
