"""The paper's STE model (Sun, Hoekstra & Ellerbroek 2018) as a PPL user would write it.

Shared by the PyMC, NumPyro and Stan peers: reading the engine's export
(model.json, observations.csv, points.json, logdensity.json) and the physics,
written once over an array namespace `xp` (numpy, jax.numpy or a PyTensor shim)
so every peer evaluates the same formulas. The formulas are a port of the
engine's include/ste/physics/{constants,atmosphere,thrust,drag_polar}.h and
include/ste/model/residuals.h (smooth thrust form, standard ISA troposphere).

The peers consume the engine's preprocessing of the flight CSV: the latent
priors are centred on observations.csv (resampled, smoothed, differentiated
by ste_logdensity exactly as ste_fit does), not on a second reading of the raw file.
"""
import csv
import json
import math
import os

import numpy as np

STATE_NAMES = ("V", "a", "VS", "tau", "h", "gamma")


class Export:
    """The engine's export directory, read into plain numpy arrays."""

    def __init__(self, directory):
        self.dir = directory
        with open(os.path.join(directory, "model.json")) as f:
            self.model = json.load(f)
        if self.model["model"] != "paper":
            raise ValueError("the peers implement the paper's model; export with --model paper")
        rows = []
        with open(os.path.join(directory, "observations.csv")) as f:
            for r in csv.DictReader(f):
                rows.append(r)
        self.n = len(rows)
        self.flight = np.array([int(r["flight"]) for r in rows])
        self.step = np.array([int(r["step"]) for r in rows])
        col = {"V": "V_mps", "a": "a_mps2", "VS": "VS_mps", "tau": "tau_K", "h": "h_m", "gamma": "gamma_rad"}
        self.obs = {k: np.array([float(r[c]) for r in rows]) for k, c in col.items()}
        s = self.model["observation_sigmas"]
        self.sigma = {k: float(s[k]) for k in STATE_NAMES}
        self.layout = self.model["layout"]
        # Index of each named quantity in the engine's flat vector, per step in CSV order.
        pos = {name: i for i, name in enumerate(self.layout)}
        self.index = {"cd0": pos["cd0"], "e": pos["e"]}
        self.index["mass"] = np.array([pos[f"mass.{f}.{t}"] for f, t in zip(self.flight, self.step)])
        for k in STATE_NAMES:
            self.index[k] = np.array([pos[f"state.{f}.{t}.{k}"] for f, t in zip(self.flight, self.step)])
        pr = self.model["priors"]
        self.cd0_mean, self.cd0_sd = pr["cd0"]["mean"], pr["cd0"]["sd"]
        if pr["e"]["dist"] != "uniform":  # the peers port the paper's flat prior (--e-prior paper)
            raise ValueError(f"the peers port a uniform prior of e, the export has {pr['e']['dist']}")
        self.e_lo, self.e_hi = pr["e"]["lower"], pr["e"]["upper"]
        self.m_mean, self.m_sd = pr["mass"]["mean"], pr["mass"]["sd"]
        self.m_lo, self.m_hi = pr["mass"]["lower"], pr["mass"]["upper"]
        self.sigma_cd = self.model["sigma_cd"]
        if self.model["thrust_form"] != "smooth":
            raise ValueError("the peers port the smooth thrust form only")

    def split(self, x):
        """Flat engine vector -> dict of named arrays (cd0, e scalars; mass and states per step)."""
        x = np.asarray(x, dtype=float)
        d = {"cd0": x[self.index["cd0"]], "e": x[self.index["e"]], "mass": x[self.index["mass"]]}
        for k in STATE_NAMES:
            d[k] = x[self.index[k]]
        return d

    def join(self, d):
        """Dict of named gradient arrays -> flat vector in the engine's layout."""
        g = np.zeros(len(self.layout))
        g[self.index["cd0"]] = d["cd0"]
        g[self.index["e"]] = d["e"]
        g[self.index["mass"]] = d["mass"]
        for k in STATE_NAMES:
            g[self.index[k]] = d[k]
        return g

    def points(self):
        with open(os.path.join(self.dir, "points.json")) as f:
            p = json.load(f)
        if p["layout"] != self.layout:
            raise ValueError("points.json layout differs from model.json")
        return {k: np.asarray(v, dtype=float) for k, v in p["points"].items()}

    def engine_logdensity(self):
        with open(os.path.join(self.dir, "logdensity.json")) as f:
            d = json.load(f)
        return {k: (v["logp"], np.asarray(v["grad"], dtype=float)) for k, v in d["points"].items()}


def delta_cd(xp, ex, cd0, e, mass, V, a, VS, tau, h, gamma):
    """Delta C_D = C_D(energy balance) - C_D(polar) per step (paper eq. 9-15)."""
    c = ex.model["constants"]
    th = ex.model["thrust"]
    ac = ex.model["aircraft"]
    g0, R = c["g0_mps2"], c["R_J_per_kgK"]
    # ISA troposphere pressure at pressure altitude h (the climb window lies below 11 km).
    expo_p = -g0 / (c["lapse_K_per_m"] * R)
    p = c["p0_Pa"] * xp.exp(expo_p * xp.log(1.0 + c["lapse_K_per_m"] / c["T0_K"] * h))
    rho = p / (R * tau)  # eq. 14 with the latent temperature
    qs = 0.5 * ac["wing_area_m2"] * rho * V * V
    # Bartel & Young climb thrust, smooth form (OpenAP's CasADi blends).
    kt, ft, fpm = c["knot_mps"], c["foot_m"], c["fpm_mps"]
    v_floor = th["smooth_speed_floor_kt"] * kt
    s_v = th["smooth_speed_width_kt"] * kt
    v = 0.5 * (V + v_floor + xp.sqrt((V - v_floor) * (V - v_floor) + s_v * s_v))
    roc = VS / fpm
    r = xp.sqrt(roc * roc + th["smooth_roc_eps_fpm2"])
    mach = v / xp.sqrt(c["gamma_air"] * R * tau)
    xq = 1.0 + rho * v * v / (7.0 * p)
    qc = p * (xq * xq * xq * xp.sqrt(xq) - 1.0)
    vc = xp.sqrt(7.0 * c["p0_Pa"] / c["rho0_kgpm3"] * (xp.exp((2.0 / 7.0) * xp.log(qc / c["p0_Pa"] + 1.0)) - 1.0))
    nu = vc / th["v_ref_cas_mps"]
    zeta = mach / th["cruise_mach"]
    pi = p / th["p_cr_Pa"]
    log_pi10 = math.log(th["p10_Pa"] / th["p_cr_Pa"])
    n = 2.667e-5 * r + 0.8633
    m = -0.12043 * nu - 8.8889e-9 * r * r + 2.4444e-5 * r + 0.47379
    nu_pow = xp.exp(-0.1 * xp.log(nu))
    ex_ = n - 0.355 * nu
    seg1 = m * (pi - th["p10_Pa"] / th["p_cr_Pa"]) + nu_pow * xp.exp(ex_ * log_pi10)
    seg2 = nu_pow * xp.exp(ex_ * xp.log(pi))
    seg3 = (-0.4204 * zeta + 1.0824) * xp.log(pi) + xp.exp(-0.11 * xp.log(zeta))
    h_ft = h / ft
    w = th["blend_width_ft"]
    skip = th["blend_skip_below_ft"]
    w10 = 0.5 * (1.0 + xp.tanh((h_ft - 10000.0) / w))
    w30 = 0.5 * (1.0 + xp.tanh((h_ft - 30000.0) / w))
    upper = xp.where(h_ft > 30000.0 - skip, (1.0 - w30) * seg2 + w30 * seg3, seg2)
    ratio = xp.where(h_ft > 10000.0 - skip, (1.0 - w10) * seg1 + w10 * upper, seg1)
    thrust = th["reference_thrust_N"] * ratio
    # Energy balance and polar (eq. 11-13).
    cd_energy = (thrust - mass * (a + g0 * VS / V)) / qs
    cl = mass * g0 * xp.cos(gamma) / qs
    k = 1.0 / (math.pi * ac["aspect_ratio"] * e)
    return cd_energy - (cd0 + k * cl * cl)


def numpy_logp(ex, x):
    """Reference log density in numpy (constrained, no Jacobian, constants dropped)."""
    d = ex.split(x)
    ns = _NumpyNs
    r = delta_cd(ns, ex, d["cd0"], d["e"], d["mass"], *(d[k] for k in STATE_NAMES)) / ex.sigma_cd
    lp = -0.5 * np.sum(r * r)
    for k in STATE_NAMES:
        lp -= 0.5 * np.sum(((d[k] - ex.obs[k]) / ex.sigma[k]) ** 2)
    lp -= 0.5 * ((d["cd0"] - ex.cd0_mean) / ex.cd0_sd) ** 2
    lp -= 0.5 * np.sum(((d["mass"] - ex.m_mean) / ex.m_sd) ** 2)
    return lp


class _NumpyNs:
    exp, log, sqrt, tanh, cos, where = np.exp, np.log, np.sqrt, np.tanh, np.cos, np.where


def compare(name, ex, logp_fn, grad_fn, tol=1e-8):
    """Checks a peer's log density against the engine's at points A and B.

    logp_fn(x) and grad_fn(x) take the engine's flat constrained vector. Returns
    the max relative errors; raises AssertionError above tol."""
    pts = ex.points()
    eng = ex.engine_logdensity()
    lpa, lpb = logp_fn(pts["A"]), logp_fn(pts["B"])
    d_peer = lpa - lpb
    d_eng = eng["A"][0] - eng["B"][0]
    rel_lp = abs(d_peer - d_eng) / max(abs(d_eng), 1e-300)
    rel_g = 0.0
    for k in ("A", "B"):
        g = grad_fn(pts[k])
        ge = eng[k][1]
        # Element-wise relative error; the floor (1e-12 of the largest component)
        # only guards components that are zero to rounding.
        floor = 1e-12 * float(np.max(np.abs(ge)))
        rel_g = max(rel_g, float(np.max(np.abs(g - ge) / np.maximum(np.abs(ge), floor))))
    res = {"peer": name, "logp_diff_rel_err": rel_lp, "grad_max_rel_err": rel_g,
           "logp_A_minus_B_engine": d_eng, "logp_A_minus_B_peer": d_peer, "n_parameters": len(ex.layout)}
    print(f"agreement {name}: logp(A)-logp(B) engine {d_eng:.12g} peer {d_peer:.12g} rel err {rel_lp:.2e}; "
          f"gradient max rel err {rel_g:.2e} over {len(ex.layout)} parameters x 2 points", flush=True)
    if not (rel_lp <= tol and rel_g <= tol):
        raise AssertionError(f"{name}: the model disagrees with the engine's (tolerance {tol:g})")
    return res


def peer_arguments(modes=("agree", "sample")):
    """The command line every peer script shares: MODE EXPORT RESULT and the sampler settings."""
    import argparse
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=list(modes))
    p.add_argument("export")
    p.add_argument("result")
    p.add_argument("--chains", type=int, default=4)
    p.add_argument("--warmup", type=int, default=500)
    p.add_argument("--draws", type=int, default=2000)
    p.add_argument("--target-accept", type=float, default=0.8)
    p.add_argument("--max-depth", type=int, default=10)
    p.add_argument("--seed", type=int, default=1)
    return p
