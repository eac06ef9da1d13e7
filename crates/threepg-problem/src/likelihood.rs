//! The Gaussian log-likelihood of a stand's observations with standard deviations given by the
//! user or by the `err_VARIABLE` rows of a factor or prior table (the r3PG vignette's
//! `error_solling.csv`): what sensitivity analysis and calibration both evaluate.

use crate::ParameterSpace;
use threepg_core::{Observation, Var};
use threepg_diff::{LogLikelihood, Objective as Target};

/// The standard deviations that the rows `err_VARIABLE` or `sigma:VARIABLE` of a factor table
/// give: a factor's default, a fixed row's value; rows of unknown variables are left to the
/// space's name check ([`crate::StandObjective::new`]).
pub fn error_sigmas(space: &ParameterSpace) -> Vec<(Var, f64)> {
    let factors = space.factors().iter().map(|f| (&f.name, Some(f.default)));
    let rows = factors.chain(space.fixed().iter().map(|f| (&f.name, f.value)));
    rows.filter_map(|(name, value)| {
        let var = name.strip_prefix("err_").or_else(|| name.strip_prefix("sigma:"))?;
        Some((Var::from_name(var)?, value?))
    })
    .collect()
}

/// Whether a factor or fixed row is an error standard deviation (`err_VARIABLE`, `sigma:VARIABLE`).
pub fn is_sigma(name: &str) -> bool {
    name.starts_with("err_") || name.starts_with("sigma:")
}

/// The Gaussian log-likelihood of `observations` with the standard deviations `sigmas`
/// (`VARIABLE`, sd) and, for observed variables not among them, those of the table's
/// `err_VARIABLE` / `sigma:VARIABLE` rows ([`error_sigmas`]). Also returns the observed
/// variables left out for want of a standard deviation (as the r3PG vignette's `na.rm` leaves
/// out what has no error term). Errors are threepg-diff's messages about the sigmas.
pub fn likelihood(
    observations: Vec<Observation>,
    sigmas: &[(String, f64)],
    space: &ParameterSpace,
) -> Result<(LogLikelihood, Vec<&'static str>), String> {
    let mut pairs: Vec<(String, f64)> = sigmas.to_vec();
    for (var, value) in error_sigmas(space) {
        if !pairs.iter().any(|(name, _)| name.trim() == var.name()) {
            pairs.push((var.name().to_string(), value));
        }
    }
    let sigmas = threepg_diff::spec::parse_sigmas(pairs.iter().map(|(n, v)| (n.as_str(), *v)))?;
    match threepg_diff::spec::likelihood(observations, sigmas) {
        (Target::LogLikelihood(ll), unused) => Ok((ll, unused)),
        _ => Err("the observations did not give a log-likelihood".into()),
    }
}
