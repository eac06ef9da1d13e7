//! The inputs to differentiate, objectives and error standard deviations as a user names them
//! (the command line's `--wrt`, `--objective` and `--sigma`, the R package's arguments): parsed
//! and checked here once, so that every face accepts the same text and gives the same messages.

use crate::{LogLikelihood, Objective, Wrt};
use threepg_core::{Inputs, Observation, Var, PARAMETERS};

/// Parses the inputs to differentiate: parameter names (`alphaCx`, or `alphaCx:SPECIES` for
/// another species than the first), or the longer forms of [`Wrt::parse`] (`initial:biom_stem`,
/// `site:asw_i`, `climate:tmp_ave:12`, `sigma:dbh`, `size_dist:Dscale0:SPECIES`, ...). Empty
/// names are skipped; at least one input is needed.
pub fn parse_wrt<'a>(specs: impl IntoIterator<Item = &'a str>, inputs: &Inputs<f64>) -> Result<Vec<Wrt>, String> {
    let mut out = Vec::new();
    for spec in specs.into_iter().map(str::trim).filter(|s| !s.is_empty()) {
        let (head, rest) = spec.split_once(':').unwrap_or((spec, ""));
        let is_parameter = PARAMETERS.iter().any(|p| p.name == head);
        let full = if is_parameter && !rest.is_empty() { format!("parameter:{head}:{rest}") } else { spec.to_string() };
        let w = Wrt::parse(&full, inputs)?;
        if let Wrt::Parameter { name, .. } = &w {
            if !is_parameter {
                return Err(format!("`{name}` is not a parameter; `threepg parameters` lists them"));
            }
        }
        out.push(w);
    }
    if out.is_empty() {
        return Err("name at least one input".into());
    }
    Ok(out)
}

/// Parses an output objective `variable:NAME[:SPECIES]@last|@first|@YYYY-MM`.
pub fn parse_output_objective(text: &str, inputs: &Inputs<f64>) -> Result<Objective, String> {
    let bad = || format!("`{text}`: expected variable:NAME[:SPECIES]@last (or @YYYY-MM)");
    let body = text.strip_prefix("variable:").ok_or_else(bad)?;
    let (what, when) = body.split_once('@').ok_or_else(bad)?;
    let (name, species) = what.split_once(':').unwrap_or((what, ""));
    let variable = Var::from_name(name).ok_or_else(|| format!("unknown output variable `{name}`"))?;
    let species = if species.is_empty() {
        0
    } else {
        inputs.species.iter().position(|s| s.name == species).ok_or_else(|| format!("unknown species `{species}`"))?
    };
    let month = inputs.output_row(when)?;
    Ok(Objective::Output { species, variable, month })
}

/// Checks the error standard deviations of a likelihood, given as (output variable, value):
/// known variables, each once, positive finite values, at least one.
pub fn parse_sigmas<'a>(pairs: impl IntoIterator<Item = (&'a str, f64)>) -> Result<Vec<(Var, f64)>, String> {
    let mut sigmas: Vec<(Var, f64)> = Vec::new();
    for (name, v) in pairs {
        let name = name.trim();
        let var = Var::from_name(name).ok_or_else(|| format!("unknown output variable `{name}`"))?;
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!("{name} = {v} is not a positive number"));
        }
        if sigmas.iter().any(|(w, _)| *w == var) {
            return Err(format!("{} is given twice", var.name()));
        }
        sigmas.push((var, v));
    }
    if sigmas.is_empty() {
        return Err("give a standard deviation for each observed variable to use".into());
    }
    Ok(sigmas)
}

/// The Gaussian log-likelihood objective of `observations` with `sigmas`, and the observed
/// variables that have no standard deviation (left out, as the r3PG vignette's `na.rm` leaves
/// out what has no error term).
pub fn likelihood(observations: Vec<Observation>, sigmas: Vec<(Var, f64)>) -> (Objective, Vec<&'static str>) {
    let mut unused: Vec<&'static str> = Vec::new();
    for o in &observations {
        let name = o.variable.name();
        if !sigmas.iter().any(|(v, _)| *v == o.variable) && !unused.contains(&name) {
            unused.push(name);
        }
    }
    (Objective::LogLikelihood(LogLikelihood { observations, sigmas }), unused)
}

/// A differentiated input as the gradient table names it: the input without its species, and
/// the species' name (empty for inputs of no species).
pub fn describe(w: &Wrt, inputs: &Inputs<f64>) -> (String, String) {
    let sp = |s: usize| inputs.species.get(s).map(|x| x.name.clone()).unwrap_or_else(|| s.to_string());
    match w {
        Wrt::Parameter { name, species } => (name.clone(), sp(*species)),
        Wrt::SizeDist { name, species } => (format!("size_dist:{name}"), sp(*species)),
        Wrt::Initial { name, species } => (format!("initial:{name}"), sp(*species)),
        Wrt::Site { name } => (format!("site:{name}"), String::new()),
        Wrt::Thinning { species, event, field } => (format!("thinning:{event}:{field}"), sp(*species)),
        Wrt::Climate { variable, month } => (format!("climate:{variable}:{}", inputs.date(*month)), String::new()),
        Wrt::Sigma { variable } => (format!("sigma:{}", variable.name()), String::new()),
    }
}
