"""The SALib round trip: a ProblemSpec from a parameter-range table, SALib's Sobol sample run by
threepg's evaluator (equal to run_batch and to single runs), SALib's analysis of it."""

import numpy as np
import pandas as pd
import pytest

import threepg

SALib = pytest.importorskip("SALib")


def ranges():
    p = threepg.example()["parameters"]
    values = dict(zip(p["parameter"], p["Picea abies"]))
    rows = [(k, values[k], 0.9 * values[k], 1.1 * values[k]) for k in ["alphaCx", "pFS2", "pFS20", "SLA0"]]
    rows.append(("fullCanAge", 5.0, None, None))  # a fixed value: set in every run
    return pd.DataFrame(rows, columns=["param_name", "default", "min", "max"])


def test_problem_sample_evaluate_analyze():
    sp = threepg.salib_problem(ranges())
    assert sp["names"] == ["alphaCx", "pFS2", "pFS20", "SLA0"]
    assert sp["num_vars"] == 4 and sp["threepg_fixed"] == {"fullCanAge": 5.0}
    stand = threepg.example()
    f = threepg.salib_evaluator(sp, stand, "biom_stem", "last")
    sp.sample_sobol(64, calc_second_order=False, seed=3)
    X = sp.samples
    sp.evaluate(f)
    Y = sp.results
    assert Y.shape == (len(X),)
    # the same values as run_batch of the rows (with the fixed value), and as single runs
    sets = pd.DataFrame(X, columns=sp["names"]).assign(fullCanAge=5.0)
    direct = threepg.run_batch(stand, sets, "biom_stem", "last")
    assert np.array_equal(direct.value.to_numpy(), Y)
    for k in [0, len(X) - 1]:
        s = threepg.example()
        p = s["parameters"].copy()
        for name, value in list(zip(sp["names"], X[k])) + [("fullCanAge", 5.0)]:
            p.loc[p["parameter"] == name, "Picea abies"] = value
        s["parameters"] = p
        out = threepg.run(**s)
        last = out[(out.variable == "biom_stem")].value.to_numpy()[-1]
        assert last == Y[k]
    sp.analyze_sobol(calc_second_order=False, print_to_console=False, seed=3)
    st = dict(zip(sp["names"], sp.analysis["ST"]))
    # quantum efficiency drives stem biomass more than the stem partitioning at 20 cm
    assert st["alphaCx"] > st["pFS20"] and st["alphaCx"] > 0.3, st


def test_several_outputs_and_bad_tables():
    sp = threepg.salib_problem(ranges())
    f = threepg.salib_evaluator(sp, threepg.example(), ["biom_stem", "dbh"], ["2010-12", "last"], math="fast")
    X = sp.sample_sobol(8, calc_second_order=False, seed=1).samples
    Y = f(X)
    assert Y.shape == (len(X), 4)
    assert np.isfinite(Y).all()
    with pytest.raises(ValueError, match="needs 4 columns"):
        f(X[:, :2])
    bad = ranges()
    bad.loc[0, "min"] = 2.0
    with pytest.raises(ValueError, match="ranges"):
        threepg.salib_problem(bad)
