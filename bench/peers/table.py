"""Collects the peer benchmark's results (one JSON per run) into one Markdown table.

  python table.py RESULTS_DIR OUT.md

Each run file RESULTS_DIR/runs/<case>__<tool>__<config>.json holds the peer's
result (peer_*.py) or, for the engine, the path of ste_fit's summary.json; the
runner adds status, cap, wall time and peak memory (from /usr/bin/time -v).
"""
import glob
import json
import math
import os
import platform
import subprocess
import sys


def fmt(v, spec=".3g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return format(v, spec)


def engine_result(meta):
    """ste_fit's summary.json in the peers' result shape."""
    with open(meta["summary"]) as f:
        s = json.load(f)
    t = s["timing"]
    r = {"wall_s": t["total_s"], "sampling_s": t.get("sampling_s"), "compile_s": 0.0, "map_s": t.get("map_s")}
    post = s.get("posterior") or {}
    for v in ("cd0", "e"):
        p = post.get(v)
        if p:
            r[v] = {"mean": p["mean"], "sd": p["sd"], "ess_bulk": p["ess_bulk"], "ess_tail": p["ess_tail"],
                    "rhat": p["rhat"]}
        else:
            r[v] = {"mean": s["map"][v], "sd": s["map"][v + "_sd"]}
    d = s.get("diagnostics") or {}
    tot = d.get("totals") or {}
    ev = tot.get("gradient_evaluations", tot.get("evaluations"))
    if ev is None and d.get("chains"):
        ev = sum(c.get("gradient_evaluations", c.get("evaluations", 0)) for c in d["chains"])
    r["leapfrogs"] = ev
    if ev and r["sampling_s"]:
        r["grad_per_s"] = ev / r["sampling_s"]
    r["divergences"] = tot.get("divergences")
    return r


def main():
    rdir, out_md = sys.argv[1], sys.argv[2]
    runs = []
    for path in sorted(glob.glob(os.path.join(rdir, "runs", "*.json"))):
        with open(path) as f:
            meta = json.load(f)
        res = None
        if meta.get("status") == "ok":
            try:
                if meta["tool"].startswith("ste_fit"):
                    res = engine_result(meta)
                else:
                    with open(meta["result"]) as f:
                        res = json.load(f)
            except (OSError, KeyError, ValueError) as e:
                meta["status"] = f"no result ({e})"
        runs.append((meta, res))

    truth = {}
    tpath = os.path.join(rdir, "truth.json")
    if os.path.exists(tpath):
        with open(tpath) as f:
            truth = json.load(f)

    lines = []
    cases = []
    for meta, _ in runs:
        if meta["case"] not in cases:
            cases.append(meta["case"])
    lines.append("| case | tool | setting | status | total s | sampling s | compile/JIT s | ESS/s C_D0 bulk, tail "
                 "| ESS/s e bulk, tail | gradients/s | peak MB | C_D0 mean ± sd | e mean ± sd |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    best = {}
    for case in cases:
        for meta, res in runs:
            if meta["case"] != case or meta.get("kind") == "map":  # MAP runs: their own table below
                continue
            status = meta["status"]
            row = [case, meta["tool"], meta["setting"], status]
            if res is None:
                row += ["—"] * 9
                if status == "timeout":
                    row[3] = f"did not finish in {meta['cap_min']:g} min"
            else:
                samp = res.get("sampling_s")
                wall = meta.get("wall_s") or res.get("wall_s")
                row += [fmt(wall, ".1f"), fmt(samp, ".1f"), fmt(res.get("compile_s"), ".1f")]
                for v in ("cd0", "e"):
                    p = res.get(v, {})
                    if samp and "ess_bulk" in p:
                        row.append(f"{fmt(p['ess_bulk'] / samp, '.1f')}, {fmt(p['ess_tail'] / samp, '.1f')}")
                    else:
                        row.append("—")
                row += [fmt(res.get("grad_per_s"), ".3g"), fmt(meta.get("peak_mb"), ".0f")]
                for v, spec in (("cd0", ".4f"), ("e", ".3f")):
                    p = res.get(v, {})
                    row.append(f"{fmt(p.get('mean'), spec)} ± {fmt(p.get('sd'), spec)}" if p else "—")
                if samp and "ess_bulk" in res.get("cd0", {}):
                    ess_s = min(res["cd0"]["ess_bulk"], res["e"]["ess_bulk"]) / samp
                    best[(case, meta["tool"], meta["setting"])] = ess_s
                if res.get("map_s") is not None and meta.get("kind") == "map":
                    best[(case, meta["tool"], "map")] = res["map_s"]
            lines.append("| " + " | ".join(row) + " |")

    # Ratios: the engine's single-threaded row against each peer's, per case.
    ratio = ["", "| case | engine (1 thread) vs | min-ESS/s ratio (C_D0, e bulk) | target |", "|---|---|---|---|"]
    for case in cases:
        eng = best.get((case, "ste_fit", "1 thread"))
        for tool, target in (("PyMC", 30), ("NumPyro", 5), ("Stan", None)):
            keys = [k for k in best if k[0] == case and k[1] == tool and k[2] != "map"]
            if eng is None or not keys:
                continue
            peer = best[keys[0]]
            r = eng / peer
            tgt = f">= {target}x: {'met' if r >= target else 'missed'}" if target else "—"
            ratio.append(f"| {case} | {tool} ({keys[0][2]}) | {r:.1f}x | {tgt} |")
    maps = ["", "| case | ste_fit --map-only | MAP s | PyMC find_MAP s (with its compile) | ratio | target >= 100x |",
            "|---|---|---|---|---|---|"]
    for case in cases:
        p = next((m for m, r in runs if m["case"] == case and m["tool"] == "PyMC" and m.get("kind") == "map"), None)
        for e in (m for m, r in runs if m["case"] == case and m["tool"] == "ste_fit" and m.get("kind") == "map"
                  and r is not None):
            er = engine_result(e)
            label = "with the global start (default)" if e["setting"] == "1 thread" else e["setting"]
            if not p or p["status"] != "ok":
                cap = f"did not finish in {p['cap_min']:g} min" if p else "—"
                maps.append(f"| {case} | {label} | {er['map_s']:.3f} (C_D0 {er['cd0']['mean']:.4f}) | {cap} | — | — |")
                continue
            with open(p["result"]) as f:
                pr = json.load(f)
            r = pr["map_s"] / er["map_s"]
            maps.append(f"| {case} | {label} | {er['map_s']:.3f} (C_D0 {er['cd0']['mean']:.4f}) | {pr['map_s']:.1f} "
                        f"(C_D0 {pr['cd0']:.4f}) | {r:.0f}x | {'met' if r >= 100 else 'missed'} |")

    agree = ["", "| agreement (engine export) | peer | logp(A) - logp(B) rel. error | gradient max rel. error |",
             "|---|---|---|---|"]
    for path in sorted(glob.glob(os.path.join(rdir, "agree", "*.json"))):
        with open(path) as f:
            a = json.load(f)
        if "grad_max_rel_err" in a:
            agree.append(f"| {a['case']} ({a['n_parameters']} parameters) | {a['peer']} | {a['logp_diff_rel_err']:.1e} "
                         f"| {a['grad_max_rel_err']:.1e} |")
        else:
            agree.append(f"| {a['case']} | {a['peer']} | {a.get('status', 'failed')} | |")

    machine = []
    try:
        model = next(l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True)
                     .stdout.splitlines() if l.startswith("Model name"))
    except (StopIteration, OSError):
        model = platform.processor()
    machine.append(f"Machine: {model}, {os.cpu_count()} logical cores, Python {platform.python_version()}.")
    vpath = os.path.join(rdir, "versions.txt")
    if os.path.exists(vpath):
        with open(vpath) as f:
            machine.append("Versions: " + f.read().strip().replace("\n", ", ") + ".")
    if truth:
        machine.append(f"Truth: C_D0 {truth['cd0']}, e {truth['e']}.")
    settings = os.path.join(rdir, "settings.txt")
    if os.path.exists(settings):
        with open(settings) as f:
            machine.append("Settings: " + f.read().strip() + ".")
    text = "\n".join(machine) + "\n\n" + "\n".join(lines + agree + ratio + maps) + "\n"
    with open(out_md, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
