//! # threepg-calibration
//!
//! Calibration of a model against observations, on any log density with a gradient (a
//! [`threepg_problem::Objective`], usually a [`threepg_problem::Posterior`] on the unbounded
//! coordinates of a [`threepg_problem::ParameterSpace`]): the methods never see 3-PG, so they are
//! tested on densities whose answers are known.
//!
//! - Point estimates: [`adam`] (Kingma & Ba 2015) and [`lbfgs`] (argmin's L-BFGS with a
//!   Moré–Thuente line search), both from many starts in parallel ([`optimise`]).
//! - Samplers: [`dezs`] (differential evolution with a past-states archive and snooker updates,
//!   ter Braak & Vrugt 2008, as BayesianTools' `DEzs`) and [`nuts`] (the no-U-turn sampler of
//!   nuts-rs with its step-size and mass-matrix adaptation), started from the prior or from
//!   the [`laplace`] approximation at the mode.
//! - [`diagnostics`]: rank-normalised split R-hat, bulk and tail ESS and MCSE (Vehtari et al.
//!   2021) and the highest-density interval, as ArviZ computes them; [`summary`] is
//!   `arviz.summary`.
//! - [`draws`]: the chains of a sampler, written as CSV and as an ArviZ InferenceData store
//!   ([`arviz`]).
//!
//! Every random draw comes from [`threepg_problem::seed::stream`] per chain or start: the same
//! seed gives the same draws whatever the number of threads.
#![warn(missing_docs)]

pub mod adam;
pub mod arviz;
pub mod dezs;
pub mod diagnostics;
pub mod draws;
mod error;
pub mod laplace;
pub mod lbfgs;
pub mod nuts;
pub mod optimise;
pub mod predictive;
pub mod prior;
pub mod summary;

pub use draws::{Chain, Draws};
pub use error::CalibrationError;
