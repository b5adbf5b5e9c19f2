#!/usr/bin/env python3
"""Blind study of ste_gap on flights from an independent simulator (validation/openap_sim).

What it does
  For each effect (default: all of ste_gap's candidates and none) and each of --sets-per-effect sets it
  draws a type (cycling through --types) and a seed, simulates the set with
  validation/openap_sim/simulate.py (OpenAP physics, its own effect forms and ADS-B observation model;
  it shares no code with ste_sim) and, for effects other than none, the effect-free twin (same seed:
  same masses, schedules, noise and update times). Both are diagnosed with
      ste_gap --quiet --thrust-calibration none --type TYPE --out DIR <set>/*.csv
  (--thrust-calibration none: the tool's thrust is the uncalibrated OpenAP maximum climb thrust that
  the simulator flies at) without telling it which effect is there, and gap.json is read
  (docs/schemas/gap.schema.json).

  A set leaves a mark when its base misfit per step (misfit.before.per_step) exceeds its baseline's by
  more than 2.5 standard errors and by more than 5 % of the baseline's misfit. The baseline is the twin,
  except for a thrust level (ORACLE_EFFECTS): there the twin flies a slower climb, so the baseline is
  the same set refitted with the true level held (--thrust-factor-prior LEVEL,0), the oracle. The standard error is that of the
  per-flight differences (misfit.before.per_flight of set and twin: the same flights, whose shared
  observation noise cancels), or sqrt(se_set^2 + se_twin^2) from gap.se when the two did not keep the
  same flights; a
  none set counts as marked (it is correct when it reads none). The shrink against the twin is
  (misfit_before - misfit_after) / (misfit_before - twin_misfit_before), misfit_after being the misfit
  with the verdict's effects (misfit.after.per_step).

  A failing simulator or ste_gap run is recorded with its exit code and the study goes on.

How to run (from the repository root)
  python3 scripts/gap_blind_study.py --ste-gap build/apps/ste_gap --python /path/to/venv/bin/python \\
      --sets-per-effect 2 --flights 6 --seed 1 --work out/gap_blind
  python3 scripts/gap_blind_study.py ... --effects none,bank,config --types A320,B738 --markdown page.md
  The Python given by --python needs openap 2.6.2, numpy (validation/openap_sim/requirements.txt).

What it writes
  WORK/<effect>/set<j>/{data,twin}/   the simulated flights (CSV per flight, truth.json)
  WORK/<effect>/set<j>/{gap,twin_gap}/ ste_gap's outputs (and oracle_gap/ for a thrust level)
  WORK/blind_study.json              every case (paths relative to WORK)
  WORK/blind_study.md (or --markdown) the confusion matrix, the per-effect rows and the summary;
                                     no machine paths. Progress goes to standard error.
"""

import argparse
import glob
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIMULATOR = os.path.join(REPO, "validation", "openap_sim", "simulate.py")

EFFECTS = ("none", "wind", "temperature", "derate", "thrust", "bank", "config", "fuelburn", "lag",
           "compressibility")
DEFAULT_TYPES = ("A320", "B738", "B744", "E190", "A321", "A333", "B77W", "B788", "A319", "B772")
# Effects whose twin is no baseline for the mark: a thrust level makes the twin fly a different (slower)
# climb, and a faster climb alone raises the misfit at the same noise (stale and quantised altitudes cost
# more at a higher climb rate). The same flights refitted with the true level held, the oracle, leave
# the same misfit as the base fit, since the level trades exactly against the masses and the polar
# (docs/validation.md): the base misfit is measured against the oracle's.
ORACLE_EFFECTS = ("thrust",)
MARKER = ".gap_blind_study"  # marks a work directory this script made, so that it may clear its sets


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def parse_list(text, allowed, what):
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise SystemExit(f"gap_blind_study.py: --{what} is empty")
    if allowed is not None:
        bad = [x for x in items if x not in allowed]
        if bad:
            raise SystemExit(f"gap_blind_study.py: unknown {what}: {', '.join(bad)} (known: {', '.join(allowed)})")
    return items


def scrub(text, work):
    """Error text without machine paths: the work directory and the repository become short names."""
    for p, name in ((os.path.abspath(work), "<work>"), (REPO, "<repo>"), (os.path.expanduser("~"), "~")):
        text = text.replace(p, name)
    return text


def run(cmd, env, timeout):
    """Run a command; return (exit code or 'timeout', seconds, stderr tail)."""
    t0 = time.time()
    try:
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, timeout=timeout,
                           text=True, errors="replace")
        rc, err = p.returncode, p.stderr
    except subprocess.TimeoutExpired as e:
        rc = "timeout"
        err = (e.stderr or b"").decode("utf-8", "replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
    except OSError as e:
        rc, err = "not run", str(e)
    return rc, time.time() - t0, last_message(err)


def last_message(err):
    """The tool's own last message (its lines start with the program name), else the last line."""
    lines = [ln.strip() for ln in err.splitlines() if ln.strip()]
    own = [ln for ln in lines if ln.startswith(("ste_gap:", "simulate.py:", "Traceback", "RuntimeError",
                                                 "ValueError", "SystemExit"))]
    pick = own[-2:] if own else lines[-1:]
    return " / ".join(pick)[-600:]


def read_gap(path):
    """The fields of gap.json the study uses, or None when it is missing or unreadable."""
    try:
        with open(path, encoding="utf-8") as f:
            g = json.load(f)
    except (OSError, ValueError):
        return None
    def num(x):
        return x if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else None
    v = g.get("verdict", {})
    return {
        "verdict": list(v.get("effects", [])),
        "basis": v.get("basis"),
        "shrink": num(v.get("shrink")),
        "misfit_before": num(g.get("misfit", {}).get("before", {}).get("per_step")),
        "misfit_after": num(g.get("misfit", {}).get("after", {}).get("per_step")),
        "gap_before": num(g.get("gap", {}).get("before")),
        "gap_se": num(g.get("gap", {}).get("se")),
        "gap_significant": g.get("gap", {}).get("significant"),
        "cd0": num(g.get("base", {}).get("cd0")),
        "e": num(g.get("base", {}).get("e")),
        "steps": g.get("steps"),
        "flights": g.get("flights"),
        "files": [os.path.basename(x) for x in g.get("files", [])],
        "misfit_per_flight": [num(x) for x in g.get("misfit", {}).get("before", {}).get("per_flight", [])],
        "seconds": num(g.get("seconds")),
    }


def diagnose(args, data_dir, out_dir, typecode, env, thrust=("--thrust-calibration", "none"), candidates=None):
    """ste_gap on one set; thrust: how the tool's thrust level is set (default: OpenAP's, f = 1, as the
    simulator flies); candidates: --effects (default all)."""
    files = sorted(glob.glob(os.path.join(data_dir, "*.csv")))
    if not files:
        return {"rc": "no input", "seconds": 0.0, "stderr": "the simulator wrote no flight"}
    cmd = [args.ste_gap, "--quiet", *thrust, "--type", typecode, "--out", out_dir]
    if candidates:
        cmd += ["--effects", candidates]
    if args.no_fuel_burn:
        cmd.append("--no-fuel-burn")
    rc, secs, err = run(cmd + files, env, args.timeout)
    res = {"rc": rc, "seconds": secs}
    if rc != 0:
        res["stderr"] = scrub(err, args.work)
    g = read_gap(os.path.join(out_dir, "gap.json"))
    if g is not None:
        res.update(g)
    return res


def simulate(args, effect, typecode, seed, out_dir, twin):
    cmd = [args.python, SIMULATOR, "--effect", effect, "--type", typecode, "--flights", str(args.flights),
           "--seed", str(seed), "--out", out_dir]
    if twin:
        cmd.append("--twin")
    if args.long_gaps:
        cmd.append("--long-gaps")
    if args.strength != 1.0:
        cmd += ["--strength", repr(args.strength)]
    rc, secs, err = run(cmd, None, args.timeout)
    res = {"rc": rc, "seconds": secs}
    if rc != 0:
        res["stderr"] = scrub(err, args.work)
    return res


def judge(case):
    """Mark, correctness and the shrink against the baseline, from the two gap.json. The baseline is
    the twin, or for a thrust level the oracle (the set with the true level held): see ORACLE_EFFECTS."""
    s = case.get("set", {})
    case["mark_against"] = "oracle" if "oracle" in case else "twin"
    t = case.get(case["mark_against"], {})
    case["failed"] = s.get("rc") != 0 or s.get("misfit_before") is None
    top = s.get("verdict")[0] if s.get("verdict") else None
    case["top1"] = top if not case["failed"] else "failed"
    case["correct"] = (not case["failed"]) and top == case["effect"]
    if case["effect"] == "none":
        case["marked"] = None if case["failed"] else True
        case["excess"] = case["excess_z"] = case["shrink_vs_twin"] = None
        return case
    ok_twin = t.get("rc") == 0 and t.get("misfit_before") is not None
    if case["failed"] or not ok_twin:
        case["marked"] = None  # unknown
        case["twin_failed"] = not ok_twin
        case["excess"] = case["excess_z"] = case["shrink_vs_twin"] = None
        return case
    ms, mt = s["misfit_before"], t["misfit_before"]
    excess = ms - mt
    # Paired by flight where both diagnosed the same flights (the twin is the
    # same flights without the effect: their observation noise cancels in the
    # difference), as the first study pairs 30-step blocks; otherwise unpaired
    # from both gap standard errors.
    pf_s, pf_t = s.get("misfit_per_flight") or [], t.get("misfit_per_flight") or []
    diffs = [a - b for a, b in zip(pf_s, pf_t) if a is not None and b is not None]
    if s.get("files") and s.get("files") == t.get("files") and len(diffs) == len(pf_s) >= 3:
        mean = sum(diffs) / len(diffs)
        se = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1) / len(diffs))
        case["mark_paired"] = True
    else:
        se = math.sqrt((s.get("gap_se") or 0.0) ** 2 + (t.get("gap_se") or 0.0) ** 2)
        case["mark_paired"] = False
    case["excess"] = excess
    case["excess_z"] = excess / se if se > 0 else None
    case["marked"] = bool(excess > 2.5 * se and excess > 0.05 * mt)
    ma = s.get("misfit_after")
    case["shrink_vs_twin"] = (ms - ma) / excess if (excess > 0 and ma is not None) else None
    return case


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def f(x, spec=".2f", none="-"):
    return none if x is None else format(x, spec)


def summarise(cases, effects):
    rows = {}
    for e in effects:
        cs = [c for c in cases if c["effect"] == e]
        marked = [c for c in cs if c.get("marked")]
        found = [c for c in cs if c.get("correct") and e != "none"]
        rows[e] = {
            "sets": len(cs),
            "failed": sum(1 for c in cs if c["failed"]),
            "correct": sum(1 for c in cs if c["correct"]),
            "marked": len(marked),
            "correct_marked": sum(1 for c in marked if c["correct"]),
            "median_shrink": median([c["set"].get("shrink") for c in found]),
            "median_shrink_vs_twin": median([c.get("shrink_vs_twin") for c in found]),
        }
    marked = [c for c in cases if c.get("marked")]
    unmarked = [c for c in cases if c["effect"] != "none" and c.get("marked") is False]
    false_gap = [c for c in unmarked if c["top1"] not in ("none", c["effect"])]
    found = [c for c in cases if c.get("correct") and c["effect"] != "none"]
    cd0 = []
    for c in cases:
        tru = c.get("true_cd0")
        for which in ("set", "twin"):
            fit = c.get(which, {}).get("cd0")
            if tru and fit and not (which == "twin" and c["effect"] == "none"):
                cd0.append({"effect": c["effect"], "which": which, "type": c["type"], "true": tru, "fit": fit,
                            "rel": fit / tru - 1.0})
    free = [x["rel"] for x in cd0 if x["which"] == "twin" or x["effect"] == "none"]
    withfx = [x["rel"] for x in cd0 if x["which"] == "set" and x["effect"] != "none"]
    return {
        "rows": rows,
        "top1_correct_where_marked": [sum(1 for c in marked if c["correct"]), len(marked)],
        "no_false_gap_where_unmarked": [len(unmarked) - len(false_gap), len(unmarked)],
        "false_gaps": [{"effect": c["effect"], "set": c["set_index"], "read": c["top1"]} for c in false_gap],
        "median_shrink_where_found": median([c["set"].get("shrink") for c in found]),
        "median_shrink_vs_twin_where_found": median([c.get("shrink_vs_twin") for c in found]),
        "found": len(found),
        "cd0_rel_error_effect_free": {"median": median(free), "median_abs": median([abs(x) for x in free]),
                                      "n": len(free)},
        "cd0_rel_error_with_effect": {"median": median(withfx), "median_abs": median([abs(x) for x in withfx]),
                                      "n": len(withfx)},
        "failures": [{"effect": c["effect"], "set": c["set_index"], "type": c["type"],
                      "stage": stage, "rc": c[stage]["rc"], "stderr": c[stage].get("stderr", "")}
                     for c in cases for stage in ("sim", "twin_sim", "set", "twin", "oracle")
                     if stage in c and c[stage].get("rc") not in (0, None)],
    }


def markdown(study, cases, summary, effects):
    cols = list(EFFECTS) + ["failed"]
    used = [c for c in cols if c in effects or any(x["top1"] == c for x in cases)]
    L = ["# ste_gap blind study on independently simulated flights", ""]
    st = study
    L.append(f"Flights simulated by `validation/openap_sim/simulate.py` (OpenAP {st['openap']} physics, its own "
             "effect forms and ADS-B observation model, no code shared with ste_sim), diagnosed by "
             f"`ste_gap` ({st['ste_gap_version']}) with `{' '.join(st['ste_gap_args'])}`, without being told "
             "the effect.")
    L.append("")
    L.append(f"- sets per effect: {st['sets_per_effect']}, flights per set: {st['flights']}, seed: {st['seed']}, "
             f"effect strength: {st.get('strength', 1.0):g} (the simulator's `--strength`)")
    L.append(f"- types (cycled): {', '.join(st['types'])}")
    L.append("- mark: base misfit per step above the baseline's by > 2.5 standard errors of the "
             "per-flight differences (paired: the same flights; unpaired from both gap "
             "standard errors where the two kept different flights) and > 5 % of the baseline's; `none` sets count "
             "as marked. The baseline is the effect-free twin (the same flights without the effect), or for "
             "`" + "`, `".join(ORACLE_EFFECTS) + "` the oracle: the same set refitted with the true thrust level "
             "held, since without the effect the twin flies a slower climb, whose misfit is lower at the same noise")
    L.append("- shrink: ste_gap's `verdict.shrink`; vs baseline: (misfit before - after) / (misfit before - "
             "baseline's misfit before); medians over the sets whose effect was named")
    L.append("")
    L.append("## Confusion matrix (rows: true effect, columns: top-1 diagnosis)")
    L.append("")
    head = ["true \\ read"] + used + ["sets", "correct", "leaves a mark", "correct where marked",
                                      "median shrink", "median shrink vs baseline"]
    L.append("| " + " | ".join(head) + " |")
    L.append("|" + "---|" * len(head))
    for e in effects:
        cs = [c for c in cases if c["effect"] == e]
        r = summary["rows"][e]
        cells = [e] + [str(sum(1 for c in cs if c["top1"] == col)) or "0" for col in used]
        cells += [str(r["sets"]), f"{r['correct']}/{r['sets']}", f"{r['marked']}/{r['sets']}",
                  f"{r['correct_marked']}/{r['marked']}" if r["marked"] else "-",
                  f(r["median_shrink"]), f(r["median_shrink_vs_twin"])]
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    L.append("## Summary")
    L.append("")
    a, b = summary["top1_correct_where_marked"]
    L.append(f"- top-1 correct where the effect leaves a mark: {a}/{b}" + (f" ({a / b:.0%})" if b else ""))
    a, b = summary["no_false_gap_where_unmarked"]
    fg = summary["false_gaps"]
    L.append(f"- no false gap where nothing leaves a mark: {a}/{b} unmarked sets read `none` or their own effect"
             + (" (false: " + ", ".join(f"{x['effect']} set {x['set']} read {x['read']}" for x in fg) + ")"
                if fg else ""))
    L.append(f"- median shrink where found ({summary['found']} sets): ste_gap's {f(summary['median_shrink_where_found'])}, "
             f"against the baseline {f(summary['median_shrink_vs_twin_where_found'])}")
    ef, wf = summary["cd0_rel_error_effect_free"], summary["cd0_rel_error_with_effect"]
    L.append(f"- base fit's C_D0 against the true (OpenAP) clean C_D0: effect-free sets (`none` and twins, n = "
             f"{ef['n']}) median error {f(ef['median'], '+.1%')}, median |error| {f(ef['median_abs'], '.1%')}; "
             f"sets with an effect (n = {wf['n']}) median {f(wf['median'], '+.1%')}, median |error| "
             f"{f(wf['median_abs'], '.1%')}")
    if summary["failures"]:
        L.append(f"- failures: {len(summary['failures'])} (below)")
    L.append("")
    L.append("## Sets")
    L.append("")
    L.append("| effect | set | type | seed | verdict | basis | mark | misfit set / baseline | excess / se | shrink | "
             "shrink vs baseline | C_D0 true | C_D0 set | C_D0 twin | ste_gap s |")
    L.append("|" + "---|" * 15)
    for c in cases:
        s, t = c.get("set", {}), c.get("twin", {})
        verdict = ",".join(s.get("verdict") or []) if not c["failed"] else f"failed ({s.get('rc')})"
        mark = {True: "yes", False: "no", None: "?"}[c.get("marked")]
        ms = f(s.get("misfit_before"), ".3f")
        b = c.get(c.get("mark_against", "twin"), {})
        mt = (f(b.get("misfit_before"), ".3f") + (" (oracle)" if c.get("mark_against") == "oracle" else "")
              if c["effect"] != "none" else "-")
        L.append(f"| {c['effect']} | {c['set_index']} | {c['type']} | {c['seed']} | {verdict} | {s.get('basis') or '-'} | "
                 f"{mark} | {ms} / {mt} | {f(c.get('excess_z'), '.1f')} | {f(s.get('shrink'))} | "
                 f"{f(c.get('shrink_vs_twin'))} | {f(c.get('true_cd0'), '.4f')} | {f(s.get('cd0'), '.4f')} | "
                 f"{f(t.get('cd0'), '.4f') if c['effect'] != 'none' else '-'} | {f(s.get('seconds'), '.0f')} |")
    if summary["failures"]:
        L.append("")
        L.append("## Failures")
        L.append("")
        for x in summary["failures"]:
            err = x["stderr"].replace("\n", " ").replace("|", "/")[:300]
            L.append(f"- {x['effect']} set {x['set']} ({x['type']}), {x['stage']}: exit {x['rc']}" +
                     (f": {err}" if err else ""))
    L.append("")
    return "\n".join(L)


def ste_gap_version(path):
    try:
        out = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=60).stdout
    except (OSError, subprocess.TimeoutExpired):
        return "version unknown"
    lines = out.strip().splitlines()
    ver = lines[0] if lines else "version unknown"
    commit = next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("commit:")), None)
    return f"{ver}, commit {commit}" if commit else ver


def openap_version(python):
    try:
        out = subprocess.run([python, "-c", "import importlib.metadata as m; print(m.version('openap'))"],
                             capture_output=True, text=True, timeout=120).stdout.strip()
        return out or "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def prepare_work(work):
    if os.path.exists(work):
        if not os.path.isdir(work):
            raise SystemExit(f"gap_blind_study.py: --work {work} is not a directory")
        if os.listdir(work) and not os.path.exists(os.path.join(work, MARKER)):
            raise SystemExit(f"gap_blind_study.py: --work {work} is not empty and was not made by this script")
    os.makedirs(work, exist_ok=True)
    open(os.path.join(work, MARKER), "w").close()


def main():
    ap = argparse.ArgumentParser(description="Blind study of ste_gap on flights of the independent OpenAP "
                                             "simulator (validation/openap_sim).")
    ap.add_argument("--ste-gap", required=True, help="the ste_gap binary")
    ap.add_argument("--python", default=sys.executable,
                    help="Python with openap for the simulator (default: this one)")
    ap.add_argument("--sets-per-effect", type=int, default=2)
    ap.add_argument("--flights", type=int, default=6, help="flights per set")
    ap.add_argument("--seed", type=int, default=1, help="base seed; each set's seed is derived from it")
    ap.add_argument("--work", required=True, help="work directory (simulated sets, ste_gap outputs, results)")
    ap.add_argument("--effects", default=",".join(EFFECTS), help="effects, comma-separated (default: all)")
    ap.add_argument("--types", default=",".join(DEFAULT_TYPES), help="aircraft types, cycled over the sets")
    ap.add_argument("--markdown", help="Markdown page (default WORK/blind_study.md)")
    ap.add_argument("--json", help="JSON of all cases (default WORK/blind_study.json)")
    ap.add_argument("--threads", type=int, default=1,
                    help="OpenMP threads of each ste_gap run (OMP_NUM_THREADS, default 1)")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per simulator or ste_gap run")
    ap.add_argument("--no-fuel-burn", action="store_true",
                    help="pass --no-fuel-burn to ste_gap (base model with constant mass, as the simulator's "
                         "baseline)")
    ap.add_argument("--strength", type=float, default=1.0,
                    help="the simulator's --strength: each effect's size times this (default 1)")
    ap.add_argument("--long-gaps", action="store_true",
                    help="let the simulator give about one flight in five a 10-30 s reception gap")
    args = ap.parse_args()
    effects = parse_list(args.effects, EFFECTS, "effects")
    types = [t.upper() for t in parse_list(args.types, None, "types")]
    if args.sets_per_effect < 1 or args.flights < 1:
        raise SystemExit("gap_blind_study.py: --sets-per-effect and --flights must be at least 1")
    if not (os.path.isfile(args.ste_gap) and os.access(args.ste_gap, os.X_OK)):
        raise SystemExit(f"gap_blind_study.py: --ste-gap {args.ste_gap} is not an executable file")
    if not os.path.isfile(SIMULATOR):
        raise SystemExit("gap_blind_study.py: validation/openap_sim/simulate.py is missing")
    args.work = os.path.abspath(args.work)
    prepare_work(args.work)
    env = dict(os.environ, OMP_NUM_THREADS=str(args.threads))
    gap_args = ["ste_gap", "--quiet", "--thrust-calibration", "none", "--type", "TYPE", "--out", "DIR"] + \
               (["--no-fuel-burn"] if args.no_fuel_burn else []) + ["<set>/*.csv"]
    study = {"sets_per_effect": args.sets_per_effect, "flights": args.flights, "seed": args.seed,
             "types": types, "effects": effects, "long_gaps": args.long_gaps, "strength": args.strength, "ste_gap_version": ste_gap_version(args.ste_gap),
             "ste_gap_args": gap_args, "openap": openap_version(args.python), "threads": args.threads}
    total = len(effects) * args.sets_per_effect
    cases, k = [], 0
    t_start = time.time()
    for ei, effect in enumerate(effects):
        for j in range(args.sets_per_effect):
            typecode = types[k % len(types)]
            k += 1
            # distinct, reproducible seeds per (effect, set); the twin uses the same one
            seed = args.seed * 100003 + EFFECTS.index(effect) * 1009 + j
            rel = os.path.join(effect, f"set{j}")
            base = os.path.join(args.work, rel)
            if os.path.isdir(base):
                shutil.rmtree(base)
            os.makedirs(base)
            case = {"effect": effect, "set_index": j, "type": typecode, "seed": seed, "dir": rel}
            t0 = time.time()
            try:
                data, gap = os.path.join(base, "data"), os.path.join(base, "gap")
                case["sim"] = simulate(args, effect, typecode, seed, data, twin=False)
                if case["sim"]["rc"] == 0:
                    with open(os.path.join(data, "truth.json"), encoding="utf-8") as fh:
                        truth = json.load(fh)
                    case["true_cd0"] = truth["drag_polar"]["cd0"]
                    case["true_k"] = truth["drag_polar"]["k"]
                    case["effect_parameters"] = truth["effect_parameters"]
                    case["set"] = diagnose(args, data, gap, typecode, env)
                else:
                    case["set"] = {"rc": "simulator failed"}
                if effect != "none":
                    twin, tgap = os.path.join(base, "twin"), os.path.join(base, "twin_gap")
                    case["twin_sim"] = simulate(args, effect, typecode, seed, twin, twin=True)
                    case["twin"] = (diagnose(args, twin, tgap, typecode, env) if case["twin_sim"]["rc"] == 0
                                    else {"rc": "simulator failed"})
                if effect in ORACLE_EFFECTS and case["sim"]["rc"] == 0:
                    level = case["effect_parameters"]["thrust_level"]
                    case["oracle"] = diagnose(args, data, os.path.join(base, "oracle_gap"), typecode, env,
                                              thrust=("--thrust-factor-prior", f"{level!r},0"), candidates="thrust")
                judge(case)
            except Exception as e:  # a broken case is a recorded failure, never the end of the study
                case["error"] = scrub(f"{type(e).__name__}: {e}", args.work)
                case.setdefault("set", {})["rc"] = case["set"].get("rc", "error")
                judge(case)
                case["failed"] = True
                case["top1"] = "failed"
            cases.append(case)
            mark = {True: "mark", False: "no mark", None: "mark ?"}[case.get("marked")]
            z = case.get("excess_z")
            log(f"[{k}/{total}] {effect} set {j} {typecode} seed {seed}: read "
                f"{','.join(case['set'].get('verdict') or []) or case['top1']}"
                f"{' (rc ' + str(case['set'].get('rc')) + ')' if case['set'].get('rc') != 0 else ''}, {mark}"
                f"{'' if z is None else f' ({z:.1f} se)'}, shrink {f(case['set'].get('shrink'))}, "
                f"vs twin {f(case.get('shrink_vs_twin'))}, C_D0 {f(case['set'].get('cd0'), '.4f')} "
                f"(true {f(case.get('true_cd0'), '.4f')}), {time.time() - t0:.0f} s")
    summary = summarise(cases, effects)
    study["seconds"] = time.time() - t_start
    out_json = args.json or os.path.join(args.work, "blind_study.json")
    with open(out_json, "w", encoding="utf-8") as fh:
        json.dump({"study": study, "summary": summary, "cases": cases}, fh, indent=1)
    page = markdown(study, cases, summary, effects)
    out_md = args.markdown or os.path.join(args.work, "blind_study.md")
    with open(out_md, "w", encoding="utf-8") as fh:
        fh.write(page)
    a, b = summary["top1_correct_where_marked"]
    log(f"done in {study['seconds']:.0f} s: top-1 correct where marked {a}/{b}; "
        f"written {os.path.relpath(out_md)} and {os.path.relpath(out_json)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
