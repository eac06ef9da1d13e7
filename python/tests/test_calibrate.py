"""threepg.calibrate: NUTS and DEzs posteriors as arviz.InferenceData, az.summary of them equal
to threepg's own summary (ArviZ's definitions, computed in Rust), draws centred on the value
that made the observations, and the runner's errors as ValueErrors."""

import numpy as np
import pandas as pd
import pytest

import threepg
from threepg import _threepg

az = pytest.importorskip("arviz")


def with_alpha(value):
    s = threepg.example()
    p = s["parameters"].copy()
    p.loc[p["parameter"] == "alphaCx", "Picea abies"] = value
    s["parameters"] = p
    return s


def observations():
    out = threepg.run(**with_alpha(0.06))
    dec = out[(out["variable"].isin(["biom_stem", "dbh"])) & (out["date"].dt.month == 12)]
    obs = dec.pivot(index="date", columns="variable", values="value").reset_index()
    obs["date"] = obs["date"].dt.strftime("%Y-%m")
    return obs


PRIORS = pd.DataFrame(
    {"param_name": ["alphaCx", "err_biom_stem"], "default": [0.05, 5.0], "min": [0.03, 0.5], "max": [0.09, 20.0]}
)


def test_nuts_draws_are_inference_data_that_arviz_summarises_as_threepg_does():
    kw = dict(method="nuts", chains=2, tune=150, draws=150, seed=7, sigma={"dbh": 0.5})
    idata = threepg.calibrate(threepg.example(), observations(), PRIORS, **kw)
    assert set(idata.groups()) >= {"posterior", "sample_stats"}
    assert dict(idata.posterior.sizes) == {"chain": 2, "draw": 150}
    assert set(idata.posterior.data_vars) == {"alphaCx", "err_biom_stem"}
    assert idata.sample_stats["diverging"].dtype == bool and "lp" in idata.sample_stats
    alpha = idata.posterior["alphaCx"].values
    assert abs(alpha.mean() - 0.06) < 3 * alpha.std() + 1e-4, (alpha.mean(), alpha.std())
    # ArviZ's summary of the InferenceData equals the summary threepg computes in Rust
    ours = _threepg.calibrate(
        [("stand", threepg._stand(threepg.example()), threepg._columns(observations(), "observations"))],
        threepg._priors(PRIORS),
        chains=2,
        tune=150,
        draws=150,
        seed=7,
        sigma=[("dbh", 0.5)],
    )
    assert np.array_equal(np.asarray(ours["values"]).reshape(2, 150, 2)[:, :, 0], alpha)
    theirs = az.summary(idata, var_names=["alphaCx", "err_biom_stem"], round_to="none")
    for c in ["mean", "sd", "ess_bulk", "ess_tail", "r_hat", "mcse_mean"]:
        np.testing.assert_allclose(theirs[c].to_numpy(), np.asarray(ours["summary"][c]), rtol=1e-6, err_msg=c)


def test_dezs_and_bad_input():
    idata = threepg.calibrate(
        threepg.example(), observations(), PRIORS, method="dezs", iterations=600, seed=3, sigma={"dbh": 0.5}
    )
    assert idata.posterior.sizes["chain"] == 3 and idata.posterior.sizes["draw"] > 0
    az.summary(idata)
    with pytest.raises(ValueError, match="threepg.calibrate samples with 'nuts' or 'dezs'"):
        threepg.calibrate(threepg.example(), observations(), PRIORS, method="adam")
    with pytest.raises(ValueError, match="calibrate: "):
        threepg.calibrate(threepg.example(), observations(), PRIORS, calibrate=["alphaCy"], tune=10, draws=10)
    late = observations().assign(date="2040-12")
    with pytest.raises(ValueError, match="ignore_outside=True leaves such observations out"):
        threepg.calibrate(threepg.example(), late, PRIORS, tune=10, draws=10)
