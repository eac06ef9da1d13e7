"""threepg.xarray.run_grid: every cell equals run_batch of that cell's stand; dask-backed grids
(threads, and a dask.distributed LocalCluster of two processes) equal the numpy-backed run
bit for bit whatever the chunks; bad grids raise the runner's ValueErrors."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import threepg
import threepg.xarray as tx

NY, NX = 3, 4
MONTHS = pd.date_range("2000-01-01", "2029-12-01", freq="MS")


def grid(masked=((0, 1),)):
    """A 3 x 4 grid: the example's climate normal, warmer to the east, wetter to the north;
    altitude and fertility per cell; the cells of `masked` without data."""
    normal = threepg.example()["climate"]
    m = MONTHS.month.values - 1
    shift_t = np.linspace(-2.0, 2.0, NX)
    rain = np.linspace(0.8, 1.2, NY)
    clim = {}
    for name in ["tmp_min", "tmp_max", "prcp", "srad", "frost_days"]:
        base = np.asarray(normal[name], dtype=float)[m]
        v = np.broadcast_to(base[:, None, None], (len(MONTHS), NY, NX)).copy()
        if name.startswith("tmp"):
            v += shift_t[None, None, :]
        if name == "prcp":
            v *= rain[None, :, None]
        clim[name] = (("time", "y", "x"), v)
    coords = {"y": np.arange(NY) * 1000.0 + 5e5, "x": np.arange(NX) * 1000.0 + 2e5}
    climate = xr.Dataset(clim, coords={"time": MONTHS, **coords})
    altitude = 300.0 + 100.0 * np.arange(NY * NX, dtype=float).reshape(NY, NX)
    fertility = np.linspace(0.4, 0.9, NY * NX).reshape(NY, NX)
    for y, x in masked:
        fertility[y, x] = np.nan
    site = xr.Dataset({"altitude": (("y", "x"), altitude), "fertility": (("y", "x"), fertility)}, coords=coords)
    return site, climate


def stand():
    s = threepg.example()
    del s["climate"]
    return s


DRAWS = pd.DataFrame({"alphaCx": [0.05, 0.06, 0.07, 0.08, 0.065]})


def test_every_cell_is_run_batch_of_its_own_stand():
    site, climate = grid()
    ds = tx.run_grid(site, climate, stand(), draws=DRAWS, variables=["biom_stem", "dbh"], at=["2010-12", "last"], every_draw=True)
    assert ds.biom_stem.dims == ("time", "species", "quantile", "y", "x")
    assert ds.biom_stem_draws.dims == ("time", "species", "draw", "y", "x")
    assert [str(t)[:10] for t in ds.time.values] == ["2010-12-31", "2029-12-31"]
    assert list(ds["quantile"].values) == [0.05, 0.5, 0.95]
    assert np.isnan(ds.biom_stem.values[..., 0, 1]).all() and (ds.biom_stem_n.values[..., 0, 1] == 0).all()
    for y in range(NY):
        for x in range(NX):
            if (y, x) == (0, 1):
                continue
            s = threepg.example()
            s["site"] = s["site"].assign(altitude=float(site.altitude[y, x]))
            s["species"] = s["species"].assign(fertility=float(site.fertility[y, x]))
            cell = climate.isel(y=y, x=x)
            s["climate"] = pd.DataFrame(
                {"year": MONTHS.year, "month": MONTHS.month, **{k: cell[k].values for k in climate.data_vars}}
            )
            b = threepg.run_batch(s, DRAWS, ["biom_stem", "dbh"], at=["2010-12", "last"])
            for v in ["biom_stem", "dbh"]:
                for t, date in enumerate(["2010-12-31", "2029-12-31"]):
                    expected = b[(b.variable == v) & (b.date == date)].value.values
                    got = ds[f"{v}_draws"].values[t, 0, :, y, x]
                    assert np.array_equal(got, expected), (y, x, v, date)
                    assert ds[f"{v}_mean"].values[t, 0, y, x] == pytest.approx(expected.mean(), rel=1e-14)
                    assert ds[f"{v}_sd"].values[t, 0, y, x] == pytest.approx(expected.std(ddof=1), rel=1e-12)
                    q = np.quantile(expected, [0.05, 0.5, 0.95])
                    np.testing.assert_allclose(ds[v].values[t, 0, :, y, x], q, rtol=1e-13)


def identical(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for k in a.data_vars:
        assert np.array_equal(a[k].values, b[k].values, equal_nan=True), k


def test_dask_chunks_and_a_local_cluster_give_the_numpy_result_bit_for_bit():
    distributed = pytest.importorskip("distributed")
    site, climate = grid(masked=((0, 1), (2, 3)))
    kw = dict(draws=DRAWS, variables=["biom_stem"], every_draw=True, threads=1)
    plain = tx.run_grid(site, climate, stand(), **kw)
    lazy = tx.run_grid(site.chunk({"y": 1, "x": 2}), climate.chunk({"y": 1, "x": 2, "time": -1}), stand(), **kw)
    assert lazy.biom_stem.chunks is not None
    identical(plain, lazy.compute())
    # a chunk whose cells all lack data comes back NaN, with no draws
    empty = site.copy(deep=True)
    empty["fertility"][0, :2] = np.nan
    one = tx.run_grid(empty.chunk({"y": 1, "x": 2}), climate.chunk({"y": 1, "x": 2, "time": -1}), stand(), **kw).compute()
    assert np.isnan(one.biom_stem.values[..., 0, :2]).all() and (one.biom_stem_n.values[..., 0, :2] == 0).all()
    assert np.array_equal(one.biom_stem.values[..., 1:, :], plain.biom_stem.values[..., 1:, :], equal_nan=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster):
            other = tx.run_grid(site.chunk({"y": 2}), climate.chunk({"y": 2, "time": -1}), stand(), **kw).compute()
    identical(plain, other)


def test_the_cells_with_data_go_to_the_workers_in_equal_chunks():
    distributed = pytest.importorskip("distributed")
    # 16 rows of 2 cells; data in rows 0-1 and 8-15: the grid's own 2 chunks hold 4 and 16
    a = xr.DataArray(np.zeros((16, 2)), dims=("y", "x"))
    cells = np.array([0, 1, 2, 3, *range(16, 32)])
    rows = [a.chunk({"y": 8})]
    assert tx._balanced([a], ["y", "x"], cells, (16, 2)) is None  # numpy-backed: one call
    # 300 cells with data in 150 rows chunked by the row
    b = [xr.DataArray(np.zeros((150, 2)), dims=("y", "x")).chunk({"y": 1})]
    cluster = dict(threads_per_worker=1, processes=False, dashboard_address=None)
    with distributed.LocalCluster(n_workers=2, **cluster) as c, distributed.Client(c):
        # two chunks per thread, each with its share of the 20 cells to within a row's 2
        assert tx._balanced(rows, ["y", "x"], cells, (16, 2)) == (9, 2, 3, 2)  # 6, 4, 6, 4 cells
        # never more chunks than cells with data: one in each
        assert tx._balanced(rows, ["y", "x"], np.array([0, 31]), (16, 2)) == (1, 15)
    with distributed.LocalCluster(n_workers=3, **cluster) as c, distributed.Client(c):
        # not 150 chunks of 2 cells: chunks of 64 cells or more (5), rounded to the 3 threads x 2
        assert tx._balanced(b, ["y", "x"], np.arange(300), (150, 2)) == (25,) * 6
        # the grid's 2 chunks split into 2 per thread: 6, 4, 6, 6, 4, 6 of the 32 cells
        assert tx._balanced(rows, ["y", "x"], np.arange(32), (16, 2)) == (3, 2, 3, 3, 2, 3)


def test_a_cell_with_site_values_but_no_climate_is_a_cell_without_data():
    site, climate = grid()
    full = tx.run_grid(site, climate, stand(), draws=DRAWS)
    holes = climate.copy(deep=True)
    for name in holes.data_vars:
        holes[name][:, 0, 0] = np.nan  # the first cell: site values, no climate
    for s, c in [(site, holes), (site.chunk({"y": 1}), holes.chunk({"y": 1, "time": -1}))]:
        ds = tx.run_grid(s, c, stand(), draws=DRAWS).compute()
        assert np.isnan(ds.biom_stem.values[..., 0, 0]).all() and (ds.biom_stem_n.values[..., 0, 0] == 0).all()
        rest = np.ones(ds.biom_stem.shape[-2:], dtype=bool)
        rest[0, 0] = False
        assert np.array_equal(ds.biom_stem.values[..., rest], full.biom_stem.values[..., rest], equal_nan=True)


def test_cells_as_a_list_and_the_stands_climate():
    site, climate = grid()
    flat = site.stack(cell=("y", "x")).reset_index("cell", drop=True)
    ds = tx.run_grid(flat, climate.stack(cell=("y", "x")).reset_index("cell", drop=True), stand(), draws=DRAWS)
    assert ds.biom_stem.dims == ("time", "species", "quantile", "cell")
    full = tx.run_grid(site, climate, stand(), draws=DRAWS)
    assert np.array_equal(ds.biom_stem.values.reshape(full.biom_stem.shape), full.biom_stem.values, equal_nan=True)
    # no climate: every cell takes the stand's
    only_site = tx.run_grid(site, None, threepg.example(), draws=DRAWS)
    assert np.isfinite(only_site.biom_stem.values[..., 0, 0]).all()


def test_bad_grids_raise_the_runners_messages():
    site, climate = grid()
    with pytest.raises(ValueError, match="the climate variable `frost_days` is missing"):
        tx.run_grid(site, climate.drop_vars("frost_days"), stand(), draws=DRAWS)
    gap = climate.isel(time=[i for i in range(len(MONTHS)) if i != 5])
    with pytest.raises(ValueError, match="time step 6 is in 2000-07 after 2000-05"):
        tx.run_grid(site, gap, stand(), draws=DRAWS)
    with pytest.raises(ValueError, match="`elevation` is not a site or species value"):
        tx.run_grid(site.rename(altitude="elevation"), climate, stand(), draws=DRAWS)
    partial = climate.copy(deep=True)
    partial["tmp_min"][3, 1, 1] = np.nan
    with pytest.raises(ValueError, match="`tmp_min` has no value in 2000-04"):
        tx.run_grid(site, partial, stand(), draws=DRAWS)
