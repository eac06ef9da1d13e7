"""threepg.calibrate: NUTS and DEzs posteriors as arviz.InferenceData, az.summary of them equal
to threepg's own summary (ArviZ's definitions, computed in Rust), draws centred on the value
that made the observations, and the runner's errors as ValueErrors."""

import subprocess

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
        threepg._factor_table(PRIORS, "priors"),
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
    assert idata.posterior.sizes["chain"] == 3 and idata.posterior.sizes["draw"] == 300
    az.summary(idata)
    # thin=3: generations 303, 306, ..., 600 of the same chains (burn-in 300)
    thinned = threepg.calibrate(
        threepg.example(), observations(), PRIORS, method="dezs", iterations=600, seed=3, sigma={"dbh": 0.5}, thin=3
    )
    assert thinned.posterior.sizes["draw"] == 100
    np.testing.assert_array_equal(thinned.posterior["alphaCx"].values, idata.posterior["alphaCx"].values[:, 2::3])
    with pytest.raises(ValueError, match="calibrate: "):
        threepg.calibrate(threepg.example(), observations(), PRIORS, calibrate=["alphaCy"], tune=10, draws=10)
    with pytest.raises(ValueError, match="init: `mode` is not prior or laplace"):
        threepg.calibrate(threepg.example(), observations(), PRIORS, method="dezs", init="mode", iterations=10)
    started = threepg.calibrate(
        threepg.example(), observations(), PRIORS, method="dezs", iterations=60, seed=3, sigma={"dbh": 0.5},
        init="laplace",
    )
    assert started.posterior.sizes["draw"] == 30
    with pytest.raises(ValueError, match="mass_matrix: `dense` is not diag or low-rank"):
        threepg.calibrate(threepg.example(), observations(), PRIORS, mass_matrix="dense", tune=10, draws=10)
    low = threepg.calibrate(
        threepg.example(), observations(), PRIORS, mass_matrix="low-rank", chains=2, tune=60, draws=40, seed=2,
        sigma={"dbh": 0.5},
    )
    assert dict(low.posterior.sizes) == {"chain": 2, "draw": 40}
    late = observations().assign(date="2040-12")
    with pytest.raises(ValueError, match="ignore_outside=True leaves such observations out"):
        threepg.calibrate(threepg.example(), late, PRIORS, tune=10, draws=10)


ESTIMATE_PRIORS = pd.DataFrame(
    {"param_name": ["alphaCx", "pFS20"], "default": [0.05, 0.2], "min": [0.03, 0.1], "max": [0.07, 0.3]}
)


def test_lbfgs_finds_the_value_that_made_the_observations_as_the_command_line_does(cli, tmp_path):
    kw = dict(method="lbfgs", estimate="mle", starts=3, seed=4, sigma={"biom_stem": 2.0, "dbh": 0.5})
    est = threepg.calibrate(threepg.example(), observations(), ESTIMATE_PRIORS, **kw)
    assert isinstance(est, threepg.Estimate) and est.method == "lbfgs"
    # the observations were made with alphaCx = 0.06 and the example's own pFS20
    truth = threepg.example()["parameters"].set_index("parameter").loc["pFS20", "Picea abies"]
    np.testing.assert_allclose(est.x[["alphaCx", "pFS20"]], [0.06, truth], rtol=1e-6)
    assert est.stop == est.starts.loc[est.best_start, "stop"] and len(est.starts) == 3
    assert (est.rmse["estimate"] < 1e-6 * est.rmse["start"]).all() and (est.rmse["start"] > 0).all()
    assert est.not_identified == [] and est.loglik == est.value  # mle: the objective is the log-likelihood
    # the command line's estimate, to the last bit
    observations().to_csv(tmp_path / "obs.csv", index=False)
    ESTIMATE_PRIORS.to_csv(tmp_path / "priors.csv", index=False)
    subprocess.run(
        [cli, "calibrate", "--example", "--observations", str(tmp_path / "obs.csv"), "--priors",
         str(tmp_path / "priors.csv"), "--sigma", "biom_stem=2,dbh=0.5", "--method", "lbfgs", "--estimate", "mle",
         "--starts", "3", "--seed", "4", "--output-dir", str(tmp_path / "out")],
        check=True,
        capture_output=True,
    )
    theirs = pd.read_csv(tmp_path / "out" / "estimate.csv")
    for c in ["estimate", "start", "min", "max", "loglik_gradient"]:
        assert np.array_equal(est.estimate[c].to_numpy(), theirs[c].to_numpy()), c
    starts = pd.read_csv(tmp_path / "out" / "starts.csv")
    assert starts.drop(columns="stop").equals(est.starts.drop(columns="stop").astype(starts.dtypes.drop("stop")))


def test_adam_climbs_towards_the_estimate_and_stops_by_its_iterations():
    kw = dict(method="adam", iterations=60, learning_rate=0.05, sigma={"biom_stem": 2.0, "dbh": 0.5})
    est = threepg.calibrate(threepg.example(), observations(), ESTIMATE_PRIORS, **kw)
    assert est.method == "adam" and est.iterations == 60 and est.stop == "iterations"
    first = est.starts.loc[0]
    assert est.estimate.loc[0, "start"] == 0.05 and abs(est.x["alphaCx"] - 0.06) < abs(0.05 - 0.06)
    assert est.value > threepg.calibrate(threepg.example(), observations(), ESTIMATE_PRIORS,
                                         **{**kw, "iterations": 5}).value
    assert first["iterations"] == 60


def test_optimiser_options_are_checked():
    given = (threepg.example(), observations(), ESTIMATE_PRIORS)
    with pytest.raises(ValueError, match="estimate: `mode` is not map or mle"):
        threepg.calibrate(*given, method="lbfgs", sigma={"dbh": 0.5}, estimate="mode")
    with pytest.raises(ValueError, match="starts: at least 1 is needed"):
        threepg.calibrate(*given, method="lbfgs", sigma={"dbh": 0.5}, starts=0)
    with pytest.raises(ValueError, match="starts: a whole number >= 0 is needed, not -2"):
        threepg.calibrate(*given, method="lbfgs", sigma={"dbh": 0.5}, starts=-2)
    with pytest.raises(ValueError, match="start: `middle` is not centre or defaults"):
        threepg.calibrate(*given, method="adam", sigma={"dbh": 0.5}, start="middle")
    with pytest.raises(ValueError, match="method: `bfgs` is not lbfgs, adam, nuts or dezs"):
        threepg.calibrate(threepg.example(), observations(), ESTIMATE_PRIORS, method="bfgs")
