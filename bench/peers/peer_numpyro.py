"""The paper's STE model in NumPyro: agreement with the engine, NUTS sampling.

  python peer_numpyro.py agree  EXPORT_DIR RESULT.json
  python peer_numpyro.py sample EXPORT_DIR RESULT.json --chains 4 --warmup 500 --draws 2000
"""
import json
import os
import time

os.environ.setdefault("XLA_FLAGS", "--xla_force_host_platform_device_count=1")
os.environ.setdefault("JAX_PLATFORMS", "cpu")

import numpy as np  # noqa: E402

import ste_common as sc  # noqa: E402


def make_model(ex):
    import jax.numpy as jnp
    import numpyro
    import numpyro.distributions as dist

    obs = {k: jnp.asarray(ex.obs[k]) for k in sc.STATE_NAMES}

    def model():
        cd0 = numpyro.sample("cd0", dist.TruncatedNormal(ex.cd0_mean, ex.cd0_sd, low=0.0))
        e = numpyro.sample("e", dist.Uniform(ex.e_lo, ex.e_hi))
        mass = numpyro.sample("mass", dist.TruncatedNormal(ex.m_mean, ex.m_sd, low=ex.m_lo, high=ex.m_hi)
                              .expand([ex.n]).to_event(1))
        s = {k: numpyro.sample(k, dist.Normal(obs[k], ex.sigma[k]).to_event(1)) for k in sc.STATE_NAMES}
        dcd = sc.delta_cd(jnp, ex, cd0, e, mass, *(s[k] for k in sc.STATE_NAMES))
        numpyro.sample("delta_cd", dist.Normal(dcd, ex.sigma_cd).to_event(1), obs=jnp.zeros(ex.n))

    return model


def agree(ex):
    import jax
    from numpyro.infer.util import log_density

    model = make_model(ex)

    def lp_dict(params):
        return log_density(model, (), {}, params)[0]

    t0 = time.perf_counter()
    lp_j = jax.jit(lp_dict)
    grad_j = jax.jit(jax.grad(lp_dict))
    names = ["cd0", "e", "mass"] + list(sc.STATE_NAMES)

    def params(x):
        d = ex.split(x)
        return {n: jax.numpy.asarray(d[n]) for n in names}

    lp_j(params(ex.points()["A"])).block_until_ready()
    jit_s = time.perf_counter() - t0
    res = sc.compare("NumPyro", ex, lambda x: float(lp_j(params(x))),
                     lambda x: ex.join({k: np.asarray(v) for k, v in grad_j(params(x)).items()}))
    res["jit_s"] = jit_s
    return res


def sample(ex, a):
    """NUTS chains run one after the other (as MCMC(chain_method="sequential") does), driven
    step by step through the kernel's jitted sample function so that the JIT compile
    (model tracing, kernel.init, the first transition) is timed apart from sampling."""
    import arviz as az
    import jax
    import jax.numpy as jnp
    from numpyro.infer import NUTS, init_to_value

    # Start where PyMC starts (its initial point): observations and prior means.
    init = {"cd0": ex.cd0_mean, "e": 0.5 * (ex.e_lo + ex.e_hi), "mass": jnp.full(ex.n, ex.m_mean)}
    init.update({k: jnp.asarray(ex.obs[k]) for k in sc.STATE_NAMES})
    kernel = NUTS(make_model(ex), target_accept_prob=a.target_accept, max_tree_depth=a.max_depth,
                  init_strategy=init_to_value(values=init))
    step = jax.jit(lambda st: kernel.sample(st, (), {}))
    compile_s = sampling_s = 0.0
    leap = div = 0
    draws = {"cd0": np.zeros((a.chains, a.draws)), "e": np.zeros((a.chains, a.draws))}
    key = jax.random.PRNGKey(a.seed)
    for c in range(a.chains):
        key, sub = jax.random.split(key)
        t0 = time.perf_counter()
        state = kernel.init(sub, a.warmup, None, (), {})
        state = step(state)
        jax.block_until_ready(state)
        t1 = time.perf_counter()
        if c == 0:
            compile_s = t1 - t0  # tracing, compiling, initialisation, one transition
        else:
            sampling_s += t1 - t0
        leap += int(state.num_steps)
        for i in range(1, a.warmup + a.draws):
            state = step(state)
            leap += int(state.num_steps)
            j = i - a.warmup
            if j >= 0:
                div += bool(state.diverging)
                draws["cd0"][c, j] = float(state.z["cd0"])
                draws["e"][c, j] = float(state.z["e"])
        sampling_s += time.perf_counter() - t1
    # state.z is unconstrained: C_D0 = exp(u) (support > 0), e = lo + (hi - lo) logistic(u).
    draws["cd0"] = np.exp(draws["cd0"])
    draws["e"] = ex.e_lo + (ex.e_hi - ex.e_lo) / (1.0 + np.exp(-draws["e"]))
    idata = az.from_dict(posterior=draws)
    out = {"wall_s": compile_s + sampling_s, "sampling_s": sampling_s, "compile_s": compile_s,
           "leapfrogs": float(leap), "grad_per_s": leap / sampling_s, "divergences": div}
    for v in ("cd0", "e"):
        out[v] = {"mean": float(draws[v].mean()), "sd": float(draws[v].std()),
                  "ess_bulk": float(az.ess(idata, var_names=[v], method="bulk")[v]),
                  "ess_tail": float(az.ess(idata, var_names=[v], method="tail")[v]),
                  "rhat": float(az.rhat(idata, var_names=[v])[v]) if a.chains > 1 else float("nan")}
    return out


def main():
    p = sc.peer_arguments(("agree", "sample"))
    a = p.parse_args()
    import numpyro

    numpyro.enable_x64()
    ex = sc.Export(a.export)
    res = agree(ex) if a.mode == "agree" else sample(ex, a)
    import jax

    res["version"] = numpyro.__version__
    res["jax_version"] = jax.__version__
    with open(a.result, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
