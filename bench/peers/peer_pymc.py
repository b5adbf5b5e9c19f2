"""The paper's STE model in PyMC: agreement with the engine, MAP, NUTS sampling.

  python peer_pymc.py agree  EXPORT_DIR RESULT.json
  python peer_pymc.py map    EXPORT_DIR RESULT.json
  python peer_pymc.py sample EXPORT_DIR RESULT.json --chains 4 --warmup 500 --draws 2000 --cores 1
"""
import json
import time

import numpy as np

import ste_common as sc


class _PtNs:
    """pytensor.tensor under the names the shared physics uses."""

    def __init__(self, pt):
        self.exp, self.log, self.sqrt, self.tanh, self.cos = pt.exp, pt.log, pt.sqrt, pt.tanh, pt.cos
        self.where = pt.switch


def build(ex, transforms=True):
    import pymc as pm
    import pytensor.tensor as pt

    kw = {} if transforms else {"default_transform": None}
    ns = _PtNs(pt)
    with pm.Model() as model:
        cd0 = pm.TruncatedNormal("cd0", mu=ex.cd0_mean, sigma=ex.cd0_sd, lower=0.0, **kw)
        e = pm.Uniform("e", lower=ex.e_lo, upper=ex.e_hi, **kw)
        mass = pm.TruncatedNormal("mass", mu=ex.m_mean, sigma=ex.m_sd, lower=ex.m_lo, upper=ex.m_hi,
                                  shape=ex.n, **kw)
        s = {k: pm.Normal(k, mu=ex.obs[k], sigma=ex.sigma[k], shape=ex.n) for k in sc.STATE_NAMES}
        dcd = sc.delta_cd(ns, ex, cd0, e, mass, *(s[k] for k in sc.STATE_NAMES))
        pm.Normal("delta_cd", mu=dcd, sigma=ex.sigma_cd, observed=np.zeros(ex.n))
    return model


def agree(ex):
    model = build(ex, transforms=False)
    t0 = time.perf_counter()
    logp = model.compile_logp(jacobian=False)
    dlogp = model.compile_dlogp(jacobian=False)
    compile_s = time.perf_counter() - t0
    names = [v.name for v in model.value_vars]

    def point(x):
        d = ex.split(x)
        return {n: np.asarray(d[n]) for n in names}

    def grad(x):
        g = dlogp(point(x))
        out, i = {}, 0
        for v in model.value_vars:  # dlogp is the concatenation of the value variables' gradients
            size = int(np.prod(model.initial_point()[v.name].shape)) if model.initial_point()[v.name].shape else 1
            out[v.name] = g[i:i + size] if size > 1 else g[i]
            i += size
        return ex.join(out)

    res = sc.compare("PyMC", ex, lambda x: float(logp(point(x))), grad)
    res["compile_s"] = compile_s
    return res


def find_map(ex):
    import pymc as pm

    model = build(ex)
    t0 = time.perf_counter()
    with model:
        mp = pm.find_MAP(progressbar=False)
    wall = time.perf_counter() - t0
    return {"map_s": wall, "cd0": float(mp["cd0"]), "e": float(mp["e"])}


def sample(ex, a):
    import arviz as az
    import pymc as pm

    model = build(ex)
    t0 = time.perf_counter()
    with model:
        idata = pm.sample(draws=a.draws, tune=a.warmup, chains=a.chains, cores=a.cores, target_accept=a.target_accept,
                          random_seed=a.seed, progressbar=False, compute_convergence_checks=False,
                          discard_tuned_samples=False,
                          nuts={"max_treedepth": a.max_depth})
    wall = time.perf_counter() - t0
    sampling_s = float(idata.posterior.attrs.get("sampling_time", float("nan")))
    n_kept = float(idata.sample_stats["n_steps"].sum())
    n_steps = n_kept + float(idata.warmup_sample_stats["n_steps"].sum())  # warm-up and kept draws
    post = idata.posterior
    out = {"wall_s": wall, "sampling_s": sampling_s, "compile_s": wall - sampling_s, "leapfrogs": n_steps,
           "divergences": int(idata.sample_stats["diverging"].sum())}
    for v in ("cd0", "e"):
        out[v] = {"mean": float(post[v].mean()), "sd": float(post[v].std()),
                  "ess_bulk": float(az.ess(idata, var_names=[v], method="bulk")[v]),
                  "ess_tail": float(az.ess(idata, var_names=[v], method="tail")[v]),
                  "rhat": float(az.rhat(idata, var_names=[v])[v]) if a.chains > 1 else float("nan")}
    out["grad_per_s"] = n_steps / sampling_s  # leapfrogs (= gradients) of warm-up and draws over their time
    return out


def main():
    p = sc.peer_arguments(("agree", "map", "sample"))
    p.add_argument("--cores", type=int, default=1)
    a = p.parse_args()
    ex = sc.Export(a.export)
    if a.mode == "agree":
        res = agree(ex)
    elif a.mode == "map":
        res = find_map(ex)
    else:
        res = sample(ex, a)
    import pymc

    res["version"] = pymc.__version__
    with open(a.result, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
