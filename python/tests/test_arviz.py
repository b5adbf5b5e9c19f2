"""to_arviz: the draws and sampler statistics as ArviZ reads them, with summary.json's diagnostics."""

import numpy as np
import pytest

import ste
from conftest import B744, SHORT

az = pytest.importorskip("arviz")


@pytest.fixture(scope="module")
def result():
    return ste.fit(B744, **SHORT)


def test_groups_shapes_and_names(result):
    idata = result.to_arviz()
    post = idata.posterior
    assert post.sizes["chain"] == SHORT["chains"] and post.sizes["draw"] == SHORT["draws"]
    for name in ("cd0", "e", "k"):
        assert name in post
    assert list(post["mass_flight"].coords["flight"].values) == [f["name"] for f in result.summary["flights"]]
    stats = idata.sample_stats
    for name in ("lp", "acceptance_rate", "step_size", "tree_depth", "n_steps", "diverging", "energy"):
        assert name in stats
    assert int(stats["diverging"].sum()) == result.summary["diagnostics"]["divergences"]


def test_diagnostics_equal_the_summary(result):
    """ArviZ's rank-normalised R-hat and bulk/tail ESS of the draws are the engine's, to rounding."""
    idata = result.to_arviz()
    post = result.summary["posterior"]
    for name in ("cd0", "e", "k"):
        assert float(az.rhat(idata, var_names=[name])[name]) == pytest.approx(post[name]["rhat"], rel=1e-6)
        assert float(az.ess(idata, var_names=[name], method="bulk")[name]) == pytest.approx(post[name]["ess_bulk"], rel=1e-6)
        assert float(az.ess(idata, var_names=[name], method="tail")[name]) == pytest.approx(post[name]["ess_tail"], rel=1e-6)
        draws = idata.posterior[name].values.ravel()
        assert np.mean(draws) == pytest.approx(post[name]["mean"], rel=1e-9)
    mass = idata.posterior["mass_flight"].values[..., 0].ravel()
    assert np.mean(mass) == pytest.approx(result.summary["flights"][0]["mass_posterior_kg"]["mean"], rel=1e-9)


def test_a_map_only_fit_has_no_draws():
    with pytest.raises(ValueError, match="MAP-only"):
        ste.fit(B744, map_only=True).to_arviz()
