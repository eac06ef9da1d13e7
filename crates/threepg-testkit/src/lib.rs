//! # threepg-testkit
//!
//! Test support for the threepg crates, used only as a dev-dependency:
//!
//! - [`shared`]: where r3PG's reference data is (`THREEPG_SHARED`, default `../shared` beside
//!   the workspace) and how to read a reference case's resolved inputs. Without the data the
//!   tests that need it are skipped visibly (this crate's build script prints a cargo warning,
//!   and [`shared::dir`] a `SKIPPED` line); `THREEPG_REQUIRE_SHARED=1` makes absence a failure.
//! - [`fixtures`]: stands built from the built-in example (`threepg_core::example`), so that a
//!   clone without the reference data still exercises gradients, batches and objectives.
//! - [`analytic`]: plain functions with known answers (Rosenbrock, Gaussian) for the methods.
//! - [`rng`]: the one seeded random number generator of the tests, and [`rng::unit`], a number
//!   that is a function of a seed alone.
//! - [`precision`]: the error of a float32 run against the `f64` model, as the docs print it.
//! - [`python`]: the Python interpreter (`THREEPG_PYTHON`) of the comparisons with Python
//!   packages (SALib, ArviZ), skipped visibly without it (`THREEPG_REQUIRE_PYTHON=1`: a failure).

#![warn(missing_docs)]

pub mod analytic;
pub mod fixtures;
pub mod precision;
pub mod python;
pub mod rng;
pub mod shared;
