"""threepg's Python functions on the built-in stand: objects, batches against single runs, the
GIL released, gradients against finite differences, the likelihood with scipy, and errors."""

import os
import threading
import time
import warnings

import numpy as np
import pandas as pd
import pytest

import threepg


@pytest.fixture
def stand():
    return threepg.example()


def with_parameter(stand, name, value):
    s = dict(stand)
    p = stand["parameters"].copy()
    col = p.columns[1]
    if name in set(p.iloc[:, 0]):
        p.loc[p.iloc[:, 0] == name, col] = value
    else:
        p = pd.concat([p, pd.DataFrame({p.columns[0]: [name], col: [value]})], ignore_index=True)
    s["parameters"] = p
    return s


def last(out, variable):
    return out[out["variable"] == variable]["value"].iloc[-1]


def test_example_run_gives_r3pgs_objects(stand):
    out = threepg.run(**stand)
    assert list(out.columns) == ["date", "species", "group", "variable", "value"]
    assert out["date"].dtype == np.dtype("datetime64[ns]")
    assert out["value"].dtype == np.float64
    assert out["date"].iloc[0] == pd.Timestamp("2000-01-31")
    assert out["date"].max() == pd.Timestamp("2029-12-31")
    # README's rows of the example
    row = out[(out["variable"] == "biom_stem") & (out["date"] == pd.Timestamp("2019-12-31"))]
    assert row["value"].item() == 238.33743360606027
    assert row["group"].item() == "stocks"
    a = threepg.run(**stand, output="array")
    assert a.shape == (360, 1, 10, 15)
    ds = threepg.run(**stand, output="xarray")
    assert ds["biom_stem"].dims == ("time", "species")
    assert ds["biom_stem"].attrs["units"] == "tDM ha-1"
    assert ds.sizes == {"time": 360, "species": 1}
    assert float(ds["biom_stem"].sel(time="2019-12-31").item()) == 238.33743360606027


def test_a_folder_stand_is_the_same_stand(stand, tmp_path):
    for name in ("site", "species", "climate", "thinning", "parameters"):
        stand[name].to_csv(tmp_path / f"{name}.csv", index=False)
    pd.DataFrame({"setting": list(stand["settings"]), "value": list(stand["settings"].values())}).to_csv(
        tmp_path / "settings.csv", index=False
    )
    a = threepg.run(tmp_path, output="array")
    b = threepg.run(**stand, output="array")
    assert np.allclose(a, b, rtol=1e-12, atol=0, equal_nan=True)


def test_run_batch_equals_a_loop_of_runs(stand):
    alpha = [0.04, 0.05, 0.06]
    sets = pd.DataFrame({"alphaCx": alpha, "pFS20": [0.1, 0.2, 0.15]})
    batch = threepg.run_batch(stand, sets, variables=["biom_stem", "dbh"], at=["2019-12", "last"])
    assert list(batch.columns) == ["run", "species", "variable", "date", "value"]
    assert len(batch) == 3 * 2 * 2
    for i, (a, p) in enumerate(zip(alpha, sets["pFS20"])):
        one = threepg.run(**with_parameter(with_parameter(stand, "alphaCx", a), "pFS20", p))
        for variable in ("biom_stem", "dbh"):
            for date in ("2019-12-31", "2029-12-31"):
                want = one[(one["variable"] == variable) & (one["date"] == pd.Timestamp(date))]["value"].item()
                got = batch[(batch["run"] == str(i + 1)) & (batch["variable"] == variable)
                            & (batch["date"] == pd.Timestamp(date))]["value"].item()
                assert got == want, (i, variable, date)
    # a 2-D array with names, and the fast kernels within 1e-12
    arr = threepg.run_batch(stand, sets.to_numpy(), names=["alphaCx", "pFS20"], math="fast")
    exact = batch[(batch["variable"] == "biom_stem") & (batch["date"] == pd.Timestamp("2029-12-31"))]["value"]
    assert np.allclose(arr["value"].to_numpy(), exact.to_numpy(), rtol=1e-12, atol=0)


def test_run_batch_on_the_generated_kernel_is_the_cpu_engines(stand):
    sets = pd.DataFrame({"alphaCx": [0.04, 0.05, 0.06, 0.045], "pFS20": [0.1, 0.2, 0.15, 0.3]})
    args = dict(variables=["biom_stem", "lai", "stems_n"], at=["2005-03", "last"])
    cpu = threepg.run_batch(stand, sets, **args)
    kernel = threepg.run_batch(stand, sets, device="cpu-kernel", **args)
    pd.testing.assert_frame_equal(kernel, cpu, check_exact=True)
    single = threepg.run_batch(stand, sets, device="cpu-kernel", precision="single", **args)
    assert np.allclose(single["value"], cpu["value"], rtol=1e-4, atol=0) and not single["value"].equals(cpu["value"])
    with pytest.raises(ValueError, match="device: `gpu` is not cpu, cuda or cpu-kernel"):
        threepg.run_batch(stand, sets, device="gpu")
    with pytest.raises(ValueError, match="math: fast is the CPU batch engine's"):
        threepg.run_batch(stand, sets, device="cpu-kernel", math="fast")
    # float32 lanes on the CPU engine: within 1e-4 of double, not double's values
    lanes = threepg.run_batch(stand, sets, precision="single", **args)
    assert np.allclose(lanes["value"], cpu["value"], rtol=1e-4, atol=0) and not lanes["value"].equals(cpu["value"])
    with pytest.raises(ValueError, match="precision: `half` is not double or single"):
        threepg.run_batch(stand, sets, precision="half")
    # without a GPU an error that says what is missing; with one, the CPU's values to 1e-9
    try:
        gpu = threepg.run_batch(stand, sets, device="cuda", **args)
    except ValueError as e:
        assert "no CUDA GPU: " in str(e)
    else:
        assert np.allclose(gpu["value"], cpu["value"], rtol=1e-9, atol=0)


def test_batches_release_the_gil(stand):
    sets = pd.DataFrame({"alphaCx": np.linspace(0.03, 0.07, 2000)})
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0)

    t = threading.Thread(target=count)
    start = time.perf_counter()
    t.start()
    threepg.run_batch(stand, sets, threads=1)
    end = time.perf_counter()
    done.set()
    t.join()
    # while the batch ran, the other Python thread kept running: ticks all through the call
    during = [x for x in ticks if start < x < end]
    assert len(during) > 100, len(during)
    gaps = np.diff([start] + during + [end])
    assert gaps.max() < 0.5 * (end - start), (gaps.max(), end - start)


def test_two_threads_run_batches_concurrently_faster_than_one_after_the_other(stand):
    if (os.cpu_count() or 1) < 2:
        pytest.skip("one core: threads cannot run batches at the same time")
    sets = pd.DataFrame({"alphaCx": np.linspace(0.03, 0.07, 1500)})
    threepg.run_batch(stand, sets.head(50), threads=1)  # warm up
    ratios = []
    for _ in range(3):
        start = time.perf_counter()
        a = threepg.run_batch(stand, sets, threads=1)
        b = threepg.run_batch(stand, sets, threads=1)
        one_after_the_other = time.perf_counter() - start
        results = []
        threads = [threading.Thread(target=lambda: results.append(threepg.run_batch(stand, sets, threads=1))) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        together = time.perf_counter() - start
        assert all(r.equals(a) for r in results) and a.equals(b)
        ratios.append(together / one_after_the_other)
    # two single-threaded batches at once take less than 85 % of the time of one after the other
    # (about 55 % on two idle cores); the best of three tries, for a busy machine
    assert min(ratios) < 0.85, ratios


def test_gradient_matches_finite_differences(stand):
    wrt = ["alphaCx", "initial:biom_stem"]
    x = np.array([0.05, 90.0])
    for mode in ("reverse", "forward"):
        v, g = threepg.gradient(stand, wrt, "variable:biom_stem@last", x, mode=mode)
        assert g.shape == (2,)
        for j in range(2):
            h = 1e-6 * x[j]
            up, down = x.copy(), x.copy()
            up[j] += h
            down[j] -= h
            fd = (threepg.gradient(stand, wrt, x=up)[0] - threepg.gradient(stand, wrt, x=down)[0]) / (2 * h)
            assert abs(g[j] - fd) <= 1e-5 * abs(fd), (mode, wrt[j], g[j], fd)
    # NaN keeps the stand's value
    v0, _ = threepg.gradient(stand, ["alphaCx"], x=[np.nan])
    assert v0 == last(threepg.run(**stand), "biom_stem")


def test_the_likelihood_with_scipy_finds_the_parameter_that_made_the_observations(stand):
    scipy_optimize = pytest.importorskip("scipy.optimize")
    truth = with_parameter(stand, "alphaCx", 0.05)
    out = threepg.run(**truth)
    dec = out[(out["variable"].isin(["biom_stem", "dbh"])) & (out["date"].dt.month == 12)]
    obs = dec.pivot(index="date", columns="variable", values="value").reset_index()
    obs["date"] = obs["date"].dt.strftime("%Y-%m")
    sigmas = {"biom_stem": 5.0, "dbh": 0.5}
    v, g = threepg.log_likelihood(truth, obs, sigmas, ["alphaCx"], [0.05])
    assert abs(g[0]) < 1e-6 * max(1.0, abs(v))

    def f(x):
        v, g = threepg.log_likelihood(stand, obs, sigmas, ["alphaCx"], x)
        return -v, -g

    r = scipy_optimize.minimize(f, [0.04], jac=True, method="L-BFGS-B", bounds=[(0.02, 0.08)])
    assert abs(r.x[0] - 0.05) < 1e-5, r
    assert threepg.log_likelihood(stand, obs, sigmas, ["alphaCx"], r.x, grad=False) == pytest.approx(-r.fun)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: s["site"].assign(latitude="north"), "site, row 1, column \"latitude\""),
        (lambda s: s["site"].drop(columns=["asw_max"]), "site: missing column asw_max"),
        (lambda s: s["site"].assign(soil_class=7), "site, row 1, column \"soil_class\""),
    ],
)
def test_bad_site_is_a_value_error_naming_the_place(stand, change, message):
    stand["site"] = change(stand)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        threepg.run(**stand)


def test_bad_inputs_name_the_table_row_and_column(stand):
    bad = dict(stand)
    bad["species"] = stand["species"].assign(stems_n=-5.0)
    with pytest.raises(ValueError, match=r'species, row 1, column "stems_n"'):
        threepg.run(**bad)
    bad = dict(stand)
    c = stand["climate"].copy()
    c.loc[3, "tmp_max"] = np.nan
    bad["climate"] = c
    with pytest.raises(ValueError, match=r'climate, row 4, column "tmp_max"'):
        threepg.run(**bad)
    with pytest.raises(ValueError, match="parameters"):
        threepg.run(**with_parameter(stand, "alphaCy", 0.05))
    with pytest.raises(ValueError, match="settings"):
        threepg.run(**dict(stand, settings={"light_model": 7}))
    with pytest.raises(ValueError, match="correct: "):
        threepg.run(**stand, correct="D99")
    with pytest.raises(ValueError, match="variables: unknown output variable `biom_stm`"):
        threepg.run_batch(stand, pd.DataFrame({"alphaCx": [0.05]}), variables=["biom_stm"])
    with pytest.raises(ValueError, match="wrt: "):
        threepg.gradient(stand, ["alphaCy"])
    with pytest.raises(ValueError, match="output: "):
        threepg.run(**stand, output="netcdf")
    with pytest.raises(ValueError, match="no such folder or workbook"):
        threepg.run("/nonexistent/stand")


def test_warnings_and_notices_are_python_warnings(stand):
    with pytest.warns(threepg.ThreepgNotice):
        threepg.run(**stand, correct="D1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        threepg.run(**stand)
