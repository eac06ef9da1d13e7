"""threepg: the 3-PG forest growth model (3-PGpjs and 3-PGmix) as r3PG computes it, fast,
with batches of runs and exact gradients.

Nothing of the model is in Python: these functions turn DataFrames into columns, call the Rust
library threepg (the crates the ``threepg`` command line uses, so the checks and messages are
the same) with the GIL released, and turn its results into pandas and xarray objects.

A *stand* is what one run needs: a dict of r3PG's input tables (``site``, ``species``,
``climate`` and optionally ``thinning``, ``parameters``, ``size_dist``, as pandas DataFrames
with r3PG's column names, and ``settings`` as a dict such as ``{"light_model": 2}``), as
:func:`example` returns it; or the path of a folder of CSV tables or of a workbook, as the
command line reads them.

>>> import threepg
>>> stand = threepg.example()
>>> out = threepg.run(**stand)
>>> out[(out.variable == "biom_stem")].tail(1)["value"].round(2).tolist()
[262.81]
"""

from __future__ import annotations

import os
import warnings as _warnings
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from . import _threepg

__all__ = [
    "Estimate",
    "ThreepgNotice",
    "calibrate",
    "catalogue",
    "example",
    "gradient",
    "log_likelihood",
    "read_table",
    "run",
    "run_batch",
    "salib_evaluator",
    "salib_problem",
    "sensitivity",
]

_TABLES = ("site", "species", "climate", "thinning", "parameters", "size_dist")


class ThreepgNotice(UserWarning):
    """A notice of threepg's that is not a problem with the inputs: which corrections of
    r3PG's behaviours a run has on (its results are then no longer r3PG's)."""


def _columns(table: Any, name: str) -> dict[str, Any] | None:
    """A table (DataFrame, dict of columns, or anything ``pandas.DataFrame`` takes) as the glue
    takes it: numbers and booleans as contiguous float64 arrays (missing = NaN), anything else
    (text, dates, categories) as a list of strings (missing = empty; dates as ``YYYY-MM``)."""
    if table is None:
        return None
    try:
        df = table if isinstance(table, pd.DataFrame) else pd.DataFrame(table)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected a table (a DataFrame or a dict of columns): {e}") from None
    if df.columns.has_duplicates:
        col = df.columns[df.columns.duplicated()][0]
        raise ValueError(f'{name}, column "{col}": the column appears twice')
    dtypes = list(df.dtypes)
    if dtypes and all(isinstance(d, np.dtype) and d.kind in "fiub" for d in dtypes):
        # all numbers (a climate table): one transposed copy, whose rows are the columns
        block = np.ascontiguousarray(df.to_numpy(dtype=np.float64).T)
        return {str(c): block[i] for i, c in enumerate(df.columns)}
    out: dict[str, Any] = {}
    for col, s in df.items():
        dtype = s.dtype
        if isinstance(dtype, np.dtype) and dtype.kind in "fiub":
            # numpy columns have no missing marker but NaN: no NA check, no copy for float64
            out[str(col)] = np.ascontiguousarray(s.to_numpy(), dtype=np.float64)
        elif pd.api.types.is_bool_dtype(dtype) or (
            pd.api.types.is_numeric_dtype(dtype) and not isinstance(dtype, pd.CategoricalDtype)
        ):
            out[str(col)] = np.ascontiguousarray(s.to_numpy(dtype=np.float64, na_value=np.nan))
        elif pd.api.types.is_datetime64_any_dtype(dtype):
            out[str(col)] = ["" if pd.isna(v) else v.strftime("%Y-%m") for v in s]
        elif isinstance(dtype, pd.StringDtype):
            out[str(col)] = s.to_numpy(dtype=object, na_value="").tolist()
        else:
            out[str(col)] = ["" if _missing(v) else str(v) for v in s]
    return out


def _missing(v: Any) -> bool:
    return v is None or v is pd.NA or v is pd.NaT or (isinstance(v, float) and np.isnan(v))


def _settings(settings: Mapping[str, Any] | None) -> dict[str, list[str]] | None:
    """The settings dict as the settings table ``setting,value``."""
    if settings is None:
        return None
    if not isinstance(settings, Mapping):
        raise ValueError("settings: a dict is needed, e.g. {'light_model': 2, 'correct_bias': 1}")
    return {"setting": [str(k) for k in settings], "value": [str(v) for v in settings.values()]}


def _stand(stand: Any) -> Any:
    """A stand as the glue takes it: a path as it is, a dict of tables as dicts of columns."""
    if isinstance(stand, (str, os.PathLike)):
        return os.fspath(stand)
    if not isinstance(stand, Mapping):
        raise ValueError("stand: expected a dict of tables (as threepg.example() returns) or a folder or workbook path")
    unknown = sorted(set(stand) - set(_TABLES) - {"settings"})
    if unknown:
        raise ValueError(f"stand: unknown table {unknown[0]!r}; the tables are {', '.join(_TABLES)} and settings")
    out: dict[str, Any] = {name: _columns(stand.get(name), name) for name in _TABLES}
    out["settings"] = _settings(stand.get("settings"))
    return out


def _report(result: Mapping[str, Any]) -> None:
    for w in result["warnings"]:
        _warnings.warn(w, UserWarning, stacklevel=3)
    for n in result["notes"]:
        _warnings.warn(n, ThreepgNotice, stacklevel=3)


def _dates(days: np.ndarray) -> np.ndarray:
    return np.asarray(days, dtype="datetime64[D]").astype("datetime64[ns]")


_CATALOGUE: dict[str, Any] | None = None


def catalogue() -> pd.DataFrame:
    """r3PG's output catalogue: one row per output (``name, group, group_id, variable_id, unit,
    description``), ``group_id``/``variable_id`` being its place in r3PG's output array."""
    return pd.DataFrame(
        _catalogue()["outputs"], columns=["name", "group", "group_id", "variable_id", "unit", "description"]
    )


def _catalogue() -> dict[str, Any]:
    global _CATALOGUE
    if _CATALOGUE is None:
        cat = _threepg.catalogue()
        # the long table's group and variable columns are categoricals of these
        cat["dtypes"] = (pd.CategoricalDtype(list(cat["groups"])), pd.CategoricalDtype(list(cat["slots"])))
        _CATALOGUE = cat
    return _CATALOGUE


def example() -> dict[str, Any]:
    """The built-in Norway spruce stand (30 years old in 2000, simulated 2000-01 to 2029-12 with a
    mean-year climate, thinned at 40 and 50 years) as r3PG's input tables: DataFrames ``site``,
    ``species``, ``climate``, ``thinning``, ``parameters`` and the dict ``settings``.

    >>> sorted(threepg.example())
    ['climate', 'parameters', 'settings', 'site', 'species', 'thinning']
    """
    tables = _threepg.example()
    out: dict[str, Any] = {}
    for name, cols in tables.items():
        if name == "settings":
            out[name] = {s: _setting_value(v) for s, v in zip(cols["setting"], cols["value"])}
        else:
            out[name] = pd.DataFrame(cols)
    return out


def _setting_value(v: Any) -> Any:
    return int(v) if isinstance(v, float) and v.is_integer() else v


def read_table(path: str | os.PathLike) -> pd.DataFrame:
    """An r3PG input table from a CSV file, read by threepg's reader: every number exactly the
    double its shortest decimal stands for (pandas' fast parser is not always correctly rounded)."""
    return pd.DataFrame(_threepg.read_csv(os.fspath(path)))


def run(
    site: Any,
    species: Any = None,
    climate: Any = None,
    thinning: Any = None,
    parameters: Any = None,
    size_dist: Any = None,
    settings: Mapping[str, Any] | None = None,
    *,
    output: str = "long",
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> Any:
    """Runs 3-PG on one stand, computed bit for bit as r3PG 0.1.7 computes it.

    The tables are r3PG's (``run_3PG``'s arguments): DataFrames with r3PG's column names;
    ``parameters``/``size_dist`` with the parameter name column and one column per species;
    ``settings`` a dict of r3PG's settings. ``site`` may instead be a stand folder or workbook
    path (then the other tables come from it).

    ``output``:

    - ``"long"`` (default): r3PG's long table (its ``df_out = TRUE``), a DataFrame ``date``
      (datetime64, the month's last day), ``species``, ``group``, ``variable`` (categoricals)
      and ``value``: every defined cell, months fastest, then species, groups and slots;
    - ``"xarray"``: an ``xarray.Dataset`` with dimensions ``time`` and ``species``, one
      variable per output with its unit, description and group as attributes;
    - ``"array"``: r3PG's 4-D array ``[month, species, group_id, variable_id]`` (its
      ``df_out = FALSE``), NaN where r3PG has NA.

    ``first_call=True`` reproduces r3PG's very first call in an R session; ``correct`` turns on
    corrections of r3PG's behaviours (``"all"`` or names such as ``["D1", "D7"]``). Bad input
    raises ``ValueError`` with the command line's message (table, row, column); implausible
    values give warnings.
    """
    if isinstance(site, (str, os.PathLike)):
        stand: Any = os.fspath(site)
    else:
        stand = {"site": site, "species": species, "climate": climate, "thinning": thinning,
                 "parameters": parameters, "size_dist": size_dist, "settings": settings}
    if output not in ("long", "xarray", "array"):
        raise ValueError(f"output: {output!r}: expected 'long', 'xarray' or 'array'")
    long = output == "long"
    r = _threepg.run_stand(_stand(stand), long=long, first_call=bool(first_call), correct=_correct(correct))
    _report(r)
    cat = _catalogue()
    if long:
        return _long(r, cat)
    array = np.reshape(r["array"], tuple(r["dims"]), order="F")
    if output == "xarray":
        return _dataset(array, r, cat)
    return array


def _correct(correct: str | Sequence[str] | None) -> str:
    if correct is None:
        return ""
    if isinstance(correct, str):
        return correct
    return ",".join(str(c) for c in correct)


def _long(r: Mapping[str, Any], cat: Mapping[str, Any]) -> pd.DataFrame:
    """r3PG's long table from the columns the glue makes (dates as datetime64[ns] values, the
    text columns as codes): the text columns as categoricals of those codes, without copies."""
    group, variable = cat["dtypes"]
    species = pd.CategoricalDtype(list(r["species_names"]))
    return pd.DataFrame(
        {
            "date": r["date"].view("datetime64[ns]"),
            "species": pd.Categorical.from_codes(r["species_code"], dtype=species, validate=False),
            "group": pd.Categorical.from_codes(r["group"], dtype=group, validate=False),
            "variable": pd.Categorical.from_codes(r["variable"], dtype=variable, validate=False),
            "value": r["value"],
        },
        copy=False,
    )


def _dataset(array: np.ndarray, r: Mapping[str, Any], cat: Mapping[str, Any]) -> Any:
    import xarray as xr

    coords = {"time": _dates(r["dates"]), "species": list(r["species"])}
    data = {}
    for name, group, g, v, unit, description in cat["outputs"]:
        data[name] = xr.Variable(
            ("time", "species"), array[:, :, g - 1, v - 1], attrs={"units": unit, "long_name": description, "group": group}
        )
    return xr.Dataset(data, coords=coords, attrs={"source": "threepg (3-PG as r3PG 0.1.7 computes it)"})


def _parameter_sets(sets: Any, names: Sequence[str] | None) -> dict[str, Any]:
    if isinstance(sets, np.ndarray) and sets.dtype.names is None:
        if names is None:
            raise ValueError("parameter_sets: a 2-D array needs names= (one parameter name per column)")
        if sets.ndim != 2 or sets.shape[1] != len(names):
            raise ValueError(f"parameter_sets: expected a 2-D array of {len(names)} columns, got shape {sets.shape}")
        sets = pd.DataFrame(sets, columns=list(names))
    cols = _columns(sets, "parameter_sets")
    assert cols is not None
    return cols


def run_batch(
    stand: Any,
    parameter_sets: Any,
    variables: Sequence[str] = ("biom_stem",),
    at: str | Sequence[str] = "last",
    *,
    names: Sequence[str] | None = None,
    math: str = "exact",
    threads: int = 0,
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
    device: str = "cpu",
    precision: str = "double",
) -> pd.DataFrame:
    """Many runs of one stand, each with its own parameter values, on all cores (``threads``; 0 =
    all) with the GIL released.

    ``parameter_sets``: a DataFrame (or a structured array, or a 2-D array with ``names``) with
    one column per parameter (``alphaCx``, or ``alphaCx:SPECIES`` for one species), optionally
    ``run`` (the run's id; rows with the same id make one run) and ``species`` (the species the
    row's plain columns set); empty cells keep the stand's value, as the command line's
    ``--parameter-sets``. ``variables`` are kept at the months of ``at`` (``"last"``,
    ``"first"``, ``"YYYY-MM"``). ``math="exact"`` gives every value bit for bit as one run
    (on threepg's vector kernels where they give the C library's bits, docs in README);
    ``"fast"`` uses the vector kernels in any case (within 1e-12 elsewhere).

    ``device="cuda"`` runs them on the first NVIDIA GPU: the model is traced and compiled into a
    kernel at run time (needs the CUDA driver and NVRTC 12; within 1e-9 of exact; a ``ValueError``
    says what is missing). ``"cpu-kernel"`` compiles that kernel for this CPU (bit for bit exact).
    ``precision="single"`` computes in float32: on the CPU engine twice the runs per vector,
    on a kernel ``float`` (docs/single-precision.md and docs/gpu.md give its error).

    Returns the long DataFrame ``run, species, variable, date, value``.
    """
    at = [at] if isinstance(at, str) else list(at)
    variables = [variables] if isinstance(variables, str) else list(variables)
    r = _threepg.run_batch(
        _stand(stand), _parameter_sets(parameter_sets, names), variables, at,
        math=math, threads=_count(threads, "threads"), first_call=bool(first_call), correct=_correct(correct),
        device=str(device), precision=str(precision),
    )
    _report(r)
    return pd.DataFrame(
        {"run": r["run"], "species": r["species"], "variable": r["variable"], "date": _dates(r["date"]), "value": r["value"]}
    )


def gradient(
    stand: Any,
    wrt: Sequence[str],
    objective: str = "variable:biom_stem@last",
    x: Sequence[float] | np.ndarray | None = None,
    *,
    mode: str = "reverse",
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> tuple[float, np.ndarray]:
    """The value of one output at one month (``"variable:NAME[:SPECIES]@last"``, ``@first`` or
    ``@YYYY-MM``) and its exact gradient with respect to the inputs ``wrt`` (parameter names
    such as ``"alphaCx"`` or ``"alphaCx:SPECIES"``, ``"initial:biom_stem"``, ``"site:asw_i"``,
    ``"climate:tmp_ave:12"``, ...), those inputs first set to ``x`` where given (NaN keeps the
    stand's value). ``mode``: ``"reverse"`` (a tape, one sweep) or ``"forward"`` (dual numbers).
    Returns ``(value, gradient)``, the gradient a float64 array in the order of ``wrt``."""
    r = _gradient(stand, wrt, x, objective, None, None, mode, first_call, correct)
    return r["value"], r["gradient"]


def log_likelihood(
    stand: Any,
    observations: Any,
    sigmas: Mapping[str, float],
    wrt: Sequence[str] = (),
    x: Sequence[float] | np.ndarray | None = None,
    *,
    grad: bool = True,
    mode: str = "reverse",
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> Any:
    """The Gaussian log-likelihood of ``observations`` (a table ``date`` (``YYYY-MM``),
    optionally ``species``, and one column per observed output variable) with the standard
    deviations ``sigmas`` (a dict by variable), at the inputs ``wrt`` set to ``x`` (a sigma is
    an input too: ``"sigma:dbh"``). With ``grad=True`` returns ``(value, gradient)``, so that

    >>> f = lambda x: tuple(-v for v in threepg.log_likelihood(stand, obs, sigmas, wrt, x))
    >>> scipy.optimize.minimize(f, x0, jac=True, method="L-BFGS-B")  # doctest: +SKIP

    maximises it; with ``grad=False`` the value alone."""
    r = _gradient(stand, wrt, x, None, observations, sigmas, mode, first_call, correct)
    return (r["value"], r["gradient"]) if grad else r["value"]


def _gradient(stand, wrt, x, objective, observations, sigmas, mode, first_call, correct):
    if mode not in ("reverse", "forward"):
        raise ValueError(f"mode: {mode!r}: expected 'reverse' or 'forward'")
    wrt = [wrt] if isinstance(wrt, str) else [str(w) for w in wrt]
    values = [] if x is None else [float(v) for v in np.atleast_1d(np.asarray(x, dtype=np.float64))]
    sigma = [] if sigmas is None else [(str(k), float(v)) for k, v in dict(sigmas).items()]
    r = _threepg.gradient(
        _stand(stand), wrt, values, objective, _columns(observations, "observations"), sigma,
        reverse=(mode == "reverse"), first_call=bool(first_call), correct=_correct(correct),
    )
    _report(r)
    return r


def salib_problem(ranges: Any, *, allow_outside_defaults: bool = True) -> Any:
    """A SALib ``ProblemSpec`` of the factors of a parameter-range table.

    ``ranges`` is a table ``param_name, default, min, max`` (a DataFrame or a path; as
    ``threepg sensitivity --ranges`` and the r3PG vignette's ``param_solling.csv``): each row
    with a range is a factor, read with the command line's checks and messages. Rows without a
    range are fixed values: the evaluator of :func:`salib_evaluator` sets them in every run
    (the problem keeps them under ``"threepg_fixed"``). A default outside its range is accepted
    by default (these methods sample the range only).

    >>> sp = threepg.salib_problem(ranges)                     # doctest: +SKIP
    >>> sp.sample_sobol(256).evaluate(threepg.salib_evaluator(sp, stand)).analyze_sobol()  # doctest: +SKIP
    """
    from SALib import ProblemSpec

    if isinstance(ranges, (str, os.PathLike)):
        ranges = read_table(ranges)
    r = _threepg.parameter_space(_columns(ranges, "ranges"), allow_outside_defaults=bool(allow_outside_defaults))
    for w in r["warnings"]:
        _warnings.warn(w, UserWarning, stacklevel=2)
    sp = ProblemSpec(
        {
            "names": list(r["names"]),
            "bounds": [[lo, hi] for lo, hi in zip(r["lower"], r["upper"])],
            "num_vars": len(r["names"]),
        }
    )
    sp["threepg_fixed"] = dict(r["fixed"])
    sp["threepg_defaults"] = list(r["default"])
    return sp


def salib_evaluator(
    problem: Mapping[str, Any],
    stand: Any,
    variables: str | Sequence[str] = "biom_stem",
    at: str | Sequence[str] = "last",
    *,
    math: str = "exact",
    threads: int = 0,
) -> Any:
    """A function of a SALib sample matrix (one row per point, one column per factor of
    ``problem``) that runs ``stand`` at every row on all cores (:func:`run_batch`, with the
    problem's fixed values) and returns the outputs: shape ``(N,)`` for one output, else
    ``(N, K)`` with the columns variable by variable, species by species, month by month, as
    ``ProblemSpec.evaluate`` takes it. Factors are parameters (``alphaCx``, ``alphaCx:SPECIES``)
    or size-distribution coefficients."""
    names = list(problem["names"])
    fixed = dict(problem.get("threepg_fixed", {}))
    variables = [variables] if isinstance(variables, str) else list(variables)
    at = [at] if isinstance(at, str) else list(at)

    def evaluate(X: np.ndarray, *_: Any, **__: Any) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != len(names):
            raise ValueError(f"the sample matrix needs {len(names)} columns ({', '.join(names)}), got shape {X.shape}")
        sets = pd.DataFrame(X, columns=names)
        for k, v in fixed.items():
            if k not in sets:
                sets[k] = v
        long = run_batch(stand, sets, variables, at, math=math, threads=threads)
        long["run"] = long["run"].astype(int)
        keys = ["variable", "species", "date"]
        order = [tuple(k) for k in long.drop_duplicates(keys)[keys].itertuples(index=False)]
        wide = long.pivot(index="run", columns=keys, values="value").reindex(index=range(1, len(X) + 1))
        wide = wide[order]
        y = wide.to_numpy()
        return y[:, 0] if y.shape[1] == 1 else y

    return evaluate


def _factor_table(table: Any, name: str) -> dict[str, Any]:
    """One range or prior table from a DataFrame, a path, or a list of them (joined in order)."""
    tables = table if isinstance(table, (list, tuple)) else [table]
    frames = [read_table(t) if isinstance(t, (str, os.PathLike)) else pd.DataFrame(t) for t in tables]
    cols = _columns(pd.concat(frames, ignore_index=True), name)
    assert cols is not None
    return cols


def _count(v: Any, name: str) -> int:
    """A whole number >= 0 (a ValueError naming the argument otherwise, as R's package words it)."""
    try:
        n = int(v)
        ok = n == v and n >= 0
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ValueError(f"{name}: a whole number >= 0 is needed, not {v!r}")
    return n


def _optional_count(v: Any, name: str) -> int | None:
    return None if v is None else _count(v, name)


def sensitivity(
    stand: Any,
    factors: Any,
    *,
    method: str = "morris",
    objective: str | Sequence[str] = "loglik",
    observations: Any = None,
    sigma: Mapping[str, float] | None = None,
    trajectories: int = 1000,
    levels: int = 20,
    jump: int | None = None,
    pool: int | None = None,
    n: int | None = None,
    second_order: bool = False,
    sampling: str = "sobol",
    seed: int = 0,
    resamples: int = 1000,
    conf_level: float = 0.95,
    math: str = "exact",
    strict: bool = False,
    allow_outside_defaults: bool = False,
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> pd.DataFrame:
    """Global sensitivity analysis of a stand: Morris, Sobol or DGSM, as ``threepg sensitivity``
    and R's ``sensitivity_3PG`` compute it (the Rust crates threepg-sensitivity and
    threepg-stand-sensitivity; same seed, same numbers).

    ``factors`` is a table ``param_name, default, min, max`` (a DataFrame, a path, or a list of
    them joined in order; as r3PG's vignette's ``param_solling.csv``): rows with a range are the
    factors (parameters, ``size_dist`` coefficients, ``initial:biom_stem``, ``site:asw_i``,
    ``err_VARIABLE`` standard deviations), rows without one set a fixed value.

    ``objective``: one or more of ``"loglik"`` (the Gaussian log-likelihood of
    ``observations``, with the ``err_`` rows and ``sigma`` as standard deviations),
    ``"loglik:each"``, ``"loglik:VARIABLE"``, ``"NAME[:SPECIES]@WHEN"`` (``WHEN``: ``last``,
    ``first``, ``YYYY-MM``), ``"mean:NAME@A..B"`` or ``"sum:NAME@A..B/STEP"``.

    ``method``:

    - ``"morris"``: elementary effects on ``trajectories`` trajectories of a grid of ``levels``
      levels (``jump`` in grid steps, default ``levels / 2``; ``pool``: keep the most dispersed
      trajectories of a pool this large); columns ``mu, mu_star, sigma, mu_star_conf``;
    - ``"sobol"``: first-order and total indices (Saltelli 2010, Jansen 1999) on ``n`` base
      points of a scrambled Sobol sequence (default 1024), ``second_order`` for its design's
      extra rows; columns ``S1, S1_conf, ST, ST_conf``;
    - ``"dgsm"``: derivative-based measures from exact reverse-mode gradients at ``n`` points
      (default 1000; ``sampling`` ``"sobol"`` or ``"uniform"``); columns ``nu, nu_scaled,
      ST_upper`` (the upper bound of the total index).

    Confidence intervals come from a bootstrap (``resamples``, ``conf_level``). Points where an
    objective is not finite are dropped and said (a ``ThreepgNotice``), or are an error with
    ``strict``. Returns a DataFrame with one row per objective and factor.

    >>> ex = threepg.example()
    >>> f = pd.DataFrame({"param_name": ["alphaCx", "pFS20"], "default": [0.05, 0.15],
    ...                   "min": [0.03, 0.1], "max": [0.07, 0.3]})
    >>> threepg.sensitivity(ex, f, objective="biom_stem@last", trajectories=10, levels=6)  # doctest: +SKIP
    """
    objectives = [objective] if isinstance(objective, str) else list(objective)
    r = _threepg.sensitivity(
        _stand(stand),
        _factor_table(factors, "factors"),
        method=str(method),
        objective=objectives,
        observations=_columns(observations, "observations"),
        sigma=[(str(k), float(v)) for k, v in (sigma or {}).items()],
        trajectories=_count(trajectories, "trajectories"),
        levels=_count(levels, "levels"),
        jump=_optional_count(jump, "jump"),
        pool=_optional_count(pool, "pool"),
        n=_optional_count(n, "n"),
        second_order=bool(second_order),
        sampling=str(sampling),
        seed=_count(seed, "seed"),
        resamples=_count(resamples, "resamples"),
        conf_level=float(conf_level),
        math=math,
        strict=bool(strict),
        allow_outside_defaults=bool(allow_outside_defaults),
        first_call=bool(first_call),
        correct=_correct(correct),
    )
    _report(r)
    return pd.DataFrame(r["table"])


@dataclass
class Estimate:
    """A point estimate of :func:`calibrate` (``method="lbfgs"`` or ``"adam"``), as
    ``threepg calibrate`` and R's ``calibrate_3PG`` report it.

    ``estimate``: one row per parameter (``parameter, estimate, start, min, max,
    loglik_gradient``: the best start's starting point and the log-likelihood's gradient at
    the estimate); ``starts``: one row per start (``start, objective, loglik, iterations,
    evaluations, stop``, then the point it reached); ``rmse``: the root mean square error of each
    observed variable at the first start and at the estimate; ``not_identified``: parameters
    whose likelihood gradient is zero at the best start and at the estimate (the observations
    do not inform them). ``value`` is the maximised objective (log posterior for ``"map"``,
    log-likelihood for ``"mle"``) at the estimate."""

    method: str
    estimate: pd.DataFrame
    starts: pd.DataFrame
    best_start: int
    value: float
    loglik: float
    iterations: int
    stop: str
    evaluations: int
    rmse: pd.DataFrame
    not_identified: list[str]

    @property
    def x(self) -> pd.Series:
        """The estimate as a Series indexed by parameter."""
        return pd.Series(self.estimate["estimate"].to_numpy(), index=self.estimate["parameter"], name="estimate")


def _estimate(r: Mapping[str, Any]) -> Estimate:
    names = list(r["names"])
    estimate = pd.DataFrame(
        {
            "parameter": names,
            "estimate": r["estimate"],
            "start": r["start"],
            "min": r["lower"],
            "max": r["upper"],
            "loglik_gradient": r["loglik_gradient"],
        }
    )
    s = r["starts"]
    starts = pd.DataFrame(
        {
            "start": np.arange(len(s["stop"])),
            "objective": s["objective"],
            "loglik": s["loglik"],
            "iterations": s["iterations"],
            "evaluations": s["evaluations"],
            "stop": s["stop"],
        }
    )
    at = np.asarray(s["x"], dtype=np.float64).reshape(len(starts), len(names))
    starts = pd.concat([starts, pd.DataFrame(at, columns=names)], axis=1)
    rmse = pd.DataFrame(r["rmse"], columns=["variable", "start", "estimate", "n"])
    return Estimate(
        method=r["method"],
        estimate=estimate,
        starts=starts,
        best_start=int(r["best_start"]),
        value=float(r["value"]),
        loglik=float(r["loglik"]),
        iterations=int(r["iterations"]),
        stop=str(r["stop"]),
        evaluations=int(r["evaluations"]),
        rmse=rmse,
        not_identified=list(r["not_identified"]),
    )


def calibrate(
    stand: Any,
    observations: Any,
    priors: Any,
    *,
    method: str = "nuts",
    stands: Mapping[str, tuple[Any, Any]] | None = None,
    label: str = "stand",
    calibrate: Sequence[str] | None = None,
    sigma: Mapping[str, float] | None = None,
    sigmas: str = "shared",
    ignore_outside: bool = False,
    allow_outside_defaults: bool = False,
    chains: int | None = None,
    tune: int = 1000,
    draws: int = 1000,
    mass_matrix: str = "diag",
    init: str = "prior",
    iterations: int | None = None,
    burnin: int | None = None,
    thin: int = 1,
    seed: int = 0,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: int = 1000,
    estimate: str = "map",
    start: str = "centre",
    starts: int = 1,
    learning_rate: float = 1e-3,
    gradient_tolerance: float = 1e-6,
    relative_tolerance: float | None = None,
    math: str = "exact",
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> Any:
    """Calibration of a stand's parameters against its observations: posterior draws as
    ``arviz.InferenceData`` (``method="nuts"`` or ``"dezs"``), or a point estimate as an
    :class:`Estimate` (``method="lbfgs"`` or ``"adam"``).

    The same calibration as ``threepg calibrate --method nuts|dezs`` and R's ``calibrate_3PG``
    (the Rust crates threepg-stand-calibration and threepg-calibration): the Gaussian
    log-likelihood of ``observations`` (``date``, optionally ``species``, one column per
    variable) with the ``err_VARIABLE`` rows of ``priors`` as calibrated error sigmas (or fixed
    ones in ``sigma``), the priors of ``priors`` (a table ``param_name, default, min, max[,
    mean, sd]``, a path, or a list of them joined in order; uniform, or truncated normal), and
    NUTS (nuts-rs; ``chains`` 4, ``tune``, ``draws``, ``mass_matrix`` ``"diag"`` or
    ``"low-rank"`` for strongly correlated parameters) or DEzs (``chains`` 3, ``iterations``,
    ``burnin``, ``thin``, ``checkpoint``), the chains started from the prior (``init="prior"``)
    or from draws of the Laplace approximation at the posterior's mode (``"laplace"``).
    ``calibrate`` chooses the factors by name (default: every row
    with a range); ``stands`` adds stands that share the parameters (``{label: (stand,
    observations)}``, ``sigmas="shared"`` or ``"per_stand"``).

    Returns ``arviz.InferenceData`` with the groups ``posterior`` (one variable per parameter,
    dims ``chain, draw``, in the model's units) and ``sample_stats`` (``lp`` and the sampler's
    statistics: ``diverging``, ``step_size``, ``n_steps`` for NUTS), so that ``az.summary``,
    ``az.plot_trace`` and the rest work; ``None`` while a DEzs run is within its burn-in (its
    checkpoint written). Divergences and an R-hat above 1.01 come as warnings.

    The optimisers (argmin's L-BFGS, or Adam) maximise the log posterior (``estimate="map"``)
    or the log-likelihood (``"mle"``) with exact reverse-mode gradients, in unbounded
    coordinates, from the centre of the prior box (``start="centre"``) or the defaults
    (``"defaults"``), and from ``starts - 1`` more starts drawn from the prior (``seed``); they
    stop after ``iterations`` (2000 for L-BFGS, 10,000 for Adam), when the gradient's norm is
    below ``gradient_tolerance`` or the objective (for L-BFGS the best so far) changed by at
    most ``relative_tolerance``, relative, over each of the last 20 iterations (default 1e-8
    for L-BFGS, never for Adam); Adam steps by ``learning_rate``.

    >>> est = threepg.calibrate(stand, obs, priors, method="lbfgs", starts=4)   # doctest: +SKIP
    >>> est.estimate                                                          # doctest: +SKIP
    >>> idata = threepg.calibrate(stand, obs, priors, tune=300, draws=300)   # doctest: +SKIP
    >>> import arviz as az; az.summary(idata)                                 # doctest: +SKIP
    """

    given = [(label, _stand(stand), _columns(observations, "observations"))]
    for name, (s, obs) in (stands or {}).items():
        given.append((str(name), _stand(s), _columns(obs, "observations")))
    r = _threepg.calibrate(
        given,
        _factor_table(priors, "priors"),
        method=method,
        calibrate=list(calibrate or []),
        sigma=[(str(k), float(v)) for k, v in (sigma or {}).items()],
        sigmas=sigmas,
        ignore_outside=bool(ignore_outside),
        allow_outside_defaults=bool(allow_outside_defaults),
        chains=_optional_count(chains, "chains"),
        tune=_count(tune, "tune"),
        draws=_count(draws, "draws"),
        mass_matrix=str(mass_matrix),
        init=str(init),
        iterations=_optional_count(iterations, "iterations"),
        burnin=_optional_count(burnin, "burnin"),
        thin=_count(thin, "thin"),
        seed=_count(seed, "seed"),
        checkpoint=None if checkpoint is None else os.fspath(checkpoint),
        checkpoint_every=_count(checkpoint_every, "checkpoint_every"),
        estimate=str(estimate),
        start=str(start),
        starts=_count(starts, "starts"),
        learning_rate=float(learning_rate),
        gradient_tolerance=float(gradient_tolerance),
        relative_tolerance=None if relative_tolerance is None else float(relative_tolerance),
        math=math,
        first_call=bool(first_call),
        correct=_correct(correct),
    )
    _report(r)
    if method in ("lbfgs", "adam"):
        return _estimate(r)
    if r["values"] is None:
        return None
    c, n, names = r["chains"], r["draws"], list(r["quantities"])
    values = np.asarray(r["values"]).reshape(c, n, len(names))
    posterior = {q: values[:, :, i] for i, q in enumerate(names)}
    stats = {"lp": np.asarray(r["lp"]).reshape(c, n)}
    for k, v in r["stats"].items():
        v = np.asarray(v).reshape(c, n)
        stats[k] = v.astype(bool) if k == "diverging" else v
    attrs = {
        "inference_library": "threepg",
        "sampling_method": method,
        "seed": int(seed),
        "evaluations": int(r["evaluations"]),
    }
    import arviz as az

    return az.from_dict(posterior=posterior, sample_stats=stats, attrs=attrs)
