"""threepg.sensitivity: Morris, Sobol and DGSM of a stand give the numbers of ``threepg
sensitivity`` to the last bit (one implementation in Rust), answer what the model says
(a factor the settings never read has no effect; the stem biomass rises with alphaCx), and
report bad options as ValueErrors naming the argument."""

import pathlib
import subprocess
import tempfile

import numpy as np
import pandas as pd
import pytest

import threepg

FACTORS = pd.DataFrame(
    {
        "param_name": ["alphaCx", "pFS20", "cVPD", "initial:biom_stem"],
        "default": [0.05, 0.15, 5.0, 6.0],
        "min": [0.03, 0.1, 2.0, 4.0],
        "max": [0.07, 0.3, 8.0, 8.0],
    }
)
OBJECTIVES = ["biom_stem@last", "mean:dbh@2005-01..2010-12"]
CASES = {
    "morris": (dict(trajectories=12, levels=6, seed=3), ["--trajectories", "12", "--levels", "6", "--seed", "3"]),
    "sobol": (dict(n=64, seed=5, math="fast"), ["--n", "64", "--seed", "5", "--math", "fast"]),
    "dgsm": (dict(n=24, seed=2, sampling="uniform"), ["--n", "24", "--seed", "2", "--sampling", "uniform"]),
}


def analyse(method, **kw):
    with pytest.warns(threepg.ThreepgNotice, match="cVPD: not read by the model"):
        return threepg.sensitivity(threepg.example(), FACTORS, method=method, objective=OBJECTIVES, **kw)


@pytest.mark.parametrize("method", sorted(CASES))
def test_each_method_gives_the_command_lines_numbers(method, cli):
    kw, args = CASES[method]
    ours = analyse(method, resamples=200, **kw)
    with tempfile.TemporaryDirectory() as tmp:
        f, out = pathlib.Path(tmp) / "factors.csv", pathlib.Path(tmp) / "out.csv"
        FACTORS.to_csv(f, index=False)
        objectives = [a for o in OBJECTIVES for a in ("--objective", o)]
        subprocess.run(
            [cli, "sensitivity", method, "--example", "--factors", str(f), *objectives, *args, "--resamples", "200"]
            + ["--output", str(out)],
            check=True,
            capture_output=True,
        )
        theirs = pd.read_csv(out)
    assert list(ours.columns) == list(theirs.columns)
    assert ours[["objective", "factor"]].equals(theirs[["objective", "factor"]])
    for c in ours.columns[2:]:
        # the command line writes the shortest text that reads back to the same double
        assert np.array_equal(ours[c].to_numpy(), theirs[c].to_numpy()), c


def test_the_indices_say_what_the_model_does():
    m = analyse("morris", trajectories=20, levels=6).set_index(["objective", "factor"])
    stem = m.loc["biom_stem@last"]
    assert stem.loc["cVPD", "mu_star"] == 0 and stem.loc["cVPD", "sigma"] == 0
    # more quantum efficiency, more stem: every elementary effect is positive
    assert stem.loc["alphaCx", "mu"] > 0 and stem.loc["alphaCx", "mu"] == stem.loc["alphaCx", "mu_star"]
    assert stem["mu_star"].idxmax() == "alphaCx"
    s = analyse("sobol", n=256, math="fast").set_index(["objective", "factor"]).loc["biom_stem@last"]
    assert s.loc["alphaCx", "ST"] > 0.5 and s.loc["cVPD", "ST"] == 0
    assert (s["S1"] <= s["ST"] + s["S1_conf"] + s["ST_conf"]).all()
    d = analyse("dgsm", n=64).set_index(["objective", "factor"]).loc["biom_stem@last"]
    assert d.loc["cVPD", "nu"] == 0 and d["nu_scaled"].idxmax() == "alphaCx"
    # the DGSM bound is an upper bound of the total index (up to the estimates' noise)
    assert d.loc["alphaCx", "ST_upper"] >= 0.8 * s.loc["alphaCx", "ST"]


def test_the_log_likelihood_of_observations_is_an_objective():
    out = threepg.run(**threepg.example())
    dec = out[(out["variable"] == "biom_stem") & (out["date"].dt.month == 12)]
    obs = pd.DataFrame({"date": dec["date"].dt.strftime("%Y-%m"), "biom_stem": dec["value"].to_numpy()})
    f = FACTORS.iloc[:2]
    r = threepg.sensitivity(
        threepg.example(), f, objective="loglik", observations=obs, sigma={"biom_stem": 5.0}, trajectories=8, levels=4
    )
    assert list(r["objective"]) == ["loglik", "loglik"] and (r["mu_star"] > 0).all()


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(method="fast99"), "method: `fast99` is not morris, sobol or dgsm"),
        (dict(objective="biom_stem@1850-01"), "objective"),
        (dict(method="dgsm", sampling="halton"), "sampling: `halton` is not sobol or uniform"),
        (dict(conf_level=1.5), "conf_level: 1.5 is not between 0 and 1"),
        (dict(sigma={"biom_stem": 1.0}), "sigma: standard deviations need observations"),
        (dict(math="quick"), "math: `quick` is not exact or fast"),
        (dict(trajectories=-1), "trajectories: a whole number >= 0 is needed, not -1"),
        (dict(method="sobol", n=2.5), "n: a whole number >= 0 is needed, not 2.5"),
    ],
)
def test_bad_options_are_value_errors_naming_them(kw, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        threepg.sensitivity(threepg.example(), FACTORS.iloc[:2], **{"objective": "biom_stem@last", **kw})


def test_a_bad_factor_table_names_the_row():
    bad = FACTORS.copy()
    bad.loc[1, "min"] = 0.5
    with pytest.raises(ValueError, match="factors.*pFS20"):
        threepg.sensitivity(threepg.example(), bad, objective="biom_stem@last")
