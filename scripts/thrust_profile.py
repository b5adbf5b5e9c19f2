#!/usr/bin/env python3
"""The thrust an A320 flight recorder's climb needs, against the maximum-climb model, from 3,000 ft to the top of climb.

Why
  Below 10,000 ft the thrust level f (T = f T_max) is calibrated on the recorder's fuel flow
  (scripts/calibrate_thrust_fuelflow.py). `--phases climb-high` fits the climb above it with the same
  level, and its e goes to the bound of its prior (docs/model.md, "Above 10,000 ft"). This script
  measures how the needed thrust runs with altitude, by two routes that share no thrust model, so
  that a model of the high climb's thrust is chosen by numbers.

Method (the recorder flight data/recorder/A320_qar2023_full.csv.gz: 1 Hz TAS, groundspeed, vertical
rate, recorded mass, fuel flow per engine; ISA from pressure altitude, the file has no temperature)
  1. A drag polar that does not come from the high climb: ste_fit --phases climb,descent --map-only
     --fuel-flow per-engine (the recorded mass used), the joint fit of the climb below 10,000 ft and the
     idle descent; and, as a second polar, the descent alone (its phase_sets entry), which depends on
     no climb thrust at all.
  2. The maximum-climb thrust T_max at each step: ste_fit --phases climb,climb-high --map-only
     --thrust-calibration none writes it (f = 1) in steps.csv; rows are matched by timestamp.
  3. Needed thrust from the energy balance along the path, at each recorder second:
        T_need = q S (C_D0 + k C_L^2) + m (dGS/dt + g VS / TAS),   C_L = m g cos(gamma) / (q S),
     q from TAS and ISA density, GS and TAS smoothed by the 9-s running mean of the calibration script
     before differentiating. d(GS)/dt is the inertial along-track acceleration (dV/dt plus the wind's
     rate, straight track); the column "no wind shear" takes dTAS/dt instead.
  4. Thrust from fuel flow: T_ff = FF / c, c = c0 (1 + M) sqrt(theta), c0 set so that T_ff = D (polar
     1) on average over the flight's steady cruise (the calibration script's cruise rows). This route
     uses the polar only at the cruise and the kinematics not at all.
  The ratios r = T / T_max are averaged per 2,000-ft band of the rows ste_fit fitted (in_fit = 1).

How to run (from the repository root, after building the tools; needs numpy):
  python3 scripts/thrust_profile.py                   # prints the table
  python3 scripts/thrust_profile.py --results-page    # also docs/results/thrust_profile.md
  Options: --help. Binaries: --bin-dir (default build/apps).
"""

import argparse
import csv
import gzip
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calibrate_thrust_fuelflow as cal  # noqa: E402  (its reader, ISA, derivatives and cruise rows)
import results_stamp  # noqa: E402

np = cal.np
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FULL = os.path.join(REPO, "data", "recorder", "A320_qar2023_full.csv.gz")
BAND_FT = 2000


def ste_fit(binary, args, out):
    cmd = [binary, FULL, "--map-only", "--fuel-flow", "per-engine", "-q", "--out", out, *args]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise cal.Fail(cal.EX_SOFTWARE, f"ste_fit failed (exit {p.returncode}): {' '.join(cmd)}\n{p.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def groundspeed(path):
    with gzip.open(path, "rt", newline="") as fh:
        return np.array([float(r["groundspeed"]) for r in csv.DictReader(fh)]) * cal.KT


def polars(summary):
    """(label, C_D0, e) of the joint fit and of the descent alone."""
    out = [("climb + descent", summary["map"]["cd0"], summary["map"]["e"])]
    for s in summary.get("phase_sets", []):
        if s.get("phases") == ["descent"]:
            out.append(("descent alone", s["cd0"], s["e"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin-dir", default=os.environ.get("STE_BIN_DIR", os.path.join(REPO, "build", "apps")))
    ap.add_argument("--results-page", action="store_true", help="write docs/results/thrust_profile.md")
    args = ap.parse_args()
    fit_bin = os.path.join(args.bin_dir, "ste_fit")
    with tempfile.TemporaryDirectory(prefix="ste_thrust_profile_") as tmp:
        joint = ste_fit(fit_bin, ["--phases", "climb,descent"], os.path.join(tmp, "joint"))
        ste_fit(fit_bin, ["--phases", "climb,climb-high", "--thrust-calibration", "none"], os.path.join(tmp, "tmax"))
        st_t, st_tmax, st_in = cal.read_steps(os.path.join(tmp, "tmax", "steps.csv"))
    traj = cal.read_trajectory(FULL)
    d = cal.derive(traj)
    gs = groundspeed(FULL)
    dgsdt = np.gradient(cal.running_mean(gs, cal.SMOOTH_S), d["t"])
    qs = d["q"] * cal.S_WING
    pol = polars(joint)

    def drag(cd0, e):
        with np.errstate(invalid="ignore"):  # C_L is NaN on the ground rows, which no band uses
            return qs * (cd0 + d["cl"] ** 2 / (np.pi * cal.ASPECT * e))

    weight = d["m"] * cal.G * d["sin_g"]
    need = [drag(c, e) + d["m"] * dgsdt + weight for _, c, e in pol]
    need_no_shear = drag(pol[0][1], pol[0][2]) + d["m"] * d["dvdt"] + weight
    # Fuel-flow thrust, its TSFC level from the cruise at polar 1.
    shape = (1.0 + d["mach"]) * np.sqrt(d["theta"])
    cruise = np.concatenate(cal.cruise_runs(d))
    d1 = drag(pol[0][1], pol[0][2])
    c0 = np.mean(d["ff"][cruise] / shape[cruise]) / np.mean(d1[cruise])
    t_ff = d["ff"] / (c0 * shape)
    # Rows ste_fit fitted, matched to the recorder's seconds.
    row_of = {int(round(t)): i for i, t in enumerate(d["t"])}
    bands = {}
    for t, tmax, used in zip(st_t, st_tmax, st_in):
        i = row_of.get(int(round(t)))
        if not used or i is None or tmax <= 0:
            continue
        b = int(d["h_ft"][i] // BAND_FT) * BAND_FT
        bands.setdefault(b, []).append((i, tmax))
    cas = cal.cas_from_tas(d["tas"], d["p"], d["rho"]) / cal.KT
    header = ["altitude ft", "steps", "CAS kt", "Mach", "C_L",
              *[f"r, energy balance, {lab} polar" for lab, _, _ in pol],
              "r, energy balance without wind shear", "r, fuel flow"]
    lines = []
    for b in sorted(bands):
        idx = np.array([i for i, _ in bands[b]])
        tmax = np.array([tm for _, tm in bands[b]])
        cells = [f"{b:,}-{b + BAND_FT:,}", str(len(idx)), f"{np.mean(cas[idx]):.0f}", f"{np.mean(d['mach'][idx]):.3f}",
                 f"{np.mean(d['cl'][idx]):.3f}"]
        cells += [f"{np.mean(n[idx] / tmax):.3f}" for n in need]
        cells += [f"{np.mean(need_no_shear[idx] / tmax):.3f}", f"{np.mean(t_ff[idx] / tmax):.3f}"]
        lines.append("| " + " | ".join(cells) + " |")
    body = ("The A320 flight recorder's climb (`data/recorder/A320_qar2023_full.csv.gz`), the thrust it needs as a "
            "multiple r of the maximum-climb model T_max (f = 1), per 2,000-ft band of the steps `ste_fit` fits in "
            "`--phases climb,climb-high`. Energy balance: T = q S (C_D0 + k C_L^2) + m (dGS/dt + g VS/TAS) at the "
            "recorded mass, with a polar fitted without the high climb: "
            + "; ".join(f"{lab} C_D0 {c:.4f}, e {e:.3f}" for lab, c, e in pol)
            + " (`ste_fit --phases climb,descent --fuel-flow per-engine --map-only`); without wind shear: dTAS/dt "
            "for dGS/dt, the first polar; fuel flow: FF / (c0 (1 + M) sqrt(theta)), "
            f"c0 = {c0 * 1e6:.2f} mg/(N s) set by the cruise ({len(cruise)} s above 25,000 ft) at the first polar. "
            "The method is in the script's docstring; the calibrated level held below 10,000 ft is the engine's row "
            "of `data/thrust_calibration.csv`.\n\n"
            + "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n" + "\n".join(lines))
    print(body)
    if args.results_page:
        print("wrote", results_stamp.write_page("thrust_profile", body,
                                                title="Thrust level of the recorder climb to the top of climb"))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except cal.Fail as exc:
        sys.stderr.write(f"thrust_profile: {exc}\n")
        sys.exit(exc.code)
