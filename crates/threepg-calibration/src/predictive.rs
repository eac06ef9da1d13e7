//! Posterior predictive bands: the model run at many posterior draws on the batch engine's
//! lanes and threads, and per month the quantiles of chosen outputs over the draws (numpy's
//! default linear interpolation, R's type 7, as [`crate::diagnostics`] takes quantiles).

use crate::diagnostics::quantile_sorted;
use crate::CalibrationError;
use threepg_batch::{run_reduced, BatchOptions, Cell, Month};
use threepg_core::Var;
use threepg_problem::StandObjective;

/// The quantiles of one output over the draws, month by month.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// The species (0-based).
    pub species: usize,
    /// The output variable.
    pub variable: Var,
    /// The output rows (0 = the initial state), one per month.
    pub months: Vec<usize>,
    /// Per month, the quantiles in the order asked for (NaN where every draw is masked, e.g.
    /// before a species is planted).
    pub values: Vec<Vec<f64>>,
    /// Per month, the draws that gave a finite value there.
    pub finite: Vec<usize>,
}

/// Runs the stand of `stand` at every point of `points` (natural coordinates of its factors)
/// and returns, for each `(species, variable)` of `outputs`, the `quantiles` (probabilities in
/// [0, 1]) over the points at every output row. Masked and non-finite values are left out of a
/// month's quantiles. Memory: 9 bytes per point, output and month.
pub fn bands(
    stand: &StandObjective,
    points: &[Vec<f64>],
    outputs: &[(usize, Var)],
    quantiles: &[f64],
    options: &BatchOptions,
) -> Result<Vec<Band>, CalibrationError> {
    if points.is_empty() {
        return Err(CalibrationError::Options("no draws to predict from".into()));
    }
    if let Some(q) = quantiles.iter().find(|q| !(0.0..=1.0).contains(*q)) {
        return Err(CalibrationError::Options(format!("quantile {q} is not a probability in [0, 1]")));
    }
    let inputs: Vec<_> = points.iter().map(|x| stand.at(x).map(|(inputs, _)| inputs)).collect::<Result<_, _>>()?;
    let rows = inputs[0].n_months();
    let cells: Vec<Cell> = outputs
        .iter()
        .flat_map(|&(species, var)| (0..rows).map(move |m| Cell { species, var, month: Month::Index(m) }))
        .collect();
    let runs = |i: usize| inputs[i].clone();
    let reduced = run_reduced(points.len(), &runs, &cells, options).map_err(threepg_problem::EvalError::from)?;
    let mut out = Vec::with_capacity(outputs.len());
    for (o, &(species, variable)) in outputs.iter().enumerate() {
        let mut band = Band { species, variable, months: (0..rows).collect(), values: Vec::new(), finite: Vec::new() };
        for m in 0..rows {
            let cell = o * rows + m;
            let mut v: Vec<f64> =
                (0..points.len()).filter_map(|r| reduced.get(r, cell)).filter(|v| v.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            band.values.push(quantiles.iter().map(|&q| quantile_sorted(&v, q)).collect());
            band.finite.push(v.len());
        }
        out.push(band);
    }
    Ok(out)
}

/// `n` of `total` draws, evenly spaced (the first, then every `total/n`-th), for a predictive
/// band from a long chain without correlated neighbours; all of them when `n >= total`.
pub fn thin(total: usize, n: usize) -> Vec<usize> {
    if n >= total || n == 0 {
        return (0..total).collect();
    }
    (0..n).map(|k| k * total / n).collect()
}
