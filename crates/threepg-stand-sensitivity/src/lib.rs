//! # threepg-stand-sensitivity
//!
//! Global sensitivity analysis of a 3-PG stand: the designs of [`threepg_sensitivity`] (Morris,
//! Sobol, DGSM; model-free numerics) evaluated through the problem layer ([`threepg_problem`]):
//!
//! - [`StandProblem`]: the factors of a [`ParameterSpace`](threepg_problem::ParameterSpace)
//!   (species parameters, size-distribution coefficients, initial stocks, site values, error
//!   sigmas `err_VAR`) and several objectives ([`Named`]) computed **from the same runs**: outputs
//!   at a month, their mean or sum over months (`threepg_diff::Objective::Outputs`), the
//!   Gaussian log-likelihood of observations in total and per observed variable
//!   ([`likelihood_terms`]);
//! - [`StandProblem::evaluate`]: the values at every row of a design, in chunks on the batch
//!   engine's lanes and threads (the problem layer's bulk form), with the non-finite points
//!   counted per objective; the values are the same bits whatever the chunk size and thread count;
//! - [`StandProblem::gradients`]: the reverse-mode gradient of each objective at every row (DGSM);
//! - [`flat`]: why a factor has no effect (the settings never read it, it is not part of the
//!   objective, or an unknown clamp/threshold);
//! - [`morris()`], [`sobol()`], [`dgsm()`]: a method from design to result, with the notes a user
//!   should read ([`Analysis`]) and the result as a table ([`ResultTable`]): what the command
//!   line and the R package both run;
//! - [`parse_objective`]: the objectives as users write them (`loglik`, `loglik:each`,
//!   `biom_stem@last`, `mean:npp@1990-01..1999-12`); the log-likelihood of observations with
//!   the factor table's `err_` standard deviations is the problem layer's
//!   [`threepg_problem::likelihood`].

#![warn(missing_docs)]

mod analysis;
mod evaluate;
pub mod flat;
mod objective;

pub use analysis::{dgsm, morris, sobol, Analysis, AnalysisError, AnalysisOptions, ResultTable};
pub use evaluate::{likelihood_terms, Error, EvalOptions, Evaluation, Gradients, Named, StandProblem};
pub use objective::{parse_objective, parse_objectives};
