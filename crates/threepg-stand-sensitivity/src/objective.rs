//! The objectives of an analysis as users write them (`--objective` on the command line, the
//! `objective` argument in R), and the log-likelihood they may refer to.

use crate::{likelihood_terms, Named};
use threepg_core::{Inputs, Var};
use threepg_diff::{LogLikelihood, Objective as Target, Reduce};

/// Parses one objective `spec` of `inputs` into its named targets:
///
/// - `loglik` (the total log-likelihood `ll`), `loglik:each` (the total and each observed
///   variable's term), `loglik:VARIABLE` (one term);
/// - `NAME[:SPECIES]@WHEN` or `variable:NAME[:SPECIES]@WHEN`: an output at one month (`last`,
///   `first`, `YYYY-MM`);
/// - `mean:NAME[:SPECIES]@MONTHS` or `sum:…`: the mean or sum over months, `MONTHS` being
///   `A..B`, `A..B/STEP` or `A,B,…`.
///
/// The first species is meant when none is named. Errors read `` `SPEC`: why ``.
pub fn parse_objective(spec: &str, inputs: &Inputs<f64>, ll: Option<&LogLikelihood>) -> Result<Vec<Named>, String> {
    let bad = |why: String| format!("`{spec}`: {why}");
    if let Some(rest) = spec.strip_prefix("loglik").filter(|r| r.is_empty() || r.starts_with(':')) {
        let ll = ll.ok_or_else(|| bad("a log-likelihood needs observations".into()))?;
        let terms = likelihood_terms(ll);
        return match rest.trim_start_matches(':') {
            "" => Ok(terms.into_iter().take(1).collect()),
            "each" => Ok(terms),
            v => {
                let name = format!("loglik:{v}");
                let var = Var::from_name(v)
                    .ok_or_else(|| bad(format!("unknown output variable `{v}` (`threepg variables` lists them)")))?;
                match terms.into_iter().find(|t| t.name == name) {
                    Some(t) => Ok(vec![t]),
                    // a single observed variable: its term is the total
                    None if ll.observations.iter().all(|o| o.variable == var) && !ll.observations.is_empty() => {
                        Ok(vec![Named { name, target: Target::LogLikelihood(ll.clone()) }])
                    }
                    None => Err(bad(format!("no observations of {v} with a standard deviation"))),
                }
            }
        };
    }
    let (reduce, body) = match spec.split_once(':') {
        Some(("mean", b)) => (Some(Reduce::Mean), b),
        Some(("sum", b)) => (Some(Reduce::Sum), b),
        Some(("variable", b)) => (None, b),
        _ => (None, spec),
    };
    let (what, when) =
        body.split_once('@').ok_or_else(|| bad("expected NAME[:SPECIES]@WHEN, mean:NAME@MONTHS or loglik".into()))?;
    let (name, species) = what.split_once(':').unwrap_or((what, ""));
    let variable = Var::from_name(name)
        .ok_or_else(|| bad(format!("unknown output variable `{name}` (`threepg variables` lists them)")))?;
    let species = match species {
        "" => 0,
        s => inputs.species.iter().position(|x| x.name == s).ok_or_else(|| bad(format!("unknown species `{s}`")))?,
    };
    let row = |t: &str| inputs.output_row(t.trim()).map_err(bad);
    let target = match reduce {
        None => Target::Output { species, variable, month: row(when)? },
        Some(reduce) => {
            let months = match when.split_once("..") {
                Some((from, to)) => {
                    let (to, step) = match to.split_once('/') {
                        Some((t, s)) => (
                            t,
                            s.trim()
                                .parse::<usize>()
                                .ok()
                                .filter(|&s| s > 0)
                                .ok_or_else(|| bad(format!("step `{s}` is not a positive whole number")))?,
                        ),
                        None => (to, 1),
                    };
                    let (a, b) = (row(from)?, row(to)?);
                    if a > b {
                        return Err(bad(format!("{from} is after {to}")));
                    }
                    (a..=b).step_by(step).collect()
                }
                None => when.split(',').map(row).collect::<Result<Vec<_>, _>>()?,
            };
            Target::Outputs { species, variable, months, reduce }
        }
    };
    Ok(vec![Named { name: spec.to_string(), target }])
}

/// The objectives `specs` ([`parse_objective`]; `loglik` when there is none), each name once.
pub fn parse_objectives<S: AsRef<str>>(
    specs: &[S],
    inputs: &Inputs<f64>,
    ll: Option<&LogLikelihood>,
) -> Result<Vec<Named>, String> {
    let specs: Vec<&str> = if specs.is_empty() { vec!["loglik"] } else { specs.iter().map(AsRef::as_ref).collect() };
    let mut named: Vec<Named> = Vec::new();
    for spec in specs {
        for n in parse_objective(spec, inputs, ll)? {
            if named.iter().any(|m| m.name == n.name) {
                return Err(format!("`{}` is asked for twice", n.name));
            }
            named.push(n);
        }
    }
    Ok(named)
}
