//! # threepg-sensitivity
//!
//! Global sensitivity analysis of any function of uniform factors, in SALib's shape: per
//! method a sampler that builds a design (a [`Matrix`]: one row per point, one column per factor,
//! in the factors' own units) and an analyser that takes the design and the objective values
//! (a matrix: one row per point, one column per objective), so that the evaluation can happen
//! anywhere — in a batch engine, on a cluster, in another program reading the design as CSV.
//!
//! - [`morris`]: elementary effects on trajectory designs (Morris 1991), optionally the most
//!   dispersed trajectories of a pool (Campolongo et al. 2007): `μ`, `μ*`, `σ`, bootstrap CI of `μ*`.
//! - [`sobol`]: first, total and second-order Sobol indices from Saltelli's design on a scrambled
//!   Sobol sequence (Saltelli 2002, 2010; Jansen 1999), bootstrap CIs.
//! - [`dgsm`]: derivative-based measures from gradients at sample points (Sobol & Kucherenko
//!   2009; Lamboni et al. 2013), the bound they give on total indices, flat factors.
//!
//! Morris and Sobol point estimates agree with SALib 1.6 on the same designs and outputs to
//! rounding (tested to 1e-12 relative). Every random draw comes from a seeded ChaCha20 stream
//! per purpose ([`bootstrap`]): results do not depend on the number of threads.
//!
//! ```
//! use threepg_sensitivity::{morris, testfns, BootstrapOptions, Factor, Problem};
//! use std::f64::consts::PI;
//! let problem = Problem::new((1..=3).map(|i| Factor::new(format!("x{i}"), -PI, PI)).collect())?;
//! let x = morris::sample(&problem, &morris::MorrisOptions { trajectories: 100, seed: 1, ..Default::default() })?;
//! let y = x.evaluate(1, |x| vec![testfns::ishigami(x, 7.0, 0.1)])?;
//! let result = morris::analyze(&problem, &x, &y, &BootstrapOptions::default())?;
//! let mu_star = &result.objectives[0].stats.mu_star;
//! assert!(mu_star[0] > mu_star[1]); // x1 matters most, x2 (additive, periodic) least
//! # Ok::<(), threepg_sensitivity::Error>(())
//! ```
#![warn(missing_docs)]

pub mod bootstrap;
pub mod dgsm;
mod error;
mod matrix;
pub mod morris;
mod problem;
pub mod sobol;
pub mod testfns;

pub use bootstrap::BootstrapOptions;
pub use error::Error;
pub use matrix::Matrix;
pub use problem::{Factor, Problem};
