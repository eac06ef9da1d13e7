//! The Python package's glue (`threepg._threepg`): conversions only. Each function takes the
//! tables as the package's Python code hands them over (per table, a dict of columns: a float64
//! numpy array or a list of strings), calls the crates the command line uses, and hands back
//! plain values and numpy arrays, from which `threepg/__init__.py` builds DataFrames and
//! Datasets. Every check is made here, by threepg-io, with the command line's messages; every
//! error is a Python `ValueError`, and a panic a `RuntimeError` (never an abort).
//!
//! The glue is behind the `python` feature (maturin turns it on), so that the workspace's own
//! build and tests need no Python.

#[cfg(feature = "python")]
mod glue;
