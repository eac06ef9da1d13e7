//! # threepg-core
//!
//! The 3-PG forest growth model (Landsberg & Waring 1997; 3-PGpjs, Sands & Landsberg 2002;
//! 3-PGmix, Forrester & Tang 2016) exactly as r3PG 0.1.7 computes it, written once against the
//! number trait [`Real`], so that the same code runs on `f64`, on SIMD lanes of many runs and on
//! numbers that carry derivatives.
//!
//! ```
//! use threepg_core::{run, FullOutput, RunOptions, Var};
//! # let inputs = threepg_core::example::inputs();
//! let mut out = FullOutput::new();
//! run(&inputs, &RunOptions::default(), &mut out);
//! let last = out.n_months() - 1;
//! println!("stem biomass: {:?} t/ha", out.get(last, 0, Var::biom_stem));
//! ```
//!
//! The processes live in modules named as forest scientists name them: [`light`],
//! [`modifiers`], [`water`], [`allocation`], [`size_distribution`], [`mortality`],
//! [`thinning`], [`isotopes`]; [`model`] runs them month by month in r3PG's order.
//!
//! The month step runs as one [`real::Block`] through [`Real::vectorized`], which a number
//! type of many runs may compile for the CPU's widest SIMD instructions (`threepg-batch` does,
//! chosen at run time). For that the process functions are `#[inline(always)]`: all of the
//! step is then compiled into the caller's instruction set.
#![warn(missing_docs)]

pub mod allocation;
pub mod catalogue;
pub mod constants;
pub mod corrections;
pub mod example;
pub mod inputs;
pub mod isotopes;
pub mod light;
pub mod model;
pub mod modifiers;
pub mod mortality;
pub mod output;
pub mod real;
pub mod size_distribution;
pub mod solar;
pub mod state;
pub mod thinning;
pub mod water;

pub use catalogue::{OutputInfo, ParameterInfo, Parameters, SizeDist, Var, OUTPUTS, PARAMETERS, SIZE_DIST};
pub use corrections::Corrections;
pub use inputs::{Climate, HeightModel, Inputs, Observation, Settings, Site, Species, SubModel, Thinning, YearMonth};
pub use model::{run, run_stepwise, Carried, RunOptions};
pub use output::{FullOutput, MonthView, Observer};
pub use real::{Mask, PowCache, Real};
