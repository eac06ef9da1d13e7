//! `threepg gradient`: the value and exact gradient of an objective (one output at one month,
//! or the Gaussian log-likelihood of observations) with respect to parameters, initial state,
//! site values and climate inputs.

use threepg_core::{Inputs, Observation, Var, PARAMETERS};
use threepg_diff::{LogLikelihood, Objective, Wrt};

/// Parses `--wrt`: comma-separated parameter names (`alphaCx`, or `alphaCx:SPECIES` for another
/// species), or the longer forms of [`Wrt::parse`] (`initial:biom_stem`, `site:asw_i`,
/// `climate:tmp_ave:12`, `sigma:dbh`, `size_dist:Dscale0:SPECIES`, ...).
pub fn parse_wrt(text: &str, inputs: &Inputs<f64>) -> Result<Vec<Wrt>, String> {
    let mut out = Vec::new();
    for spec in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (head, rest) = spec.split_once(':').unwrap_or((spec, ""));
        let is_parameter = PARAMETERS.iter().any(|p| p.name == head);
        let full = if is_parameter && !rest.is_empty() { format!("parameter:{head}:{rest}") } else { spec.to_string() };
        let w = Wrt::parse(&full, inputs).map_err(|e| format!("--wrt: {e}"))?;
        if let Wrt::Parameter { name, .. } = &w {
            if !is_parameter {
                return Err(format!("--wrt: `{name}` is not a parameter; `threepg parameters` lists them"));
            }
        }
        out.push(w);
    }
    if out.is_empty() {
        return Err("--wrt: name at least one input".into());
    }
    Ok(out)
}

/// Parses `--objective variable:NAME[:SPECIES]@last|@YYYY-MM|@first`.
pub fn parse_output_objective(text: &str, inputs: &Inputs<f64>) -> Result<Objective, String> {
    let bad = || format!("--objective `{text}`: expected variable:NAME[:SPECIES]@last (or @YYYY-MM)");
    let body = text.strip_prefix("variable:").ok_or_else(bad)?;
    let (what, when) = body.split_once('@').ok_or_else(bad)?;
    let (name, species) = what.split_once(':').unwrap_or((what, ""));
    let variable = Var::from_name(name).ok_or_else(|| format!("--objective: unknown output variable `{name}`"))?;
    let species = if species.is_empty() {
        0
    } else {
        inputs.species.iter().position(|s| s.name == species).ok_or_else(|| format!("--objective: unknown species `{species}`"))?
    };
    let month = crate::select::output_row(when, inputs).map_err(|e| format!("--objective: {e}"))?;
    Ok(Objective::Output { species, variable, month })
}

/// The log-likelihood objective of `observations` with `--sigma var=value,...`; observed
/// variables without a sigma are named in a note on stderr (they are left out, as the r3PG
/// vignette's `na.rm` leaves out what has no error term).
pub fn likelihood(observations: Vec<Observation>, sigma: Option<&str>) -> Result<Objective, String> {
    let mut sigmas = Vec::new();
    for pair in sigma.unwrap_or("").split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = pair.split_once('=').ok_or_else(|| format!("--sigma: `{pair}` is not VARIABLE=VALUE"))?;
        let var = Var::from_name(name.trim()).ok_or_else(|| format!("--sigma: unknown output variable `{name}`"))?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| *v > 0.0 && v.is_finite())
            .ok_or_else(|| format!("--sigma: {name} = `{value}` is not a positive number"))?;
        if sigmas.iter().any(|(w, _)| *w == var) {
            return Err(format!("--sigma: {} is given twice", var.name()));
        }
        sigmas.push((var, v));
    }
    if sigmas.is_empty() {
        return Err("--sigma: give a standard deviation for each observed variable to use, e.g. --sigma biom_stem=3,dbh=0.5".into());
    }
    let mut unused: Vec<&str> = Vec::new();
    for o in &observations {
        let name = o.variable.name();
        if !sigmas.iter().any(|(v, _)| *v == o.variable) && !unused.contains(&name) {
            unused.push(name);
        }
    }
    if !unused.is_empty() {
        eprintln!("note: observed variables without a --sigma are left out of the likelihood: {}", unused.join(", "));
    }
    Ok(Objective::LogLikelihood(LogLikelihood { observations, sigmas }))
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
