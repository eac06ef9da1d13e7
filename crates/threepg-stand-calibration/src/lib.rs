//! # threepg-stand-calibration
//!
//! Calibration of 3-PG stands: the methods of [`threepg_calibration`] (which never see 3-PG)
//! on the observations of one or several stands, as the command line's `threepg calibrate` and
//! the R package's `calibrate_3PG` both run them:
//!
//! - [`CalibrationProblem`]: the stands ([`Stand`]: label, inputs, observations inside the
//!   simulated months, [`simulated`]), the calibrated space of a prior table, and their joint
//!   Gaussian log-likelihood (one stand's, or the sum over stands sharing the parameters, the
//!   error sigmas shared or per stand: [`SigmaSharing`]); with the fit's root mean square error
//!   per observed variable ([`CalibrationProblem::rmse`]) and the parameters whose likelihood
//!   gradient is exactly zero ([`CalibrationProblem::not_identified`]);
//! - [`estimate()`]: a maximum a posteriori or maximum likelihood point estimate by Adam or
//!   L-BFGS from many starts ([`EstimateOptions`], [`Estimated`]);
//! - [`sample`]: posterior draws by NUTS or DEzs (with checkpoints), in the model's coordinates.

#![warn(missing_docs)]

mod error;
mod estimate;
mod problem;
pub mod sample;

pub use error::Error;
pub use estimate::{estimate, starts, EstimateOptions, Estimated, FirstStart, Kind};
pub use problem::{simulated, CalibrationProblem, SigmaSharing, Simulated, Stand};
