#!/usr/bin/env python3
"""Real-data table: fit every type of a real-flight manifest and the A320 flight-recorder climb.

What it does
  1. Real ADS-B climbs.  Reads REAL_DIR/manifest.csv (--real-dir: the folder of the real-flight set, whose
     manifest has the columns file, typecode, segment), keeps the rows with segment == climb
     (the `full` flights are not climb segments and are left out), groups them by typecode and fits each
     type jointly with ste_fit (one fit per type and model, from a generated per-type manifest
     OUT/<TYPE>/manifest.csv with absolute paths), MAP only (--map-only) unless --sample is given
     (NUTS: --warmup 300 --draws 500 --chains 2).  Models: --models (default kinematic,paper).
     The table puts the fit next to the paper's Table VIII (data/reference/paper_table_viii.csv:
     cd0_clean, k, e) and OpenAP (data/aircraft.csv: openap_cd0, openap_k, openap_e) with the
     differences (ours - reference), the flights used and skipped (with ste_fit's reason), the mean
     fitted mass and its place in [OEW, MTOW] (0 = OEW, 1 = MTOW).
  2. Recorder check.  Fits QAR_DIR/A320_qar2023_climb.csv (--qar-dir; it has TAS, which ste_fit uses) and
     QAR_DIR/A320_qar2023_climb_adsb.csv (ADS-B columns only) with both models and compares the fitted mass
     with the recorded mass (flights[0].recorded_mass_kg of the TAS fit: the recorded mass averaged over the
     fitted window; the ADS-B variant is compared with the same value).  The bundled flight-recorder
     climb's folder (see data/README.md) is such a folder.

  A failed fit (non-zero exit) is recorded with its command and stderr and the script goes on.

How to run (from the repository root, after building ste_fit into build-study):
  python3 scripts/real_data_table.py --real-dir REAL --qar-dir QAR                  # MAP only, both models
  python3 scripts/real_data_table.py --real-dir REAL --qar-dir QAR --sample         # also the NUTS posterior
  python3 scripts/real_data_table.py --real-dir REAL --qar-dir QAR --results-page   # docs/results/real_data.md
  Options: --help.  Binary: --bin-dir (default build-study/apps, else $STE_BIN_DIR).

What it prints
  The Markdown tables (also written to OUT/real_table.md; OUT defaults to out/real, gitignored) and a
  list of failures.  Each fit's summary.json is kept under OUT/<TYPE>/<model>/ and OUT/qar/.  With
  --results-page the same tables go to docs/results/real_data.md, stamped (scripts/results_stamp.py).
"""

import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
from collections import OrderedDict

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import results_stamp  # noqa: E402

PAPER_TABLE = os.path.join(REPO, "data", "reference", "paper_table_viii.csv")
AIRCRAFT_TABLE = os.path.join(REPO, "data", "aircraft.csv")


def fnum(x):
    return float(x) if isinstance(x, (int, float)) and x is not None and math.isfinite(x) else None


def fmt(x, spec, dash="–"):
    return dash if x is None else format(x, spec)


def pm(x, sd, spec):
    return f"{fmt(x, spec)} ± {fmt(sd, spec)}" if sd is not None else fmt(x, spec)


def diff(ours, ref, spec):
    return "–" if ours is None or ref is None else format(ours - ref, spec)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# A model spec is a model name, optionally with ":none" for the uncalibrated thrust level
# (--thrust-calibration none, f = 1: the fit before the calibration) or ":f=X" for the level held at X
# for every type (--thrust-factor-prior X,0: a factor transferred to engines without a row); X may
# name an engine of data/thrust_calibration.csv ("f=CFM56-5B4"), whose factor is then used.
def calibrated_factor(value):
    """value itself when it is a number, else the factor of that engine's calibration row."""
    try:
        float(value)
        return value
    except ValueError:
        pass
    table = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data",
                         "thrust_calibration.csv")
    for row in read_csv(table):
        if row["engine"] == value:
            return row["factor"]
    sys.exit(f"real_data_table: no engine {value} in {table}")


def model_args(spec):
    name, _, thrust = spec.partition(":")
    if thrust.startswith("f="):
        return ["--model", name, "--thrust-factor-prior", calibrated_factor(thrust[2:]) + ",0"]
    return ["--model", name] + (["--thrust-calibration", thrust] if thrust else [])


def fit(bin_dir, inputs, out_dir, model, args, failures, extra=()):
    """Run ste_fit; return summary.json as a dict, or None (failure recorded)."""
    cmd = [os.path.join(bin_dir, "ste_fit"), *inputs, *model_args(model), "--out", out_dir, "-q", *extra]
    if args.sample:
        cmd += ["--warmup", str(args.warmup), "--draws", str(args.draws), "--chains", str(args.chains),
                "--seed", "1", "--sampler-threads", str(args.sampler_threads)]
    else:
        cmd += ["--map-only"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summ = os.path.join(out_dir, "summary.json")
    if p.returncode != 0 or not os.path.exists(summ):
        failures.append((" ".join(cmd), p.returncode, p.stderr.strip()))
        return None
    with open(summ) as f:
        return json.load(f)


def mass_stats(s):
    used = [f for f in s["flights"] if f.get("used", True)]
    m = [fnum(f.get("mass_kg")) for f in used]
    m = [x for x in m if x is not None]
    mp = s["aircraft"]["mass_prior_kg"]
    if not m:
        return None, None
    mean = statistics.fmean(m)
    return mean, (mean - mp["lower"]) / (mp["upper"] - mp["lower"])


def usage(s, files):
    """Flights used, and skipped with reasons (ste_fit's skipped list, unused flights, files never read)."""
    seen = set()
    used = 0
    reasons = []
    for f in s["flights"]:
        seen.add(os.path.basename(f["file"]))
        if f.get("used", True):
            used += 1
        else:
            why = "; ".join(f.get("warnings", [])) or "not used"
            reasons.append(f"{os.path.basename(f['file'])}: {why}")
    for k in s.get("skipped", []):
        seen.add(os.path.basename(k["file"]))
        # The reason starts with the path ste_fit was given; the page names files by their base name.
        reason = k.get("reason", "?").replace(k["file"] + ": ", "", 1)
        reasons.append(f"{os.path.basename(k['file'])}: {reason}")
    for fl in files:
        if os.path.basename(fl) not in seen:
            reasons.append(f"{os.path.basename(fl)}: not in summary.json")
    return used, reasons


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--real-dir", required=True,
                    help="folder of the real-flight set: manifest.csv (file, typecode, segment) and the CSV files")
    ap.add_argument("--qar-dir", required=True,
                    help="folder with A320_qar2023_climb.csv and A320_qar2023_climb_adsb.csv")
    ap.add_argument("--results-page", action="store_true",
                    help="also write the tables to docs/results/real_data.md, stamped")
    ap.add_argument("--models", default="kinematic:none,kinematic,kinematic:f=CFM56-5B4,paper",
                    help="comma-separated model specs: kinematic, paper, NAME:none for f = 1 (before calibration), "
                         "NAME:f=X for the level held at X for every type (X a number or an engine of data/thrust_calibration.csv)")
    ap.add_argument("--sample", action="store_true", help="also sample the posterior (NUTS)")
    ap.add_argument("--warmup", type=int, default=300)
    ap.add_argument("--draws", type=int, default=500)
    ap.add_argument("--chains", type=int, default=2)
    ap.add_argument("--sampler-threads", type=int, default=2, help="threads for the chains (default 2 = cores)")
    ap.add_argument("--bin-dir", default=os.environ.get("STE_BIN_DIR", os.path.join(REPO, "build-study", "apps")))
    ap.add_argument("--out", default=os.path.join(REPO, "out", "real"))
    args = ap.parse_args()
    REAL, QAR = os.path.abspath(args.real_dir), os.path.abspath(args.qar_dir)
    if not os.path.isfile(os.path.join(REAL, "manifest.csv")):
        sys.exit(f"real_data_table: no manifest.csv in {REAL} (--real-dir)")
    for name in ("A320_qar2023_climb.csv", "A320_qar2023_climb_adsb.csv"):
        if not os.path.isfile(os.path.join(QAR, name)):
            sys.exit(f"real_data_table: no {name} in {QAR} (--qar-dir)")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    if not os.access(os.path.join(args.bin_dir, "ste_fit"), os.X_OK):
        sys.exit(f"real_data_table: ste_fit not found in {args.bin_dir} (build it or pass --bin-dir)")
    os.makedirs(args.out, exist_ok=True)

    paper = {r["typecode"]: r for r in read_csv(PAPER_TABLE)}
    oap = {r["typecode"]: r for r in read_csv(AIRCRAFT_TABLE)}
    manifest = read_csv(os.path.join(REAL, "manifest.csv"))
    groups = OrderedDict()
    excluded = []
    for r in manifest:
        if r["segment"] != "climb":
            excluded.append(f"{r['file']} ({r['typecode']}, segment {r['segment']})")
            continue
        groups.setdefault(r["typecode"], []).append(os.path.join(REAL, r["file"]))
    groups = OrderedDict(sorted(groups.items()))

    failures = []
    md = ["## Real ADS-B climbs: one joint fit per type and model (MAP, Laplace sd)" +
          (" and NUTS posterior" if args.sample else ""), "",
          "Differences are ours - reference. Mass frac: mean fitted mass within [OEW, MTOW] (0 = OEW, 1 = MTOW). "
          "e verdict: ste_fit's identifiability check.", "",
          "| type | model | flights used | skipped | C_D0 ± sd | paper C_D0 (Δ) | OpenAP C_D0 (Δ) | k | paper k (Δ) | "
          "OpenAP k (Δ) | e ± sd | paper e | OpenAP e | e verdict | thrust f | mean mass kg | mass frac |",
          "|" + "---|" * 17]
    post_md = []
    skipped_notes = []
    for typ, files in groups.items():
        tdir = os.path.join(args.out, typ)
        os.makedirs(tdir, exist_ok=True)
        man = os.path.join(tdir, "manifest.csv")
        with open(man, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["file", "typecode"])
            for fl in files:
                w.writerow([fl, typ])
        pr, orow = paper.get(typ, {}), oap.get(typ, {})
        p_cd0, p_k, p_e = (fnum(float(pr[c])) if pr.get(c) else None for c in ("cd0_clean", "k", "e"))
        o_cd0, o_k, o_e = (fnum(float(orow[c])) if orow.get(c) else None for c in ("openap_cd0", "openap_k", "openap_e"))
        for model in models:
            print(f"fitting {typ} ({len(files)} flights), {model} ...", file=sys.stderr, flush=True)
            # The generated manifest lists the real set's files by absolute path, outside its own folder.
            s = fit(args.bin_dir, ["--manifest", man], os.path.join(tdir, model), model, args, failures,
                    ("--allow-outside-manifest",))
            if s is None:
                md.append(f"| {typ} | {model} | 0/{len(files)} | fit failed | " + " | ".join(["–"] * 13) + " |")
                continue
            mp = s["map"]
            cd0, k, e = fnum(mp.get("cd0")), fnum(mp.get("k")), fnum(mp.get("e"))
            used, reasons = usage(s, files)
            if reasons:
                skipped_notes.append(f"- {typ} ({model}): " + "; ".join(reasons))
            mass, frac = mass_stats(s)
            verdict = s.get("identifiability", {}).get("verdict", "")
            md.append(
                f"| {typ} | {model} | {used}/{len(files)} | {len(reasons)} | {pm(cd0, fnum(mp.get('cd0_sd')), '.4f')} | "
                f"{fmt(p_cd0, '.4f')} ({diff(cd0, p_cd0, '+.4f')}) | {fmt(o_cd0, '.4f')} ({diff(cd0, o_cd0, '+.4f')}) | "
                f"{fmt(k, '.4f')} | {fmt(p_k, '.4f')} ({diff(k, p_k, '+.4f')}) | {fmt(o_k, '.4f')} ({diff(k, o_k, '+.4f')}) | "
                f"{pm(e, fnum(mp.get('e_sd')), '.3f')} | {fmt(p_e, '.3f')} | {fmt(o_e, '.3f')} | {verdict} | "
                f"{fmt(fnum(mp.get('thrust_factor')), '.3f')} | {fmt(mass, '.0f')} | {fmt(frac, '.2f')} |")
            post = s.get("posterior")
            if post:
                pc, pe = post.get("cd0", {}), post.get("e", {})
                pmass = [fnum(m.get("mean")) for m in post.get("flight_mass_kg", [])]
                pmass = [m for m in pmass if m is not None]
                post_md.append(
                    f"| {typ} | {model} | {pm(fnum(pc.get('mean')), fnum(pc.get('sd')), '.4f')} | "
                    f"{fmt(fnum(pc.get('q05')), '.4f')} – {fmt(fnum(pc.get('q95')), '.4f')} | "
                    f"{pm(fnum(pe.get('mean')), fnum(pe.get('sd')), '.3f')} | "
                    f"{fmt(statistics.fmean(pmass) if pmass else None, '.0f')} | "
                    f"{fmt(fnum(pc.get('rhat')), '.3f')} / {fmt(fnum(pe.get('rhat')), '.3f')} | "
                    f"{fmt(fnum(pc.get('ess_bulk')), '.0f')} / {fmt(fnum(pe.get('ess_bulk')), '.0f')} |")
    if post_md:
        md += ["", "### Posterior (NUTS)", "",
               "| type | model | C_D0 mean ± sd | C_D0 q05 – q95 | e mean ± sd | mean mass kg | rhat C_D0 / e | "
               "ess_bulk C_D0 / e |", "|" + "---|" * 8] + post_md
    md += ["", f"Not fitted (not climb segments): {', '.join(excluded) if excluded else 'none'}."]
    md += ["", "Skipped or dropped flights: " + ("none." if not skipped_notes else "")] + skipped_notes

    # ------------------------------------------------------------ QAR check
    qdir = os.path.join(args.out, "qar")
    md += ["", "## Recorder check: A320 flight with recorded mass", "",
           "Recorded mass = mean of the recorded gross weight over the fitted window (from the TAS file's "
           "summary.json); the ADS-B-only file is compared with the same value.", "",
           "| input | model | airspeed source | C_D0 ± sd | e ± sd | thrust f | fitted mass kg ± sd | recorded mass kg | "
           "error kg | error % |", "|" + "---|" * 10]
    recorded = None
    qrows = []
    # The TAS file's mass column is an observation of the mass by default: the independent check fits it
    # without (--ignore-recorded-mass); the anchored fit shows what C_D0 the kinematics give at that mass.
    for label, fname, tag, extra in (
            ("with TAS, mass ignored", "A320_qar2023_climb.csv", "tas", ("--ignore-recorded-mass",)),
            ("with TAS and recorded mass", "A320_qar2023_climb.csv", "tas_mass", ()),
            ("ADS-B only", "A320_qar2023_climb_adsb.csv", "adsb", ())):
        for model in models:
            print(f"fitting QAR {label}, {model} ...", file=sys.stderr, flush=True)
            s = fit(args.bin_dir, [os.path.join(QAR, fname)], os.path.join(qdir, f"{tag}_{model}"), model, args,
                    failures, extra)
            if s is None:
                qrows.append((label, model, None))
                continue
            if recorded is None and s["flights"] and s["flights"][0].get("recorded_mass_kg") is not None:
                recorded = fnum(s["flights"][0]["recorded_mass_kg"])
            qrows.append((label, model, s))
    for label, model, s in qrows:
        if s is None:
            md.append(f"| {label} | {model} | fit failed | " + " | ".join(["–"] * 7) + " |")
            continue
        mp, f0 = s["map"], s["flights"][0]
        m, msd = fnum(f0.get("mass_kg")), fnum(f0.get("mass_sd_kg"))
        err = None if m is None or recorded is None else m - recorded
        md.append(f"| {label} | {model} | {f0.get('airspeed_source', '?')} | {pm(fnum(mp.get('cd0')), fnum(mp.get('cd0_sd')), '.4f')} | "
                  f"{pm(fnum(mp.get('e')), fnum(mp.get('e_sd')), '.3f')} | {fmt(fnum(mp.get('thrust_factor')), '.3f')} | "
                  f"{pm(m, msd, '.0f')} | {fmt(recorded, '.0f')} | "
                  f"{fmt(err, '+.0f')} | {fmt(None if err is None else 100 * err / recorded, '+.1f')} |")
        post = s.get("posterior")
        if post and post.get("flight_mass_kg"):
            pmass = post["flight_mass_kg"][0]
            md.append(f"| {label} (posterior) | {model} | | {pm(fnum(post['cd0'].get('mean')), fnum(post['cd0'].get('sd')), '.4f')} | "
                      f"{pm(fnum(post['e'].get('mean')), fnum(post['e'].get('sd')), '.3f')} | | "
                      f"{pm(fnum(pmass.get('mean')), fnum(pmass.get('sd')), '.0f')} | {fmt(recorded, '.0f')} | "
                      f"{diff(fnum(pmass.get('mean')), recorded, '+.0f')} | |")

    md += ["", "### Failures", ""]
    if not failures:
        md.append("none")
    for cmd, rc, err in failures:
        md += [f"- exit {rc}: `{cmd}`", "", "```", err[-2000:] or "(no stderr)", "```"]
    text = "\n".join(md) + "\n"
    with open(os.path.join(args.out, "real_table.md"), "w") as f:
        f.write(text)
    print(text)
    if args.results_page:
        path = results_stamp.write_page("real_data", text, title="Real flights: joint fits per type and model")
        print(f"real_data_table: wrote {os.path.relpath(path)}", file=sys.stderr)


if __name__ == "__main__":
    main()
