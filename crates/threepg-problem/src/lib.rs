//! # threepg-problem
//!
//! The interface between the 3-PG model and every method that evaluates it at parameter
//! vectors (sensitivity analysis, optimisation, sampling):
//!
//! - [`ParameterSpace`]: named factors with bounds, priors ([`Prior`]) and the logit transform
//!   to an unbounded space with its log-Jacobian, read from a `param_name,default,min,max[,mean,sd]`
//!   table;
//! - [`Objective`]: a scalar function of a parameter vector with its value, value and gradient,
//!   and a bulk form for many points; [`FnObjective`] for plain functions, [`Posterior`] for a
//!   log posterior on the unbounded coordinates, [`StandObjective`] for 3-PG (the only part
//!   that knows about stands), [`Joint`] for several stands sharing parameters ([`joint::split`]
//!   makes their spaces);
//! - [`likelihood`]: the Gaussian log-likelihood of observations with the table's `err_`
//!   standard deviations ([`likelihood::likelihood`]);
//! - [`EvalError`]: a failed evaluation, recoverable (a non-finite stand: a rejected proposal
//!   or divergence) or not; [`SpaceError`]: a table that does not make a space (file, row,
//!   column);
//! - [`seed`]: explicit `u64` seeds, one ChaCha stream per chain or worker;
//! - [`adapters`]: argmin (`CostFunction + Gradient`, feature `argmin`) and nuts-rs
//!   (`CpuLogpFunc`, feature `nuts`).
//!
//! ```
//! use threepg_problem::{Objective, ParameterSpace, StandObjective};
//! use threepg_diff::Objective as Target;
//! let inputs = threepg_core::example::inputs();
//! let space = ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.05,0.02,0.09\n", "inline").unwrap();
//! let last = inputs.n_months() - 1;
//! let target = Target::Output { species: 0, variable: threepg_core::Var::biom_stem, month: last };
//! let f = StandObjective::new(&inputs, &target, &space).unwrap();
//! let mut grad = [0.0];
//! let v = f.value_and_gradient(&[0.06], &mut grad).unwrap();
//! assert!(v > 0.0 && grad[0] > 0.0); // t/ha, and t/ha per unit of alphaCx
//! ```

#![warn(missing_docs)]

pub mod adapters;
pub mod error;
pub mod joint;
pub mod likelihood;
pub mod objective;
pub mod seed;
pub mod space;
pub mod stand;

pub use error::{EvalError, Origin, SpaceError};
pub use joint::{Joint, Part};
pub use objective::{Bulk, FnObjective, Objective, Posterior};
pub use space::{Factor, Fixed, OutsideDefault, ParameterSpace, Prior};
pub use stand::StandObjective;
