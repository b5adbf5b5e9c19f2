#!/usr/bin/env python3
"""Check the level of the maximum-climb thrust model against an A320 flight recorder's fuel flow.

An independent check of the thrust level f (T_actual = f * T_max) that uses no drag polar from outside:
the drag polar and the fuel consumption level are estimated from the same flight, then the thrust
implied by the recorded fuel flow is compared with the engine's own maximum-climb thrust model.

Data
  --full   the whole flight (default data/recorder/A320_qar2023_full.csv.gz), 1 Hz, columns timestamp,
           typecode, altitude (ft, pressure altitude), groundspeed (kt), vertical_rate (ft/min), TAS (kt),
           mass (kg, recorded gross weight), fuelflow (kg/h PER ENGINE; the A320 has two engines).
  --climb  the climb window (default data/recorder/A320_qar2023_climb.csv, same columns): only its time
           range is used to select the climb rows of the full flight, so that the smoothing and the
           derivatives near the window's edges see real neighbours.

Method
  1. ISA from pressure altitude h (m): troposphere T = T0 - L h, p = p0 (T/T0)^(g/(L R)); isothermal layer
     (11-20 km) T = 216.65 K, p = p11 exp(-g (h - 11000) / (R T11)); rho = p / (R T); a = sqrt(1.4 R T);
     M = TAS / a; theta = T / T0 (T0 = 288.15 K, p0 = 101325 Pa, L = 0.0065 K/m, R = 287.05287 J/(kg K)).
  2. Thrust-specific fuel consumption c(M, theta) = c0 (1 + b M) sqrt(theta) (b: --tsfc-mach-slope,
     default 1).  ff = 2 * fuelflow / 3600 (kg/s, both engines).  T_ff = ff / c(M, theta).
  3. Energy balance per second: T - D = m (dV/dt + g sin gamma), sin gamma = VS / TAS,
     D = q S (C_D0 + k C_L^2), C_L = m g cos gamma / (q S), q = rho TAS^2 / 2, S = 124 m^2, g = 9.80665.
     dV/dt: central differences (numpy.gradient) of TAS smoothed by a centred 9-s running mean (the
     recorded TAS is quantised; 9 s removes the step noise and keeps the climb's accelerations).
     VS is the recorded vertical rate, unsmoothed (it is already a filtered signal).
  4. Two segments of the same flight: (a) the climb rows inside the climb window with 3,000 ft <= h <=
     10,000 ft; (b) cruise: rows above 25,000 ft with |VS| < 100 ft/min and |dV/dt| < 0.02 m/s^2 where
     dV/dt is averaged over a centred 61-s window (the 1-s value swings by about that much in light
     turbulence; it is the 1-s value that enters the balance), in contiguous runs whose altitude
     stays within 100 ft of the run's median and that last >= 300 s.
     With x = ff / ((1 + b M) sqrt(theta)) and u = 1/c0 each row gives one linear equation
         x u - q S C_D0 - q S C_L^2 k = m (dV/dt + g sin gamma),
     solved for (u, C_D0) by weighted linear least squares with k held.  Each row of a segment has
     weight 1 / n_segment (rows scaled by its square root), so the climb (~150 rows) and the cruise
     (thousands) carry equal total weight.  The climb fixes the thrust minus drag (its m g sin gamma
     is large); the cruise (T = D) ties thrust to drag at another C_L, Mach and altitude: together they
     separate the fuel-flow scale from C_D0.  k is NOT identified by these two segments (each spans a
     narrow C_L range: clean climb ~0.5-0.8, cruise ~0.42-0.45; fitted freely it comes out at
     0.05-0.10 with a bootstrap sd of 0.06, e = 0.3-0.6) and f moves with it (about +0.04 per +0.01
     in k), so k comes from a prior on the Oswald factor, e ~ Normal(0.80, 0.05) (--e-prior; the
     factors OpenAP gives the bundled types span 0.77-0.86, the A320's is 0.80), k = 1/(pi A e):
     the point estimate holds e at the prior mean, and the bootstrap draws e from the prior.
     Climb rows: those ste_fit itself fits (in_fit = 1 in its steps.csv, step 5), so the grid points
     it leaves out as flown with flaps or slats out (C_L above 0.9 at MTOW) are left out here too.
  5. Thrust level: ste_fit --map-only --thrust-calibration none on the climb file writes steps.csv, whose
     thrust_N is the maximum-climb thrust T_max at each fitted step (f = 1 there).  Its rows with
     in_fit = 1 are matched to the QAR rows by timestamp (nearest second, at most 1 s apart) and kept
     when the QAR altitude is within 3,000-10,000 ft.  r = T_ff / T_max with T_ff = u x;
     f = mean(r) (also the median, and per 1,000-ft altitude band).
  Spread: a moving-block bootstrap with 30-s blocks (each segment's rows cut into consecutive 30-row
  blocks, resampled with replacement within the segment, the same number of blocks as it has); every
  replicate draws e from its prior, refits (u, C_D0) and recomputes f over its resampled climb blocks.
  The sd of each quantity over the replicates is reported (and the 2.5-97.5 % range).
  Diagnostics (printed, not used): f by 1,000-ft band and by 10-kt CAS band, and the slope of f over CAS
  (least squares of the per-row ratio on CAS, bootstrap sd over the climb blocks: is a speed slope of the
  thrust ratio needed besides the level?); f with k held at 0.030-0.045 (u and C_D0 refitted), and the
  fit with k free (the method of the first calibration, which gave f = 1.25 at e = 0.63).

Output
  A text report on stdout; with --csv FILE one calibration row in the columns of
  data/thrust_calibration.csv: factor = mean f for b = 1 (or the --tsfc-mach-slope given), log_sd = the
  larger of the bootstrap sd of log f and half the range of log f over b in {0.5, 1.0, 1.5}.

Exit codes: 0 fine, 65 bad data (missing columns, unparsable values, too few rows), 66 a missing file,
70 ste_fit failed.

How to run (from anywhere; defaults are relative to the repository):
  python3 scripts/calibrate_thrust_fuelflow.py [--csv out.csv] [--tsfc-mach-slope 1.0] [--ste-fit PATH]
"""

import argparse
import csv
import gzip
import io
import math
import os
import subprocess
import sys
import tempfile
from datetime import datetime

try:
    import numpy as np
except ImportError:  # the only third-party dependency: say so instead of a traceback
    sys.stderr.write("calibrate_thrust_fuelflow: needs numpy (pip install numpy)\n")
    sys.exit(69)

EX_DATAERR = 65
EX_NOINPUT = 66
EX_SOFTWARE = 70

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Physical constants and the type's geometry.
G = 9.80665
R_AIR = 287.05287
T0, P0, LAPSE = 288.15, 101325.0, 0.0065
H_TROPO = 11000.0
GAMMA_AIR = 1.4
S_WING = 124.0       # A320 reference wing area, m^2
ASPECT = 10.336      # A320 aspect ratio (for e = 1/(pi A k))
N_ENGINES = 2        # the fuelflow column is per engine

FT, KT, FPM = 0.3048, 1852.0 / 3600.0, 0.3048 / 60.0

CLIMB_BAND_FT = (3000.0, 10000.0)
CRUISE_MIN_FT = 25000.0
CRUISE_MAX_VS_FPM = 100.0
CRUISE_LEVEL_TOL_FT = 100.0
CRUISE_MIN_S = 300
CRUISE_MAX_ACCEL = 0.02   # m/s^2, on the centred one-minute mean of dV/dt
CRUISE_ACCEL_WINDOW_S = 61
SMOOTH_S = 9              # centred running mean of TAS before differentiating
BLOCK_S = 30              # bootstrap block length (rows at 1 Hz)
B_GRID = (0.5, 1.0, 1.5)
E_PRIOR = (0.80, 0.05)    # Oswald factor prior (mean, sd): OpenAP's factors of the bundled types, 0.77-0.86
E_RANGE = (0.6, 1.0)      # its truncation

COLUMNS = ("timestamp", "altitude", "vertical_rate", "TAS", "mass", "fuelflow")


class Fail(Exception):
    """A user-facing error with its exit code."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


# ----------------------------------------------------------------------------------------------- input

def parse_time(text):
    """Epoch seconds from an ISO 8601 timestamp ('2023-03-29 16:21:44+00:00' or '...T16:21:44.000Z')."""
    t = text.strip().replace("Z", "+00:00")
    return datetime.fromisoformat(t).timestamp()


def read_trajectory(path):
    """The QAR columns as float arrays (timestamp as epoch seconds)."""
    if not os.path.isfile(path):
        raise Fail(EX_NOINPUT, f"missing file: {path}")
    opener = gzip.open if path.endswith(".gz") else open
    try:
        with opener(path, "rt", newline="") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise Fail(EX_DATAERR, f"{path}: cannot read as CSV ({exc})")
    if not rows:
        raise Fail(EX_DATAERR, f"{path}: no data rows")
    missing = [c for c in COLUMNS if c not in rows[0]]
    if missing:
        raise Fail(EX_DATAERR, f"{path}: missing column(s) {', '.join(missing)}")
    out = {}
    for c in COLUMNS:
        try:
            conv = parse_time if c == "timestamp" else float
            out[c] = np.array([conv(r[c]) for r in rows], dtype=float)
        except (TypeError, ValueError) as exc:
            raise Fail(EX_DATAERR, f"{path}: column {c}: unparsable value ({exc})")
    if np.any(np.diff(out["timestamp"]) <= 0):
        raise Fail(EX_DATAERR, f"{path}: timestamps are not strictly increasing")
    return out


def read_steps(path):
    """ste_fit's steps.csv: timestamp, thrust_N, in_fit."""
    if not os.path.isfile(path):
        raise Fail(EX_SOFTWARE, f"ste_fit wrote no {path}")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    need = ("timestamp", "thrust_N", "in_fit")
    if not rows or any(c not in rows[0] for c in need):
        raise Fail(EX_DATAERR, f"{path}: needs the columns {', '.join(need)}")
    try:
        return (np.array([parse_time(r["timestamp"]) for r in rows]),
                np.array([float(r["thrust_N"]) for r in rows]),
                np.array([int(float(r["in_fit"])) for r in rows]))
    except ValueError as exc:
        raise Fail(EX_DATAERR, f"{path}: unparsable value ({exc})")


def run_ste_fit(binary, climb_path, typecode):
    """T_max per step from the engine itself (uncalibrated maximum-climb thrust, f = 1)."""
    if not os.path.isfile(binary):
        raise Fail(EX_NOINPUT, f"missing file: {binary} (build ste_fit, or give --ste-fit PATH)")
    with tempfile.TemporaryDirectory(prefix="ste_tsfc_") as tmp:
        cmd = [binary, climb_path, "--type", typecode, "--map-only", "--thrust-calibration", "none",
               "--out", tmp]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise Fail(EX_SOFTWARE, f"ste_fit failed (exit {proc.returncode}): {' '.join(cmd)}\n"
                                    f"{proc.stderr.strip()}")
        return read_steps(os.path.join(tmp, "steps.csv"))


# ------------------------------------------------------------------------------------------- physics

def isa(h_m):
    """ISA temperature (K), pressure (Pa), density (kg/m^3) up to 20 km."""
    h = np.asarray(h_m, dtype=float)
    t_trop = T0 - LAPSE * np.minimum(h, H_TROPO)
    p_trop = P0 * (t_trop / T0) ** (G / (LAPSE * R_AIR))
    above = np.maximum(h - H_TROPO, 0.0)
    p = p_trop * np.exp(-G * above / (R_AIR * t_trop))  # t_trop is 216.65 K at and above 11 km
    return t_trop, p, p / (R_AIR * t_trop)


def cas_from_tas(tas, p, rho):
    """Calibrated airspeed (m/s) from TAS by the compressible (subsonic) pitot relation."""
    rho0 = P0 / (R_AIR * T0)
    qc = p * ((1.0 + (GAMMA_AIR - 1) / (2 * GAMMA_AIR) * rho / p * tas ** 2) ** (GAMMA_AIR / (GAMMA_AIR - 1)) - 1.0)
    return np.sqrt(2 * GAMMA_AIR / (GAMMA_AIR - 1) * P0 / rho0 * ((qc / P0 + 1.0) ** ((GAMMA_AIR - 1) / GAMMA_AIR) - 1.0))


def running_mean(x, n):
    """Centred n-point running mean; the ends use the points available (no zero padding)."""
    kernel = np.ones(n)
    num = np.convolve(x, kernel, mode="same")
    den = np.convolve(np.ones_like(x), kernel, mode="same")
    return num / den


def derive(traj):
    """Per-row quantities of the energy balance."""
    h = traj["altitude"] * FT
    tas = traj["TAS"] * KT
    vs = traj["vertical_rate"] * FPM
    temp, p, rho = isa(h)
    mach = tas / np.sqrt(GAMMA_AIR * R_AIR * temp)
    theta = temp / T0
    # Differentiate against the actual time stamps: a dropped second must not double an acceleration.
    dvdt = np.gradient(running_mean(tas, SMOOTH_S), traj["timestamp"])
    with np.errstate(divide="ignore", invalid="ignore"):
        sin_g = np.clip(np.where(tas > 1.0, vs / tas, 0.0), -1.0, 1.0)
    cos_g = np.sqrt(1.0 - sin_g ** 2)
    q = 0.5 * rho * tas ** 2
    m = traj["mass"]
    with np.errstate(divide="ignore", invalid="ignore"):
        cl = m * G * cos_g / (q * S_WING)
    return dict(t=traj["timestamp"], h_ft=traj["altitude"], tas=tas, vs_fpm=traj["vertical_rate"],
                mach=mach, theta=theta, p=p, rho=rho, q=q, m=m, cl=cl, dvdt=dvdt, sin_g=sin_g,
                ff=N_ENGINES * traj["fuelflow"] / 3600.0,
                rhs=m * (dvdt + G * sin_g))


# ------------------------------------------------------------------------------------------ segments

def runs(mask):
    """(start, stop) index pairs of the contiguous True runs of mask."""
    edges = np.diff(np.concatenate(([0], mask.astype(int), [0])))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def climb_rows(d, climb):
    t0, t1 = climb["timestamp"][0], climb["timestamp"][-1]
    sel = (d["t"] >= t0) & (d["t"] <= t1) & (d["h_ft"] >= CLIMB_BAND_FT[0]) & (d["h_ft"] <= CLIMB_BAND_FT[1])
    return np.flatnonzero(sel)


def cruise_runs(d):
    """Index arrays of the steady level cruise runs."""
    # Cruise turbulence moves the 1-s dV/dt by +-0.02 m/s^2 (it stays in the balance, as noise); what
    # must be excluded is a sustained speed change, hence the test on a one-minute mean.
    accel_1min = running_mean(d["dvdt"], CRUISE_ACCEL_WINDOW_S)
    cand = ((d["h_ft"] > CRUISE_MIN_FT) & (np.abs(d["vs_fpm"]) < CRUISE_MAX_VS_FPM)
            & (np.abs(accel_1min) < CRUISE_MAX_ACCEL) & (d["ff"] > 0))
    out = []
    for a, b in runs(cand):
        if b - a < CRUISE_MIN_S:
            continue
        # The level is the run's median altitude; rows off it split the run.
        level = np.median(d["h_ft"][a:b])
        on = np.abs(d["h_ft"][a:b] - level) <= CRUISE_LEVEL_TOL_FT
        for c, e in runs(on):
            if e - c >= CRUISE_MIN_S:
                out.append(np.arange(a + c, a + e))
    return out


def blocks_of(index_runs):
    """Consecutive BLOCK_S-row blocks of each run (a short remainder is its own block)."""
    out = []
    for idx in index_runs:
        out.extend(idx[i:i + BLOCK_S] for i in range(0, len(idx), BLOCK_S))
    return out


# ------------------------------------------------------------------------------------------- fitting

def design(d, idx, b):
    x = d["ff"][idx] / ((1.0 + b * d["mach"][idx]) * np.sqrt(d["theta"][idx]))
    qs = d["q"][idx] * S_WING
    return np.column_stack([x, -qs, -qs * d["cl"][idx] ** 2]), d["rhs"][idx], x


def fit(d, climb_idx, cruise_idx, b):
    """(u, C_D0, k): each segment's rows weighted 1/n_segment."""
    parts = []
    for idx in (climb_idx, cruise_idx):
        a, y, _ = design(d, idx, b)
        w = np.sqrt(1.0 / len(idx))
        parts.append((a * w, y * w))
    a = np.vstack([p[0] for p in parts])
    y = np.concatenate([p[1] for p in parts])
    # Columns differ by ~10 orders of magnitude (kg/s against N): scale them for a well-posed solve.
    scale = np.linalg.norm(a, axis=0)
    sol, *_ = np.linalg.lstsq(a / scale, y, rcond=None)
    return sol / scale


def ratio(d, idx, u, b, tmax):
    _, _, x = design(d, idx, b)
    return u * x / tmax


def fit_fixed_k(d, climb_idx, cruise_idx, b, k):
    """(u, C_D0) with k held: a diagnostic of how f leans on the weakly identified k."""
    parts = []
    for idx in (climb_idx, cruise_idx):
        a, y, _ = design(d, idx, b)
        w = np.sqrt(1.0 / len(idx))
        parts.append((a[:, :2] * w, (y - k * a[:, 2]) * w))
    a = np.vstack([p[0] for p in parts])
    y = np.concatenate([p[1] for p in parts])
    scale = np.linalg.norm(a, axis=0)
    sol, *_ = np.linalg.lstsq(a / scale, y, rcond=None)
    return sol / scale


def k_of(e):
    return 1.0 / (math.pi * ASPECT * e)


def draw_e(rng, e_prior):
    """One e from Normal(mean, sd) truncated to E_RANGE."""
    while True:
        e = rng.normal(*e_prior)
        if E_RANGE[0] <= e <= E_RANGE[1]:
            return e


def analyse(d, climb_idx, cruise_runs_idx, tmax_of, b, n_boot, rng, e_prior):
    """Point estimates (e at its prior mean) and block-bootstrap replicates (e drawn from its prior)
    for one TSFC Mach slope b."""
    cruise_idx = np.concatenate(cruise_runs_idx)
    k = k_of(e_prior[0])
    u, cd0 = fit_fixed_k(d, climb_idx, cruise_idx, b, k)
    r = ratio(d, climb_idx, u, b, tmax_of[climb_idx])
    est = dict(u=u, cd0=cd0, k=k, c0=1.0 / u, e=e_prior[0], f=r.mean(), f_median=np.median(r), r=r)
    cb = blocks_of([np.arange(len(climb_idx))])       # positions within climb_idx
    kb = blocks_of(cruise_runs_idx)                   # absolute rows of the cruise runs
    reps = []
    for _ in range(n_boot):
        ci = np.concatenate([cb[j] for j in rng.integers(0, len(cb), len(cb))])
        ki = np.concatenate([kb[j] for j in rng.integers(0, len(kb), len(kb))])
        rows = climb_idx[ci]
        eb = draw_e(rng, e_prior)
        ub, cd0b = fit_fixed_k(d, rows, ki, b, k_of(eb))
        fb = ratio(d, rows, ub, b, tmax_of[rows]).mean()
        reps.append((cd0b, k_of(eb), eb, 1.0 / ub, fb))
    est["boot"] = np.array(reps)
    return est


# -------------------------------------------------------------------------------------------- report

def spread(x):
    lo, hi = np.percentile(x, [2.5, 97.5])
    return f"sd {np.std(x, ddof=1):.4g}  [2.5-97.5 %: {lo:.4g}, {hi:.4g}]"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--full", default=os.path.join(REPO, "data/recorder/A320_qar2023_full.csv.gz"))
    ap.add_argument("--climb", default=os.path.join(REPO, "data/recorder/A320_qar2023_climb.csv"))
    ap.add_argument("--ste-fit", default=os.path.join(REPO, "build/apps/ste_fit"))
    ap.add_argument("--type", default="A320")
    ap.add_argument("--engine", default="CFM56-5B4")
    ap.add_argument("--tsfc-mach-slope", type=float, default=1.0, help="b in c = c0 (1 + b M) sqrt(theta)")
    ap.add_argument("--bootstrap", type=int, default=1000, help="bootstrap replicates (default 1000)")
    ap.add_argument("--seed", type=int, default=20230329)
    ap.add_argument("--e-prior", default=f"{E_PRIOR[0]},{E_PRIOR[1]}",
                    help="MEAN,SD of the Oswald factor's Normal prior (k is not identified by the flight)")
    ap.add_argument("--csv", help="write one calibration row (columns of data/thrust_calibration.csv)")
    args = ap.parse_args(argv)
    if args.bootstrap < 2:
        ap.error("--bootstrap must be at least 2")
    try:
        e_prior = tuple(float(x) for x in args.e_prior.split(","))
    except ValueError:
        e_prior = ()
    if len(e_prior) != 2 or not (E_RANGE[0] <= e_prior[0] <= E_RANGE[1]) or not (0.0 < e_prior[1] <= 0.2):
        ap.error(f"--e-prior must be MEAN,SD with MEAN in [{E_RANGE[0]}, {E_RANGE[1]}] and SD in (0, 0.2]")

    full = read_trajectory(args.full)
    climb = read_trajectory(args.climb)
    d = derive(full)

    climb_idx = climb_rows(d, climb)
    if len(climb_idx) < 2 * BLOCK_S:
        raise Fail(EX_DATAERR, f"{args.climb}: only {len(climb_idx)} rows of the full flight fall in its "
                               f"window within {CLIMB_BAND_FT[0]:.0f}-{CLIMB_BAND_FT[1]:.0f} ft")
    cruise = cruise_runs(d)
    if not cruise:
        raise Fail(EX_DATAERR, f"{args.full}: no steady level cruise of >= {CRUISE_MIN_S} s above "
                               f"{CRUISE_MIN_FT:.0f} ft")
    cruise_idx = np.concatenate(cruise)
    if np.any(d["ff"][climb_idx] <= 0) or np.any(d["m"][climb_idx] <= 0):
        raise Fail(EX_DATAERR, "non-positive fuel flow or mass in the climb window")

    # T_max at each climb row, from the engine's steps (nearest second).
    st_t, st_thrust, st_in = run_ste_fit(os.path.abspath(args.ste_fit), os.path.abspath(args.climb), args.type)
    keep = st_in == 1
    st_t, st_thrust = st_t[keep], st_thrust[keep]
    pos = np.clip(np.searchsorted(st_t, d["t"]), 1, len(st_t) - 1)
    near = np.where(np.abs(st_t[pos - 1] - d["t"]) <= np.abs(st_t[pos] - d["t"]), pos - 1, pos)
    matched = np.abs(st_t[near] - d["t"]) <= 1.0
    tmax_of = np.where(matched, st_thrust[near], np.nan)
    n_window = len(climb_idx)
    climb_idx = climb_idx[matched[climb_idx]]
    if len(climb_idx) < 2 * BLOCK_S:
        raise Fail(EX_DATAERR, f"only {len(climb_idx)} climb rows match an in-fit step of ste_fit")

    rng = np.random.default_rng(args.seed)
    results = {b: analyse(d, climb_idx, cruise, tmax_of, b, args.bootstrap, rng, e_prior)
               for b in sorted(set(B_GRID) | {args.tsfc_mach_slope})}
    main_b = args.tsfc_mach_slope
    res = results[main_b]

    cas_kt = cas_from_tas(d["tas"][climb_idx], d["p"][climb_idx], d["rho"][climb_idx]) / KT
    cas_band = (int(round(cas_kt.min() / 10.0) * 10), int(round(cas_kt.max() / 10.0) * 10))

    # ---- text report
    out = []
    out.append(f"Thrust level from fuel flow: {args.type} ({args.engine}), {os.path.relpath(args.full, REPO)}")
    out.append(f"  climb rows   {len(climb_idx)} ({n_window} in {CLIMB_BAND_FT[0]:.0f}-{CLIMB_BAND_FT[1]:.0f} ft, "
               f"{n_window - len(climb_idx)} without an in-fit ste_fit step), "
               f"CAS {cas_kt.min():.0f}-{cas_kt.max():.0f} kt, C_L {d['cl'][climb_idx].min():.2f}-"
               f"{d['cl'][climb_idx].max():.2f}, M {d['mach'][climb_idx].min():.2f}-{d['mach'][climb_idx].max():.2f}")
    lv = [np.median(d["h_ft"][c]) for c in cruise]
    out.append(f"  cruise rows  {len(cruise_idx)} in {len(cruise)} run(s) (levels {', '.join(f'{x:.0f}' for x in lv)} ft), "
               f"C_L {d['cl'][cruise_idx].min():.3f}-{d['cl'][cruise_idx].max():.3f}, "
               f"M {d['mach'][cruise_idx].min():.3f}-{d['mach'][cruise_idx].max():.3f}")
    out.append(f"  weights      each segment 1/2 (rows 1/n_segment); dV/dt: gradient of a centred {SMOOTH_S}-s "
               f"mean of TAS; bootstrap {args.bootstrap} x {BLOCK_S}-s blocks")
    out.append("")
    out.append(f"TSFC Mach slope b = {main_b:g}  (c = c0 (1 + b M) sqrt(theta)); e ~ Normal({e_prior[0]:g}, "
               f"{e_prior[1]:g}): the point at the mean, the replicates drawn from it")
    bt = res["boot"]
    out.append(f"  C_D0 = {res['cd0']:.5f}   {spread(bt[:, 0])}")
    out.append(f"  k    = {res['k']:.5f}   {spread(bt[:, 1])}")
    out.append(f"  e    = {res['e']:.4f}    {spread(bt[:, 2])}")
    out.append(f"  c0   = {res['c0']:.4e} kg/(N s) = {res['c0'] * 3600 * G:.4f} lb/(lbf h)   {spread(bt[:, 3])}")
    out.append(f"  f    = {res['f']:.4f} (mean), {res['f_median']:.4f} (median)   {spread(bt[:, 4])}")
    out.append(f"         sd of log f (bootstrap) {np.std(np.log(bt[:, 4]), ddof=1):.4f}")
    out.append("  f by altitude band (mean, median, rows):")
    h = d["h_ft"][climb_idx]
    for lo in range(int(CLIMB_BAND_FT[0]), int(CLIMB_BAND_FT[1]), 1000):
        sel = (h >= lo) & (h < lo + 1000) if lo + 1000 < CLIMB_BAND_FT[1] else (h >= lo) & (h <= lo + 1000)
        if sel.any():
            out.append(f"    {lo:5d}-{lo + 1000:5d} ft  {res['r'][sel].mean():.4f}  {np.median(res['r'][sel]):.4f}  {sel.sum():3d}")
    # The speed dependence: does the ratio change with CAS within the window (a slope the model would
    # need besides the level)? Least squares of r on (CAS - 230 kt) / 100 kt, with the block bootstrap's
    # spread over the climb rows (the cruise's u held: the slope is a property of the climb's shape).
    cas_rel = (cas_kt - 230.0) / 100.0
    slope, icept = np.polyfit(cas_rel, res["r"], 1)
    cb_pos = blocks_of([np.arange(len(climb_idx))])
    boot_slopes = []
    for _ in range(args.bootstrap):
        ci = np.concatenate([cb_pos[j] for j in rng.integers(0, len(cb_pos), len(cb_pos))])
        boot_slopes.append(np.polyfit(cas_rel[ci], res["r"][ci], 1)[0])
    slope_sd = float(np.std(boot_slopes, ddof=1))
    out.append("  f by CAS band (mean, rows):")
    for lo in range(int(cas_kt.min() // 10 * 10), int(cas_kt.max()) + 1, 10):
        sel = (cas_kt >= lo) & (cas_kt < lo + 10)
        if sel.any():
            out.append(f"    {lo:3d}-{lo + 10:3d} kt  {res['r'][sel].mean():.4f}  {sel.sum():3d}")
    out.append(f"  slope of f over CAS: {slope / icept:+.3f} per 100 kt relative to f(230 kt) = {icept:.4f} "
               f"(bootstrap sd {slope_sd / icept:.3f})")
    out.append("")
    out.append("Over the TSFC Mach slope b:")
    out.append("     b     C_D0       k        e       c0 (lb/lbf/h)  f mean  f median  sd(log f)")
    for b, r in results.items():
        out.append(f"  {b:4.2f}  {r['cd0']:.5f}  {r['k']:.5f}  {r['e']:.4f}  {r['c0'] * 3600 * G:.4f}         "
                   f"{r['f']:.4f}  {r['f_median']:.4f}    {np.std(np.log(r['boot'][:, 4]), ddof=1):.4f}")
    logf_grid = [math.log(results[b]["f"]) for b in B_GRID]
    sd_boot = float(np.std(np.log(bt[:, 4]), ddof=1))
    sd_b = 0.5 * (max(logf_grid) - min(logf_grid))
    log_sd = max(sd_boot, sd_b)
    out.append(f"  half range of log f over b in [{B_GRID[0]}, {B_GRID[-1]}]: {sd_b:.4f}; "
               f"log_sd = max(bootstrap {sd_boot:.4f}, that) = {log_sd:.4f}")
    # Diagnostics, not estimates: k is the weakly identified direction (the clean climb and the cruise
    # each span a narrow C_L range) and f moves with it; the climb's first rows (C_L > 0.8) are flown
    # while the flaps retract, outside the clean polar.
    out.append("")
    out.append(f"Diagnostics (b = {main_b:g}; not the estimate):")
    fk = []
    for k_held in (0.030, 0.035, 0.040, 0.045):
        u_k, cd0_k = fit_fixed_k(d, climb_idx, cruise_idx, main_b, k_held)
        fk.append(f"k={k_held:.3f}: C_D0 {cd0_k:.4f} f {ratio(d, climb_idx, u_k, main_b, tmax_of[climb_idx]).mean():.3f}")
    out.append("  k held     " + ";  ".join(fk))
    u_c, cd0_c, k_c = fit(d, climb_idx, cruise_idx, main_b)
    out.append(f"  k free: C_D0 {cd0_c:.4f} k {k_c:.4f} (e {1.0 / (math.pi * ASPECT * k_c):.3f}) "
               f"f {ratio(d, climb_idx, u_c, main_b, tmax_of[climb_idx]).mean():.3f}")
    print("\n".join(out))

    if args.csv:
        row = dict(engine=args.engine, factor=f"{res['f']:.3f}", log_sd=f"{log_sd:.3f}", flights=1,
                   types=args.type, altitude_band_ft=f"{CLIMB_BAND_FT[0]:.0f}-{CLIMB_BAND_FT[1]:.0f}",
                   speed_band_kt=f"{cas_band[0]}-{cas_band[1]}", data_date="2023-03-29",
                   # No commas: the engine's calibration reader is a plain CSV reader.
                   method=(f"recorder fuel flow: T = ff/(c0 (1+bM) sqrt(theta)) b={main_b:g}; c0 and C_D0 "
                           f"from a climb+cruise energy-balance fit with e ~ N({e_prior[0]:g}; {e_prior[1]:g}); "
                           f"clean-configuration climb rows; f = mean T/T_max(ste_fit)"),
                   source="data/recorder/A320_qar2023_full.csv.gz")
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
        w.writeheader()
        w.writerow(row)
        with open(args.csv, "w", newline="") as fh:
            fh.write(buf.getvalue())
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Fail as exc:
        sys.stderr.write(f"calibrate_thrust_fuelflow: {exc}\n")
        sys.exit(exc.code)
