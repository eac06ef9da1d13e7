"""threepg.run on every reference case equals r3PG's output bit for bit (array, long table and
xarray forms), and the command line's output."""

import pathlib
import subprocess
import tempfile
import warnings

import numpy as np
import pandas as pd
import pytest

import threepg
from conftest import case_json, cases, shared_dir

TABLES = ("site", "species", "climate", "thinning", "parameters", "size_dist")


def stand(case, reader=threepg.read_table):
    spec = case_json(case)
    tables = {}
    for name in TABLES:
        f = spec["inputs"].get(name)
        tables[name] = None if f is None else reader(case / f)
    tables["settings"] = spec["settings"]
    return tables


def reference_cells(path, species):
    """The reference output as (month, species, group, slot) indices and values."""
    ref = pd.read_csv(path, keep_default_na=False, dtype={"value": str})
    sp = ref["species"].map({s: i for i, s in enumerate(species)}).to_numpy()
    idx = (ref["month_index"].to_numpy() - 1, sp, ref["group_id"].to_numpy() - 1, ref["variable_id"].to_numpy() - 1)
    text = ref["value"].to_numpy()
    # empty = masked by run_3PG (NA), NaN = any other missing value, else the exact double
    value = np.array([np.nan if t in ("", "NaN") else float(t) for t in text])
    return idx, value


def same_bits(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    both_nan = np.isnan(a) & np.isnan(b)
    return both_nan | (a.view(np.uint64) == b.view(np.uint64))


def all_cases():
    try:
        return cases(shared_dir())
    except pytest.skip.Exception:
        return []


@pytest.mark.parametrize("case", all_cases(), ids=lambda p: p.name)
def test_every_reference_case_is_r3pgs_output_bitwise(case):
    tables = stand(case)
    names = list(tables["species"]["species"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for first_call, file in [(False, "output.csv"), (True, "output_first_call.csv")]:
            if not (case / file).exists():
                continue
            array = threepg.run(**tables, output="array", first_call=first_call)
            idx, want = reference_cells(case / file, names)
            ok = same_bits(array[idx], want)
            assert ok.all(), f"{case.name} {file}: {np.count_nonzero(~ok)} of {ok.size} cells differ"
        array = threepg.run(**tables, output="array")
        long = threepg.run(**tables)
        ds = threepg.run(**tables, output="xarray")
    # the long table: every non-NaN cell of the array, in array order
    flat = array.reshape(-1, order="F")
    assert len(long) == np.count_nonzero(~np.isnan(flat))
    assert same_bits(long["value"].to_numpy(), flat[~np.isnan(flat)]).all()
    assert list(long.columns) == ["date", "species", "group", "variable", "value"]
    # the xarray form holds the same numbers
    cat = threepg.catalogue()
    for _, o in cat.iterrows():
        assert same_bits(ds[o["name"]].values, array[:, :, o["group_id"] - 1, o["variable_id"] - 1]).all(), o["name"]


def test_inputs_read_by_pandas_are_within_1e12(shared):
    # pandas' default CSV parser is not correctly rounded: the inputs may differ in the last bit
    case = shared / "reference" / "solling_vignette_s1"
    a = threepg.run(**stand(case), output="array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = threepg.run(**stand(case, reader=pd.read_csv), output="array")
    both = ~np.isnan(a)
    assert (np.isnan(a) == np.isnan(b)).all()
    assert np.allclose(a[both], b[both], rtol=1e-12, atol=0)


def test_the_command_line_gives_the_same_long_table(shared, cli):
    exe = cli
    case = shared / "reference" / "vba_mixture_mix"
    spec = case_json(case)
    settings = ",".join(f"{k}={v}" for k, v in spec["settings"].items())
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "out.csv"
        subprocess.run([exe, "run", str(case / "inputs"), "--settings", settings, "--output", str(out)], check=True)
        cli = pd.read_csv(out, keep_default_na=False, dtype={"value": str})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ours = threepg.run(**stand(case))
    # the command line writes the 106 outputs month by month; r3PG's long table (threepg.run's)
    # also has the array's placeholder slots (zeros) and goes slot by slot: same cells, same bits
    ours = ours[ours["variable"].isin(set(threepg.catalogue()["name"]))]
    key = lambda d, s, v: list(zip(d, s, v))
    mine = dict(zip(key(ours["date"].dt.strftime("%Y-%m-%d"), ours["species"].astype(str), ours["variable"].astype(str)),
                    ours["value"].to_numpy()))
    theirs = dict(zip(key(cli["date"], cli["species"], cli["variable"]), [float(v) for v in cli["value"]]))
    assert len(mine) == len(ours) and mine.keys() == theirs.keys()
    k = list(mine)
    assert same_bits([mine[x] for x in k], [theirs[x] for x in k]).all()
