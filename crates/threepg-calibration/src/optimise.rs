//! Point estimates from many starts: the maximum a posteriori (on a posterior) or maximum
//! likelihood (on a likelihood) by [`crate::adam`] or [`crate::lbfgs`], each start on its own
//! thread, the results of all starts kept and the best one named.

use crate::CalibrationError;
use rayon::prelude::*;
use threepg_problem::objective::check_dim;
use threepg_problem::{error::finite, Bulk, EvalError, Objective, ParameterSpace};

/// What a point estimate maximises, on the unbounded coordinates `z` of a parameter space:
/// `L(x(z))` (maximum likelihood) or `L(x(z)) + ln p(x(z))` (maximum a posteriori), without the
/// log-Jacobian a sampler needs, so that the maximiser maps to the maximum in the model's
/// coordinates `x` (the transform is monotone). `L` is a log-likelihood on `x`.
pub struct Estimate<'a, L> {
    space: &'a ParameterSpace,
    likelihood: L,
    prior: bool,
}

impl<'a, L: Objective> Estimate<'a, L> {
    /// Maximum likelihood of `likelihood` over the box of `space`.
    pub fn likelihood(space: &'a ParameterSpace, likelihood: L) -> Self {
        Estimate { space, likelihood, prior: false }
    }

    /// Maximum a posteriori: `likelihood` and the priors of `space`.
    pub fn posterior(space: &'a ParameterSpace, likelihood: L) -> Self {
        Estimate { space, likelihood, prior: true }
    }
}

impl<L: Objective> Objective for Estimate<'_, L> {
    fn dim(&self) -> usize {
        self.space.dim()
    }

    fn value(&self, z: &[f64]) -> Result<f64, EvalError> {
        check_dim(self.dim(), z)?;
        let x = self.space.from_unbounded(z);
        let prior = if self.prior { self.space.log_prior(&x) } else { 0.0 };
        finite(self.likelihood.value(&x)? + prior)
    }

    fn value_and_gradient(&self, z: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.dim(), z)?;
        let x = self.space.from_unbounded(z);
        let mut value = self.likelihood.value_and_gradient(&x, grad)?;
        for ((f, &z), g) in self.space.factors().iter().zip(z).zip(grad.iter_mut()) {
            let (x, dxdz) = f.from_unbounded(z);
            if self.prior {
                let (lp, dlp) = f.log_prior(x);
                value += lp;
                *g += dlp;
            }
            *g *= dxdz;
        }
        finite(value).inspect_err(|_| grad.fill(f64::NAN))
    }
}

/// When an optimiser stops (whichever comes first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stopping {
    /// Iterations (steps) at most.
    pub max_iterations: usize,
    /// Evaluations of value and gradient at most (0: no budget).
    pub max_evaluations: usize,
    /// Stop when the Euclidean norm of the gradient is at most this (0: never).
    pub gradient_norm: f64,
    /// Stop when the objective stayed within this of its value `window` steps before, at each
    /// of those steps, relative to `max(1, |that value|)` (0: never). For L-BFGS the objective
    /// is the best value so far.
    pub relative_change: f64,
    /// The steps over which the relative change is measured (at least 1). More than one step
    /// keeps a single short step (a line search near a kink, a small Adam step) from stopping
    /// the run early.
    pub window: usize,
}

impl Default for Stopping {
    fn default() -> Self {
        Stopping { max_iterations: 1000, max_evaluations: 0, gradient_norm: 1e-6, relative_change: 0.0, window: 20 }
    }
}

impl Stopping {
    pub(crate) fn check(&self) -> Result<(), CalibrationError> {
        if self.max_iterations == 0 {
            return Err(CalibrationError::Options("the maximum number of iterations must be at least 1".into()));
        }
        if !(self.gradient_norm >= 0.0 && self.relative_change >= 0.0) {
            return Err(CalibrationError::Options("stopping tolerances must be zero or positive".into()));
        }
        if self.window == 0 {
            return Err(CalibrationError::Options("the relative change's window must be at least 1 step".into()));
        }
        Ok(())
    }

    /// Why to stop before taking step `iteration` (0-based) with `evaluations` done so far and
    /// `grad` at the current point, if at all.
    pub(crate) fn before_step(&self, iteration: usize, evaluations: usize, grad: &[f64]) -> Option<Stop> {
        if self.gradient_norm > 0.0 && norm(grad) <= self.gradient_norm {
            Some(Stop::GradientNorm)
        } else if iteration >= self.max_iterations {
            Some(Stop::Iterations)
        } else if self.max_evaluations > 0 && evaluations >= self.max_evaluations {
            Some(Stop::Evaluations)
        } else {
            None
        }
    }

    /// Whether `trace` (the objective at the start and after each step) has converged: each of
    /// the last `window` values lies within the relative-change tolerance of the value before
    /// them (relative to `max(1, |that value|)`).
    pub(crate) fn converged(&self, trace: &[f64]) -> bool {
        if self.relative_change <= 0.0 || trace.len() <= self.window {
            return false;
        }
        let (before, last) = trace.split_at(trace.len() - self.window);
        let reference = before[before.len() - 1];
        let tolerance = self.relative_change * reference.abs().max(1.0);
        last.iter().all(|v| (v - reference).abs() <= tolerance)
    }
}

/// The Euclidean norm.
pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|g| g * g).sum::<f64>().sqrt()
}

/// Why an optimiser stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The gradient norm fell below its tolerance.
    GradientNorm,
    /// A step changed the objective by less than its tolerance.
    RelativeChange,
    /// The iteration limit.
    Iterations,
    /// The evaluation budget.
    Evaluations,
    /// The line search found no better point (L-BFGS).
    LineSearch,
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stop::GradientNorm => "gradient norm",
            Stop::RelativeChange => "relative change",
            Stop::Iterations => "iterations",
            Stop::Evaluations => "evaluations",
            Stop::LineSearch => "line search",
        })
    }
}

/// The result of one optimisation (one start).
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// The starting point, in the objective's coordinates.
    pub start: Vec<f64>,
    /// The best point found.
    pub x: Vec<f64>,
    /// The objective at `x`.
    pub value: f64,
    /// The gradient at `x`.
    pub gradient: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// The objective at the start and after each iteration (for L-BFGS the best so far).
    pub trace: Vec<f64>,
    /// Evaluations of value and gradient.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: Stop,
}

impl Optimum {
    pub(crate) fn new(
        start: &[f64],
        x: Vec<f64>,
        value: f64,
        gradient: Vec<f64>,
        (iterations, trace): (usize, Vec<f64>),
        evaluations: usize,
        stop: Stop,
    ) -> Self {
        Optimum { start: start.to_vec(), x, value, gradient, iterations, trace, evaluations, stop }
    }

    /// The norm of the gradient at `x`.
    pub fn gradient_norm(&self) -> f64 {
        norm(&self.gradient)
    }
}

/// The optimiser to run from each start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// [`crate::adam`].
    Adam(crate::adam::AdamOptions),
    /// [`crate::lbfgs`].
    Lbfgs(crate::lbfgs::LbfgsOptions),
}

/// Every start's result, in the order of the starts.
#[derive(Debug)]
pub struct MultiStart {
    /// One result per start (a start where the objective fails is an error there, not the end
    /// of the others).
    pub runs: Vec<Result<Optimum, CalibrationError>>,
}

impl MultiStart {
    /// The start with the highest value, if any succeeded.
    pub fn best(&self) -> Option<(usize, &Optimum)> {
        self.runs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.as_ref().ok().map(|o| (i, o)))
            .max_by(|a, b| a.1.value.total_cmp(&b.1.value))
    }

    /// Evaluations summed over the starts.
    pub fn evaluations(&self) -> usize {
        self.runs.iter().filter_map(|r| r.as_ref().ok()).map(|o| o.evaluations).sum()
    }
}

/// Maximises `objective` from each of `starts` (in the objective's coordinates) with `method`,
/// the starts in parallel on the threads of `bulk`. Each start's result depends on that start
/// only (not on the threads).
pub fn maximize<O: Objective + ?Sized>(objective: &O, starts: &[Vec<f64>], method: &Method, bulk: &Bulk) -> MultiStart {
    let runs = bulk.install(|| {
        starts
            .par_iter()
            .map(|start| match method {
                Method::Adam(options) => crate::adam::maximize(objective, start, options),
                Method::Lbfgs(options) => crate::lbfgs::maximize(objective, start, options),
            })
            .collect()
    });
    MultiStart { runs }
}

#[cfg(test)]
mod tests {
    use super::Stopping;

    #[test]
    fn the_relative_change_is_measured_over_the_window() {
        let stopping = |window| Stopping { relative_change: 1e-9, window, ..Stopping::default() };
        let trace = [0.0, 1.0, 2.0, 2.0000000005, 2.000000001];
        assert!(stopping(2).converged(&trace));
        assert!(!stopping(3).converged(&trace), "the window reaches back to the gain from 1 to 2");
        assert!(!stopping(5).converged(&trace), "fewer steps than the window: go on");
        // a fall counts as a change (Adam is not monotone)
        assert!(!stopping(2).converged(&[0.0, 2.0, 1.5, 2.0]));
        assert!(!stopping(1).converged(&[0.0, 1.0, 1.1]));
        assert!(stopping(1).converged(&[-1e6, -1e6 + 1e-4]), "relative to the value");
        let off = Stopping { relative_change: 0.0, window: 1, ..Stopping::default() };
        assert!(!off.converged(&[1.0, 1.0, 1.0]));
    }
}
