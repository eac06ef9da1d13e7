//! `threepg gradient`: the value and exact gradient of an objective (one output at one month,
//! or the Gaussian log-likelihood of observations) with respect to parameters, initial state,
//! site values and climate inputs.

use threepg_core::{Inputs, Observation};
use threepg_diff::{Objective, Wrt};

/// Parses `--wrt`: comma-separated inputs ([`threepg_diff::spec::parse_wrt`]).
pub fn parse_wrt(text: &str, inputs: &Inputs<f64>) -> Result<Vec<Wrt>, String> {
    threepg_diff::spec::parse_wrt(text.split(','), inputs).map_err(|e| format!("--wrt: {e}"))
}

/// Parses `--objective variable:NAME[:SPECIES]@last|@YYYY-MM|@first`.
pub fn parse_output_objective(text: &str, inputs: &Inputs<f64>) -> Result<Objective, String> {
    threepg_diff::spec::parse_output_objective(text, inputs).map_err(|e| format!("--objective: {e}"))
}

/// The log-likelihood objective of `observations` with `--sigma var=value,...`; observed
/// variables without a sigma are named in a note on stderr (they are left out, as the r3PG
/// vignette's `na.rm` leaves out what has no error term).
pub fn likelihood(observations: Vec<Observation>, sigma: Option<&str>) -> Result<Objective, String> {
    let pairs = sigma_pairs(sigma)?;
    let sigmas = threepg_diff::spec::parse_sigmas(pairs.iter().map(|(n, v)| (n.as_str(), *v))).map_err(sigma_error)?;
    let (objective, unused) = threepg_diff::spec::likelihood(observations, sigmas);
    note_unused(&unused);
    Ok(objective)
}

/// The pairs of `--sigma VARIABLE=SD,...`.
pub fn sigma_pairs(sigma: Option<&str>) -> Result<Vec<(String, f64)>, String> {
    let mut pairs = Vec::new();
    for pair in sigma.unwrap_or("").split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = pair.split_once('=').ok_or_else(|| format!("--sigma: `{pair}` is not VARIABLE=VALUE"))?;
        let v: f64 =
            value.trim().parse().map_err(|_| format!("--sigma: {name} = `{value}` is not a positive number"))?;
        pairs.push((name.to_string(), v));
    }
    Ok(pairs)
}

/// A message of threepg-diff about the standard deviations, as `--sigma`'s error.
pub fn sigma_error(e: String) -> String {
    if e.starts_with("give") {
        "--sigma: give a standard deviation for each observed variable to use, e.g. --sigma biom_stem=3,dbh=0.5"
            .to_string()
    } else {
        format!("--sigma: {e}")
    }
}

/// Notes the observed variables left out of the likelihood for want of a standard deviation.
pub fn note_unused(unused: &[&str]) {
    if !unused.is_empty() {
        eprintln!("note: observed variables without a --sigma are left out of the likelihood: {}", unused.join(", "));
    }
}

/// Why an objective is NaN, for the note beside its NaN derivatives.
pub fn why_nan(objective: &Objective, inputs: &Inputs<f64>) -> String {
    match objective {
        Objective::Output { variable, month, .. } => {
            let reason = if variable.info().group == "weibull" && !inputs.settings.correct_bias {
                " (the Weibull outputs are computed only with correct_bias = 1)".to_string()
            } else {
                " (it is not defined under these settings or the stand has no trees then)".to_string()
            };
            format!(
                "the output {} is NaN in {}{reason}; its derivatives are undefined and reported as NaN",
                variable.name(),
                inputs.date(*month)
            )
        }
        _ => "the objective is NaN (the model gives NaN at an observed month); its derivatives are undefined and \
              reported as NaN"
            .to_string(),
    }
}

/// A differentiated input as the gradient table names it ([`threepg_diff::spec::describe`]).
pub fn describe(w: &Wrt, inputs: &Inputs<f64>) -> (String, String) {
    threepg_diff::spec::describe(w, inputs)
}
