//! Thin adapters from [`crate::Objective`] to the traits of the method libraries, each behind
//! a cargo feature: `argmin` (argmin's `CostFunction` + `Gradient`) and `nuts` (nuts-rs'
//! `CpuLogpFunc`).

#[cfg(feature = "argmin")]
pub mod argmin;
#[cfg(feature = "nuts")]
pub mod nuts;
