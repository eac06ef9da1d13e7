"""Grids as xarray Datasets: :func:`run_grid` runs a stand over every cell of a grid (its own
site values and monthly climate) at every parameter draw, and keeps per cell the quantiles,
mean and sd over the draws, as the command line's ``threepg grid`` does (the same Rust
runner, ``threepg-grid``; nothing of the model is in Python).

The grid is numpy-backed or dask-backed. With dask the cells are run chunk by chunk through
``xarray.apply_ufunc(..., dask="parallelized")``, so the same call runs on the threads of one
machine, on a ``dask.distributed.LocalCluster``, or on a cluster of many machines (a Slurm
cluster through dask-jobqueue). Chunk along the cells only; keep ``time`` in one chunk. The
chunks run are rows of the grid with equal numbers of cells with data (:func:`_balanced`),
whatever the grid's own chunks.

>>> import threepg, threepg.xarray as tx
>>> ds = tx.run_grid(site, climate, stand, draws=draws)     # doctest: +SKIP
>>> ds.biom_stem.sel(quantile=0.5).isel(time=-1, species=0)  # doctest: +SKIP
"""

from __future__ import annotations

import functools
import os
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd
import xarray as xr

from . import _correct, _count, _parameter_sets, _report, _stand, _threepg

__all__ = ["run_grid"]


def _months(time: xr.DataArray) -> list[str]:
    """The calendar months of a time coordinate (datetime64 or cftime), as ``YYYY-MM``."""
    values = time.values
    if np.issubdtype(values.dtype, np.datetime64):
        return [str(v)[:7] for v in values.astype("datetime64[M]")]
    try:
        return [f"{v.year:04d}-{v.month:02d}" for v in values]
    except AttributeError:
        raise ValueError(
            f"climate: the coordinate `{time.name}` holds {values.dtype} values, not dates "
            "(decode the file's times, e.g. xarray.open_dataset(..., decode_times=True))"
        ) from None


def _aligned(x: Any) -> Any:
    """``x`` with every numpy array in it float64, C-contiguous and aligned, as the glue reads
    them (arrays that dask moved between processes may be neither)."""
    if isinstance(x, np.ndarray):
        return np.require(x, dtype=np.float64 if x.dtype.kind in "fiub" else None, requirements=["C", "A"])
    if isinstance(x, dict):
        return {k: _aligned(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_aligned(v) for v in x]
    return x


def _block(
    *arrays: np.ndarray, names: Sequence[str], n_values: int, size: tuple[int, int], options: Mapping[str, Any]
) -> np.ndarray:
    """The statistics of the cells of one chunk: ``arrays`` are the site and species values
    (shape ``(..., )``) then the climate (``(..., time)``); the result ``(..., output, column)``
    of ``size`` (NaN for a chunk without a cell with data)."""
    shape = arrays[0].shape[: arrays[0].ndim - (0 if n_values else 1)]
    n = int(np.prod(shape)) if shape else 1
    values = [(k, _aligned(np.asarray(a).reshape(n))) for k, a in zip(names[:n_values], arrays)]
    climate = [(k, _aligned(np.asarray(a).reshape(n * a.shape[-1]))) for k, a in zip(names[n_values:], arrays[n_values:])]
    # a cell without data (a missing site value, or no climate at all) is skipped by the runner,
    # which refuses a grid without any cell with data: such a chunk is all NaN here
    data = np.ones(n, dtype=bool)
    for _, v in values:
        data &= ~np.isnan(v)
    for _, c in climate:
        data &= ~np.isnan(c.reshape(n, -1)).all(axis=1)
    if not data.any():
        return np.full((*shape, *size), np.nan)
    out = _threepg.grid(n=n, values=values, climate=climate, **_aligned(dict(options)))
    n_out = len(out["variables"]) * len(out["months"]) * len(out["species"])
    stats = out["values"].reshape(n, n_out, len(out["stats"]))
    counts = out["n"].reshape(n, n_out, 1).astype(np.float64)
    parts = [stats, counts]
    if options.get("every_draw"):
        parts.append(out["draws"].reshape(n, n_out, len(out["draw_ids"])))
    return np.concatenate(parts, axis=2).reshape(*shape, n_out, -1)


def run_grid(
    site: xr.Dataset | None,
    climate: xr.Dataset | None,
    stand: Any,
    *,
    draws: Any = None,
    variables: Sequence[str] = ("biom_stem",),
    at: Sequence[str] = ("last",),
    quantiles: Sequence[float] = (0.05, 0.5, 0.95),
    moments: bool = True,
    every_draw: bool = False,
    math: str = "exact",
    threads: int = 0,
    first_call: bool = False,
    correct: str | Sequence[str] | None = None,
) -> xr.Dataset:
    """Runs ``stand`` over every cell of a grid at every draw, and keeps per cell the statistics
    over the draws.

    Parameters
    ----------
    site
        Site and species values per cell (``altitude``, ``soil_class``, ``fertility``, ... as
        r3PG's columns) on the grid's dimensions, e.g. ``(y, x)`` or ``(cell,)``; or ``None``.
    climate
        Monthly climate per cell (``tmp_min``, ``tmp_max``, ``prcp``, ``srad``, ``frost_days``
        and optionally ``tmp_ave``, ``vpd_day``, ``co2``, ``d13catm``; the model's units) on
        ``(time, *grid)``, one step per month; or ``None`` (the stand's climate).
    stand
        The stand every cell starts from (:func:`threepg.example`'s dict or a folder / workbook
        path); its climate may be left out when ``climate`` gives it.
    draws
        Parameter sets (a DataFrame as :func:`threepg.run_batch` takes it), or ``None`` (one run
        per cell with the stand's parameters).
    variables, at
        Outputs (of every species) and months (``"last"``, ``"first"`` or ``"YYYY-MM"``).
    quantiles, moments, every_draw
        Probabilities of the quantiles; whether to keep the mean and sd; every draw's value.
    math, threads, first_call, correct
        As for :func:`threepg.run_batch` (``threads`` per chunk; with dask keep it at 1 and let
        dask spread the chunks).

    Returns
    -------
    xarray.Dataset
        Per variable ``VAR(time, species, quantile, *grid)``, ``VAR_mean``, ``VAR_sd``,
        ``VAR_n`` (the draws with a finite value) and with ``every_draw`` ``VAR_draws(...,
        draw, ...)``: NaN where a cell has no data. Lazy (dask) when the inputs are.

    Raises
    ------
    ValueError
        The Rust runner's messages: a missing climate variable, a time axis with gaps, a cell
        with some months missing, ... .
    """
    if site is None and climate is None:
        raise ValueError("run_grid: give the site values or the climate of the cells (or both)")
    if climate is not None and "time" not in climate.dims:
        raise ValueError("climate: the Dataset needs a `time` dimension")
    value_names = list(site.data_vars) if site is not None else []
    climate_names = list(climate.data_vars) if climate is not None else []
    grid_dims = [d for d in (climate[climate_names[0]].dims if climate_names else site[value_names[0]].dims) if d != "time"]
    months = _months(climate["time"]) if climate is not None else []
    options = dict(
        stand=_stand(stand),
        months=months,
        draws=None if draws is None else _parameter_sets(draws, None),
        variables=list(variables),
        at=list(at),
        quantiles=[float(q) for q in quantiles],
        moments=moments,
        every_draw=every_draw,
        math=math,
        threads=_count(threads, "threads"),
        first_call=first_call,
        correct=_correct(correct),
    )
    arrays = [site[k] for k in value_names] + [climate[k].transpose(*grid_dims, "time") for k in climate_names]
    grid_shape = tuple(arrays[0].sizes[d] for d in grid_dims)
    # the cells with site values (few values to read), else with climate; the runner skips
    # the cells of those whose climate is missing
    cells = _with_data(arrays[: len(value_names)] or arrays, grid_dims)
    probe = _probe(arrays, grid_dims, np.unravel_index(cells[0], grid_shape), value_names, climate_names, options)
    if probe is None:
        cells = _with_data(arrays, grid_dims)
        probe = _probe(arrays, grid_dims, np.unravel_index(cells[0], grid_shape), value_names, climate_names, options)
        assert probe is not None
    n_q, n_stats = len(options["quantiles"]), len(probe["stats"])
    n_draws = len(probe["draw_ids"]) if every_draw else 0
    width = n_stats + 1 + n_draws
    n_out = len(probe["variables"]) * len(probe["months"]) * len(probe["species"])
    rows = _balanced(arrays, grid_dims, cells, grid_shape)
    if rows is not None:
        # chunks of whole rows holding equal numbers of cells with data
        arrays = [a.chunk({grid_dims[0]: rows, **{d: -1 for d in a.dims if d != grid_dims[0]}}) for a in arrays]
    block = functools.partial(
        _block, names=value_names + climate_names, n_values=len(value_names), size=(n_out, width), options=options
    )
    result = xr.apply_ufunc(
        block,
        *arrays,
        input_core_dims=[[]] * len(value_names) + [["time"]] * len(climate_names),
        output_core_dims=[["output", "column"]],
        dask="parallelized",
        output_dtypes=[np.float64],
        dask_gufunc_kwargs={"output_sizes": {"output": n_out, "column": width}},
    )
    data = result.data
    times = pd.to_datetime(np.asarray(probe["months"]), unit="D")
    coords = {"time": times, "species": list(probe["species"])}
    out = xr.Dataset(coords=coords)
    nt, ns = len(probe["months"]), len(probe["species"])
    for v, name in enumerate(probe["variables"]):
        # (*grid, output, column) with output = (time, species)
        part = data[..., v * nt * ns : (v + 1) * nt * ns, :]
        full = xr.DataArray(part.reshape(grid_shape + (nt, ns, width)), dims=(*grid_dims, "time", "species", "column"))
        if n_q:
            q = full.isel(column=slice(0, n_q)).rename(column="quantile")
            out[name] = q.assign_coords(quantile=options["quantiles"]).transpose("time", "species", "quantile", *grid_dims)
        if moments:
            out[f"{name}_mean"] = full.isel(column=n_q).transpose("time", "species", *grid_dims)
            out[f"{name}_sd"] = full.isel(column=n_q + 1).transpose("time", "species", *grid_dims)
        # a cell without data has no draw with a finite value
        out[f"{name}_n"] = full.isel(column=n_stats).fillna(0.0).transpose("time", "species", *grid_dims)
        if n_draws:
            d = full.isel(column=slice(n_stats + 1, width)).rename(column="draw")
            out[f"{name}_draws"] = d.assign_coords(draw=list(probe["draw_ids"])).transpose(
                "time", "species", "draw", *grid_dims
            )
    for d in grid_dims:
        source = site if site is not None and d in site.coords else climate
        if source is not None and d in source.coords:
            out = out.assign_coords({d: source[d]})
    _report(probe)
    return out


def _computed(arrays: list[xr.DataArray]) -> list[np.ndarray]:
    """The values of ``arrays``, computed together when dask-backed (one pass over the graph,
    one round trip to a cluster)."""
    if all(a.chunks is None for a in arrays):
        return [np.asarray(a.values) for a in arrays]
    import dask

    return [np.asarray(v) for v in dask.compute(*[a.data for a in arrays])]


def _with_data(arrays: list[xr.DataArray], grid_dims: list[str]) -> np.ndarray:
    """The cells where every one of ``arrays`` has data (row-major indices into the grid): a
    finite site value, a finite climate in the first month (a cell with some months missing is
    the runner's error, not a cell without data). Only these grid-sized slices are read
    (computed, when dask-backed)."""
    finite = None
    for a in arrays:
        ok = np.isfinite(a.isel(time=0) if "time" in a.dims else a)
        finite = ok if finite is None else finite & ok  # broadcast by the dimensions' names
    assert finite is not None
    finite = finite.transpose(*grid_dims) if grid_dims else finite
    (finite,) = _computed([finite])
    finite = finite.reshape(-1)
    cells = np.flatnonzero(finite)
    if cells.size == 0:
        raise ValueError("no cell of the grid has data (every cell has a missing value)")
    return cells


MIN_CELLS = 64
"""The fewest cells with data that :func:`run_grid` puts in a chunk of a dask-backed grid when
it can (one chunk per two threads at least)."""


def _balanced(
    arrays: list[xr.DataArray], grid_dims: list[str], cells: np.ndarray, grid_shape: tuple[int, ...]
) -> tuple[int, ...] | None:
    """Chunks of whole rows (the grid's first dimension) for dask-backed inputs (``None`` for
    numpy-backed ones), each with about as many of the cells with data (``cells``, row-major
    indices): as many chunks as the grid has, or fewer of :data:`MIN_CELLS` cells with data, and
    at least two per thread of the ``dask.distributed`` client if there is one (of this machine
    without), rounded up to a multiple of its threads; so that every worker gets an equal
    share of the runs whatever the share of cells without data in each of the grid's own
    chunks."""
    blocks = [a.chunksizes for a in arrays if a.chunks is not None]
    if not blocks or not grid_dims:
        return None
    n = max(int(np.prod([len(c[d]) for d in grid_dims if d in c])) for c in blocks)
    try:
        from distributed import get_client

        threads = sum(get_client().nthreads().values())
    except (ImportError, ValueError):
        threads = os.cpu_count() or 1  # dask's threads on this machine
    n_rows = grid_shape[0]
    # no more chunks than the grid's (its memory per chunk) or than needed for chunks of
    # MIN_CELLS cells with data (each chunk costs a task, its reads and a stand's preparation);
    # at least two per thread, so that a worker done early takes (steals) another's
    n = max(min(n, -(-len(cells) // MIN_CELLS)), 2 * threads)
    n = min(len(cells), n_rows, -(-n // threads) * threads)
    per_row = np.bincount(cells // int(np.prod(grid_shape[1:])), minlength=n_rows)
    # each chunk ends at the row where the running count comes nearest to its share
    total = np.cumsum(per_row)
    share = len(cells) * np.arange(1, n) / n
    after = np.clip(np.searchsorted(total, share, side="left"), 0, n_rows - 1)
    before = np.clip(after - 1, 0, n_rows - 1)
    ends = np.where(np.abs(total[before] - share) < np.abs(total[after] - share), before, after) + 1
    bounds = np.unique(np.concatenate([[0], np.clip(ends, 1, n_rows - 1), [n_rows]]))
    return tuple(int(b - a) for a, b in zip(bounds[:-1], bounds[1:]))


def _probe(
    arrays: list[xr.DataArray],
    grid_dims: list[str],
    cell: tuple[int, ...],
    value_names: list[str],
    climate_names: list[str],
    options: Mapping[str, Any],
) -> dict[str, Any] | None:
    """Runs the cell at ``cell`` (its indices along ``grid_dims``) at the first draw, for the
    labels; ``None`` if the cell has no climate in the first month."""
    at = _computed([a.isel(dict(zip(grid_dims, (int(i) for i in cell))), missing_dims="ignore") for a in arrays])
    values = [(n, np.array([float(v)])) for n, v in zip(value_names, at)]
    climate = [(n, _aligned(np.asarray(v, dtype=np.float64))) for n, v in zip(climate_names, at[len(value_names):])]
    if any(np.isnan(c[0]) for _, c in climate):
        return None
    probe_options = dict(options)
    draws = probe_options["draws"]
    if draws is not None:
        probe_options["draws"] = {c: v[:1] for c, v in draws.items()}
    out = _threepg.grid(n=1, values=values, climate=climate, **probe_options)
    if options.get("every_draw") and draws is not None:
        full = _threepg.grid(n=1, values=values, climate=climate, **options)
        out["draw_ids"] = full["draw_ids"]
    return out
