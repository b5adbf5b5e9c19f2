#!/usr/bin/env python3
"""Prints the real-data gap tables from ste_gap output folders.

  scripts/gap_real_table.py [--results-page] OUT_DIR [OUT_DIR ...]

Each OUT_DIR is an `ste_gap --out` folder: one type (gap.json at its top) or
several (one subfolder per type). The first table has one row per folder and
type (misfit, reference, gap, where the excess lies, verdict and what it rests
on, shrink, the reference-polar check and the first-ranked candidate); the
second the held-out check (holdout.json), for the types that have one. With --results-page the tables also go to docs/results/gap_real.md,
stamped (scripts/results_stamp.py). The folders come from runs such as

  ste_gap --manifest REAL_DIR/manifest.csv --out out/gap-real   # --holdout adds the second table
  ste_gap QAR_DIR/A320_qar2023_climb.csv --out out/gap-qar
  ste_gap QAR_DIR/A320_qar2023_climb.csv --thrust-calibration none --out out/gap-qar-none
  ste_gap QAR_DIR/A320_qar2023_climb_adsb.csv --out out/gap-qar-adsb
  ste_gap QAR_DIR/A320_qar2023_climb_adsb.csv --thrust-calibration none --out out/gap-qar-adsb-none

where REAL_DIR is the real-flight set and QAR_DIR the flight-recorder climb's folder.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results_stamp  # noqa: E402


def gap_files(root):
    for dirpath, _, files in os.walk(root):
        if "gap.json" in files:
            yield dirpath


def fmt(v, d=2):
    return "—" if v is None else f"{v:.{d}f}"


def most_concentrated(where):
    if not where:
        return "—"
    w = where[0]
    dim, rng = w["dimension"], w["range"]
    if dim == "flight":
        name = os.path.splitext(os.path.basename(rng))[0]
        return "one flight (" + "_".join(name.split("_")[:2]) + ")"
    return rng


def largest_channel(g):
    """The channel with the largest excess over the reference; without a
    reference, the largest channel of the misfit itself."""
    before = g["misfit"]["before"]["channels"]
    ref = g["misfit"].get("reference", {}).get("channels", {})
    excess = {k: v - ref.get(k, 0.0) for k, v in before.items()}
    if g["gap"]["before"] is not None and g["gap"]["before"] <= 0:
        return "—"
    return max(excess, key=excess.get)


def first_candidate(g):
    if not g["candidates"]:
        return "—"
    c = g["candidates"][0]
    score = fmt(c["score"], 1) if c["cross_validated"] else "in sample"
    params = ", ".join(f"{k} {v:.3g}" for k, v in sorted(c["fit"].get("parameters", {}).items()))
    return f"{c['effect']} ({score}" + (f"; {params})" if params else ")")


def reference_polar(g):
    """The reference-polar check: the base C_D0 and, where a candidate was named on
    it, C_D0 before -> after with the published prior."""
    rp = g["verdict"].get("reference_polar")
    if not rp or not rp["applied"]:
        return "inside" if rp else "—"
    if not rp["candidate"]:
        shift = rp.get("mass_shift")
        if shift is not None:
            return (f"{rp['base_cd0']:.4f}: no candidate; the base reaches "
                    f"{rp['base_cd0_with_reference']:.4f} with the masses {100 * shift:+.1f} % ({rp['family']})")
        return f"{rp['base_cd0']:.4f}: no candidate"
    return (f"{rp['base_cd0']:.4f}: {rp['candidate']} "
            f"({rp['base_cd0_with_reference']:.4f} -> {rp['candidate_cd0_with_reference']:.4f})")


def tables(roots):
    """The Markdown lines of both tables."""
    out = []
    emit = out.append
    rows, held = [], []
    for root in roots:
        for d in gap_files(root):
            g = json.load(open(os.path.join(d, "gap.json")))
            rows.append((g["typecode"], os.path.basename(os.path.normpath(root)), g))
            if os.path.exists(os.path.join(d, "holdout.json")):
                held.append((g["typecode"], json.load(open(os.path.join(d, "holdout.json")))))
    rows.sort(key=lambda r: (r[1], r[0]))
    held.sort(key=lambda r: r[0])
    emit("| set | type | flights | misfit | reference | gap ± se | largest channel of the excess | most concentrated "
          "| verdict | basis | shrink | reference polar: base C_D0; named (C_D0 with the published prior) "
          "| first-ranked candidate (score; fitted) |")
    emit("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for t, where, g in rows:
        gap = g["gap"]
        has_ref = gap.get("reference") is not None and gap.get("se") is not None
        gap_txt = f"{fmt(gap['before'])} ± {fmt(gap['se'])}" if has_ref else "— (no reference)"
        ref = fmt(gap.get("reference")) if has_ref else "—"
        conc = most_concentrated(g["where"]) if (not has_ref or gap["before"] > 0) else "—"
        shrink = f"{100 * g['verdict']['shrink']:.0f} %" if has_ref else "—"
        emit(f"| {where} | {t} | {g['flights']} | {fmt(g['misfit']['before']['per_step'])} | {ref} | {gap_txt} | "
              f"{largest_channel(g)} | {conc} | {', '.join(g['verdict']['effects'])} | "
              f"{g['verdict'].get('basis', '—')} | {shrink} | {reference_polar(g)} | {first_candidate(g)} |")
    if not held:
        return out
    emit("")
    emit("| type | flights | training verdicts (per fold) | withheld gap before -> after | shrink ± se (jackknife) "
          "| misfit gain per step ± se |")
    emit("|---|---|---|---|---|---|")
    for t, h in held:
        verdicts = " / ".join("+".join(f["verdict"]) for f in h["folds"])
        emit(f"| {t} | {h['flights']} | {verdicts} | {fmt(h['gap_before'])} -> {fmt(h['gap_after'])} | "
              f"{100 * h['shrink']:.0f} ± {100 * h['shrink_se']:.0f} % | {h['gain']:.3f} ± {h['gain_se']:.3f} |")
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("roots", nargs="+", metavar="OUT_DIR", help="ste_gap --out folders")
    ap.add_argument("--results-page", action="store_true", help="also write docs/results/gap_real.md, stamped")
    args = ap.parse_args(argv)
    text = "\n".join(tables(args.roots)) + "\n"
    sys.stdout.write(text)
    if args.results_page:
        path = results_stamp.write_page("gap_real", text, title="Sim-to-real gap on real flights")
        print(f"gap_real_table: wrote {os.path.relpath(path)}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
