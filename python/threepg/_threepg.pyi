"""The Rust glue of threepg (python/src/glue.rs): conversions only; see threepg's functions."""

from typing import Any

import numpy as np
import numpy.typing as npt

Columns = dict[str, npt.NDArray[np.float64] | list[str]]
Stand = str | dict[str, Columns | None]

def example() -> dict[str, Columns]: ...
def read_csv(path: str) -> Columns: ...
def catalogue() -> dict[str, Any]: ...
def run_stand(stand: Stand, first_call: bool = False, correct: str = "") -> dict[str, Any]: ...
def run_batch(
    stand: Stand,
    parameter_sets: Columns,
    variables: list[str],
    at: list[str],
    math: str = "exact",
    threads: int = 0,
    first_call: bool = False,
    correct: str = "",
) -> dict[str, Any]: ...
def gradient(
    stand: Stand,
    wrt: list[str],
    values: list[float],
    objective: str | None,
    observations: Columns | None,
    sigma: list[tuple[str, float]],
    reverse: bool = True,
    first_call: bool = False,
    correct: str = "",
) -> dict[str, Any]: ...

def grid(
    stand: Stand,
    n: int,
    values: list[tuple[str, npt.NDArray[np.float64]]],
    climate: list[tuple[str, npt.NDArray[np.float64]]],
    months: list[str],
    draws: Columns | None,
    variables: list[str],
    at: list[str],
    quantiles: list[float],
    moments: bool = True,
    every_draw: bool = False,
    math: str = "exact",
    threads: int = 0,
    first_call: bool = False,
    correct: str = "",
) -> dict[str, Any]: ...
def parameter_space(ranges: Columns, allow_outside_defaults: bool = True) -> dict[str, Any]: ...
def sensitivity(
    stand: Stand,
    factors: Columns,
    method: str = "morris",
    objective: list[str] = ...,
    observations: Columns | None = None,
    sigma: list[tuple[str, float]] = ...,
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
    correct: str = "",
) -> dict[str, Any]: ...
def calibrate(
    stands: list[tuple[str, Stand, Columns]],
    priors: Columns,
    method: str = "nuts",
    calibrate: list[str] = ...,
    sigma: list[tuple[str, float]] = ...,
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
    checkpoint: str | None = None,
    checkpoint_every: int = 1000,
    estimate: str = "map",
    start: str = "centre",
    starts: int = 1,
    learning_rate: float = 1e-3,
    gradient_tolerance: float = 1e-6,
    relative_tolerance: float | None = None,
    math: str = "exact",
    first_call: bool = False,
    correct: str = "",
) -> dict[str, Any]: ...
