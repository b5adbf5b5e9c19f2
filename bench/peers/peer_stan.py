"""The paper's STE model in Stan (through pystan): agreement with the engine, NUTS sampling.

  python peer_stan.py agree  EXPORT_DIR RESULT.json
  python peer_stan.py sample EXPORT_DIR RESULT.json --chains 4 --warmup 500 --draws 2000
"""
import json
import math
import time

import numpy as np

import ste_common as sc

STAN_CODE = r"""
data {
  int<lower=1> N;
  vector[N] V_obs; vector[N] a_obs; vector[N] VS_obs; vector[N] tau_obs; vector[N] h_obs; vector[N] gamma_obs;
  real s_V; real s_a; real s_VS; real s_tau; real s_h; real s_gamma;
  real cd0_mean; real cd0_sd; real e_lo; real e_hi;
  real m_mean; real m_sd; real m_lo; real m_hi;
  real sigma_cd;
  real S; real A;
  real g0; real R; real gam; real T0; real p0; real rho0; real lapse;
  real kt; real ft; real fpm;
  real v_floor_kt; real v_width_kt; real roc_eps; real blend_w; real blend_skip;
  real ref_thrust; real cruise_mach; real p_cr; real p10; real v_ref;
}
transformed data {
  real expo_p = -g0 / (lapse * R);
  real log_pi10 = log(p10 / p_cr);
  real v_floor = v_floor_kt * kt;
  real s_v = v_width_kt * kt;
  real k_fac = 1.0 / (pi() * A);
}
parameters {
  real<lower=0> cd0;
  real<lower=e_lo, upper=e_hi> e;
  vector<lower=m_lo, upper=m_hi>[N] mass;
  vector[N] V; vector[N] a; vector[N] VS; vector[N] tau; vector[N] h; vector[N] gamma;
}
model {
  vector[N] dcd;
  real k = k_fac / e;
  for (t in 1:N) {
    real p = p0 * exp(expo_p * log(1.0 + lapse / T0 * h[t]));
    real rho = p / (R * tau[t]);
    real qs = 0.5 * S * rho * V[t] * V[t];
    real v = 0.5 * (V[t] + v_floor + sqrt(square(V[t] - v_floor) + s_v * s_v));
    real roc = VS[t] / fpm;
    real r = sqrt(roc * roc + roc_eps);
    real mach = v / sqrt(gam * R * tau[t]);
    real xq = 1.0 + rho * v * v / (7.0 * p);
    real qc = p * (xq * xq * xq * sqrt(xq) - 1.0);
    real vc = sqrt(7.0 * p0 / rho0 * (exp((2.0 / 7.0) * log(qc / p0 + 1.0)) - 1.0));
    real nu = vc / v_ref;
    real zeta = mach / cruise_mach;
    real pr = p / p_cr;
    real n = 2.667e-5 * r + 0.8633;
    real mm = -0.12043 * nu - 8.8889e-9 * r * r + 2.4444e-5 * r + 0.47379;
    real nu_pow = exp(-0.1 * log(nu));
    real ex = n - 0.355 * nu;
    real ratio = mm * (pr - p10 / p_cr) + nu_pow * exp(ex * log_pi10);
    real h_ft = h[t] / ft;
    if (h_ft > 10000.0 - blend_skip) {
      real w10 = 0.5 * (1.0 + tanh((h_ft - 10000.0) / blend_w));
      real hi_seg = nu_pow * exp(ex * log(pr));
      if (h_ft > 30000.0 - blend_skip) {
        real w30 = 0.5 * (1.0 + tanh((h_ft - 30000.0) / blend_w));
        hi_seg = (1.0 - w30) * hi_seg + w30 * ((-0.4204 * zeta + 1.0824) * log(pr) + exp(-0.11 * log(zeta)));
      }
      ratio = (1.0 - w10) * ratio + w10 * hi_seg;
    }
    real thrust = ref_thrust * ratio;
    real cd_energy = (thrust - mass[t] * (a[t] + g0 * VS[t] / V[t])) / qs;
    real cl = mass[t] * g0 * cos(gamma[t]) / qs;
    dcd[t] = cd_energy - (cd0 + k * cl * cl);
  }
  cd0 ~ normal(cd0_mean, cd0_sd);
  mass ~ normal(m_mean, m_sd);
  V ~ normal(V_obs, s_V); a ~ normal(a_obs, s_a); VS ~ normal(VS_obs, s_VS);
  tau ~ normal(tau_obs, s_tau); h ~ normal(h_obs, s_h); gamma ~ normal(gamma_obs, s_gamma);
  dcd ~ normal(0, sigma_cd);
}
"""


def stan_data(ex):
    m = ex.model
    c, th, ac = m["constants"], m["thrust"], m["aircraft"]
    d = {"N": ex.n}
    for k in sc.STATE_NAMES:
        d[k + "_obs"] = ex.obs[k].tolist()
        d["s_" + k] = ex.sigma[k]
    d.update(cd0_mean=ex.cd0_mean, cd0_sd=ex.cd0_sd, e_lo=ex.e_lo, e_hi=ex.e_hi, m_mean=ex.m_mean, m_sd=ex.m_sd,
             m_lo=ex.m_lo, m_hi=ex.m_hi, sigma_cd=ex.sigma_cd, S=ac["wing_area_m2"], A=ac["aspect_ratio"],
             g0=c["g0_mps2"], R=c["R_J_per_kgK"], gam=c["gamma_air"], T0=c["T0_K"], p0=c["p0_Pa"],
             rho0=c["rho0_kgpm3"], lapse=c["lapse_K_per_m"], kt=c["knot_mps"], ft=c["foot_m"], fpm=c["fpm_mps"],
             v_floor_kt=th["smooth_speed_floor_kt"], v_width_kt=th["smooth_speed_width_kt"],
             roc_eps=th["smooth_roc_eps_fpm2"], blend_w=th["blend_width_ft"], blend_skip=th["blend_skip_below_ft"],
             ref_thrust=th["reference_thrust_N"], cruise_mach=th["cruise_mach"], p_cr=th["p_cr_Pa"],
             p10=th["p10_Pa"], v_ref=th["v_ref_cas_mps"])
    return d


def build(ex, seed=1):
    import stan

    t0 = time.perf_counter()
    for attempt in range(3):
        try:
            post = stan.build(STAN_CODE, data=stan_data(ex), random_seed=seed)
            break
        except RuntimeError as e:  # httpstan gives stanc 1 s: on a loaded machine that can run out
            if "TimeoutExpired" not in str(e) or attempt == 2:
                raise
            print("pystan: stanc timed out (httpstan allows it 1 s); building again", flush=True)
    return post, time.perf_counter() - t0


def _flat(ex, x):
    """Engine vector -> Stan's parameter order (cd0, e, mass, V, a, VS, tau, h, gamma)."""
    d = ex.split(x)
    return np.concatenate([[d["cd0"], d["e"]], d["mass"]] + [d[k] for k in sc.STATE_NAMES])


def _unflat(ex, v):
    n = ex.n
    d = {"cd0": v[0], "e": v[1], "mass": v[2:2 + n]}
    for i, k in enumerate(sc.STATE_NAMES):
        d[k] = v[2 + n * (i + 1):2 + n * (i + 2)]
    return ex.join(d)


def _transforms(ex):
    """Stan's bijections per element of the flat vector: (kind, lo, hi)."""
    n = ex.n
    return [("lower", 0.0, None), ("interval", ex.e_lo, ex.e_hi)] + [("interval", ex.m_lo, ex.m_hi)] * n + \
        [("identity", None, None)] * (6 * n)


def _to_u(tf, x):
    u = np.empty_like(x)
    for i, (k, lo, hi) in enumerate(tf):
        if k == "lower":
            u[i] = math.log(x[i] - lo)
        elif k == "interval":
            z = (x[i] - lo) / (hi - lo)
            u[i] = math.log(z) - math.log1p(-z)
        else:
            u[i] = x[i]
    return u


def _dxdu_dlogj(tf, u):
    """dx/du and d log|dx/du| / du per element."""
    dxdu, dlj = np.ones_like(u), np.zeros_like(u)
    for i, (k, lo, hi) in enumerate(tf):
        if k == "lower":
            dxdu[i], dlj[i] = math.exp(u[i]), 1.0
        elif k == "interval":
            s = 1.0 / (1.0 + math.exp(-u[i]))
            dxdu[i], dlj[i] = (hi - lo) * s * (1.0 - s), 1.0 - 2.0 * s
    return dxdu, dlj


def agree(ex):
    post, compile_s = build(ex)
    tf = _transforms(ex)

    def logp(x):
        return post.log_prob(_to_u(tf, _flat(ex, x)).tolist(), adjust_transform=False)

    def grad(x):
        # grad_log_prob is d/du of the Jacobian-adjusted density; mapped back to d/dx without it.
        u = _to_u(tf, _flat(ex, x))
        gu = np.asarray(post.grad_log_prob(u.tolist()))
        dxdu, dlj = _dxdu_dlogj(tf, u)
        return _unflat(ex, (gu - dlj) / dxdu)

    res = sc.compare("Stan", ex, logp, grad)
    res["compile_s"] = compile_s
    return res


def sample(ex, a):
    import arviz as az

    post, compile_s = build(ex, a.seed)
    # Start where PyMC starts (its initial point): observations and prior means.
    init = {"cd0": ex.cd0_mean, "e": 0.5 * (ex.e_lo + ex.e_hi), "mass": [ex.m_mean] * ex.n}
    init.update({k: ex.obs[k].tolist() for k in sc.STATE_NAMES})
    t0 = time.perf_counter()
    fit = post.sample(init=[init] * a.chains, num_chains=a.chains, num_samples=a.draws, num_warmup=a.warmup, delta=a.target_accept,
                      max_depth=a.max_depth, save_warmup=True)
    sampling_s = time.perf_counter() - t0
    leap = np.asarray(fit["n_leapfrog__"]).sum()  # warm-up and kept draws (save_warmup)
    idata = az.from_pystan(posterior=fit)  # ArviZ puts the warm-up draws apart: posterior = kept draws
    post_kept = idata.posterior
    out = {"wall_s": compile_s + sampling_s, "sampling_s": sampling_s, "compile_s": compile_s,
           "leapfrogs": float(leap), "grad_per_s": float(leap) / sampling_s,
           "divergences": int(idata.sample_stats["diverging"].sum()),
           "kept_draws_per_chain": int(post_kept.sizes["draw"])}
    for v in ("cd0", "e"):
        ds = az.convert_to_dataset(post_kept[[v]])
        out[v] = {"mean": float(post_kept[v].mean()), "sd": float(post_kept[v].std()),
                  "ess_bulk": float(az.ess(ds, method="bulk")[v]), "ess_tail": float(az.ess(ds, method="tail")[v]),
                  "rhat": float(az.rhat(ds)[v]) if a.chains > 1 else float("nan")}
    return out


def main():
    p = sc.peer_arguments(("agree", "sample"))
    a = p.parse_args()
    ex = sc.Export(a.export)
    res = agree(ex) if a.mode == "agree" else sample(ex, a)
    import stan

    res["version"] = getattr(stan, "__version__", "3")
    with open(a.result, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
