//! Point estimates of a calibration problem: the maximum a posteriori or the maximum likelihood
//! within the prior ranges, by Adam or L-BFGS from many starts (the first at the centre of the
//! ranges or at the defaults, the others drawn from the prior), in parallel.

use crate::{CalibrationProblem, Error};
use threepg_calibration::optimise::{self, Estimate, Method, MultiStart, Optimum};
use threepg_calibration::prior;
use threepg_problem::{Bulk, Objective, ParameterSpace};

/// What a point estimate maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kind {
    /// Maximum a posteriori: likelihood times prior.
    #[default]
    Map,
    /// Maximum likelihood within the prior ranges.
    Mle,
}

/// Where the first start lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FirstStart {
    /// The centre of every range.
    #[default]
    Centre,
    /// The prior table's `default` column (every default strictly inside its range).
    Defaults,
}

/// A point estimate's settings.
#[derive(Debug, Clone, Copy)]
pub struct EstimateOptions {
    /// What is maximised.
    pub kind: Kind,
    /// The optimiser, with its stopping rules.
    pub method: Method,
    /// The first start.
    pub first: FirstStart,
    /// Starts in all (at least 1): the first, and the others drawn from the prior.
    pub starts: usize,
    /// The seed of the drawn starts.
    pub seed: u64,
    /// The threads.
    pub bulk: Bulk,
}

/// A point estimate with every start's result.
pub struct Estimated {
    /// The starts, natural coordinates.
    pub starts: Vec<Vec<f64>>,
    /// Every start's optimisation (unbounded coordinates).
    pub runs: MultiStart,
    /// The start whose optimum is best.
    pub best_start: usize,
    /// The estimate, natural coordinates.
    pub x: Vec<f64>,
    /// The maximised objective there (log posterior or log-likelihood, without a Jacobian).
    pub value: f64,
    /// The log-likelihood there.
    pub loglik: f64,
    /// Its gradient with respect to the natural coordinates.
    pub gradient: Vec<f64>,
    /// The parameters whose likelihood gradient is zero at the best start and the estimate.
    pub not_identified: Vec<String>,
}

impl Estimated {
    /// The best start's optimisation.
    pub fn best(&self) -> &Optimum {
        self.runs.runs[self.best_start].as_ref().expect("the best start succeeded")
    }

    /// Every start's optimum in natural coordinates with its log-likelihood, or the error that
    /// stopped it.
    pub fn per_start<'a>(
        &'a self,
        problem: &'a CalibrationProblem,
    ) -> impl Iterator<Item = Result<(&'a Optimum, Vec<f64>, f64), String>> + 'a {
        self.runs.runs.iter().map(|r| match r {
            Ok(o) => {
                let x = problem.space().from_unbounded(&o.x);
                let ll = problem.likelihood().value(&x).unwrap_or(f64::NAN);
                Ok((o, x, ll))
            }
            Err(e) => Err(e.to_string()),
        })
    }
}

/// The starts in natural coordinates: the first at `first`, then `count - 1` drawn from the
/// prior with `seed`.
pub fn starts(space: &ParameterSpace, first: FirstStart, count: usize, seed: u64) -> Result<Vec<Vec<f64>>, Error> {
    let first = match first {
        FirstStart::Centre => space.centre(),
        FirstStart::Defaults => {
            if let Some(f) = space.factors().iter().find(|f| !(f.lower < f.default && f.default < f.upper)) {
                return Err(Error::DefaultStart {
                    name: f.name.clone(),
                    default: f.default,
                    lower: f.lower,
                    upper: f.upper,
                });
            }
            space.defaults()
        }
    };
    let mut starts = vec![first];
    starts.extend(prior::draws(space, count.saturating_sub(1), seed, 0));
    Ok(starts)
}

/// The point estimate of `problem` with `options`.
///
/// # Errors
/// A default start outside its range, no start that could be optimised, a model failure at
/// the estimate.
pub fn estimate(problem: &CalibrationProblem, options: &EstimateOptions) -> Result<Estimated, Error> {
    let space = problem.space();
    let starts = starts(space, options.first, options.starts.max(1), options.seed)?;
    let z: Vec<Vec<f64>> = starts.iter().map(|x| space.to_unbounded(x)).collect();
    let objective = match options.kind {
        Kind::Map => Estimate::posterior(space, problem.likelihood()),
        Kind::Mle => Estimate::likelihood(space, problem.likelihood()),
    };
    let runs = optimise::maximize(&objective, &z, &options.method, &options.bulk);
    let Some((best_start, best)) = runs.best() else {
        let e = runs.runs.iter().find_map(|r| r.as_ref().err()).map(|e| e.to_string()).unwrap_or_default();
        return Err(Error::NoStart(e));
    };
    let x = space.from_unbounded(&best.x);
    let value = best.value;
    let mut gradient = vec![0.0; space.dim()];
    let loglik = problem.likelihood().value_and_gradient(&x, &mut gradient).map_err(Error::Eval)?;
    let not_identified = problem.not_identified(&[&starts[best_start], &x]);
    Ok(Estimated { starts, best_start, x, value, loglik, gradient, not_identified, runs })
}
