//! L-BFGS (Liu & Nocedal 1989, "On the limited memory BFGS method for large scale
//! optimization", Math. Programming 45) as argmin implements it, with the Moré–Thuente line
//! search (Moré & Thuente 1994), maximising the objective through
//! [`threepg_problem::adapters::argmin::ArgminProblem`] (one reverse sweep gives argmin both the
//! cost and the gradient of a point). A point where the objective is not finite is an infinite
//! cost, which the line search rejects.
//!
//! The objective is divided by the largest gradient entry at the start (at least 1): L-BFGS's
//! first step is the steepest-ascent direction with step length 1, which for a log-likelihood
//! of many observations would move the logit coordinates by tens of units, to the edges of the
//! box where the transform flattens every gradient. Scaled, the first step moves each
//! coordinate by at most 1; the later steps do not depend on the scale (the quasi-Newton
//! approximation absorbs it), and the tolerances are applied to the unscaled objective.

use crate::optimise::{Optimum, Stop, Stopping};
use crate::CalibrationError;
use argmin::core::{Error, Executor, Problem, Solver, State, TerminationReason, TerminationStatus, KV};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use std::sync::atomic::{AtomicUsize, Ordering};
use threepg_problem::adapters::argmin::ArgminProblem;
use threepg_problem::{Bulk, EvalError, Objective};

/// `objective / scale`, counting the evaluations (argmin's own count is lost when its line
/// search fails).
struct Scaled<'a, O: ?Sized> {
    objective: &'a O,
    scale: f64,
    evaluations: AtomicUsize,
}

impl<O: Objective + ?Sized> Objective for Scaled<'_, O> {
    fn dim(&self) -> usize {
        self.objective.dim()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        Ok(self.objective.value(x)? / self.scale)
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let v = self.objective.value_and_gradient(x, grad)?;
        grad.iter_mut().for_each(|g| *g /= self.scale);
        Ok(v / self.scale)
    }
    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        self.evaluations.fetch_add(points.len(), Ordering::Relaxed);
        self.objective.values(points, bulk).into_iter().map(|v| v.map(|v| v / self.scale)).collect()
    }
}

/// A solver that records the best objective after each iteration (`-cost · scale`: the cost is
/// the scaled objective, negated) and stops by [`Stopping::converged`] on that trace.
struct Traced<S> {
    solver: S,
    stopping: Stopping,
    scale: f64,
    trace: Vec<f64>,
}

impl<O, I: State<Float = f64>, S: Solver<O, I>> Solver<O, I> for Traced<S> {
    fn name(&self) -> &str {
        self.solver.name()
    }
    fn init(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.solver.init(problem, state)
    }
    fn next_iter(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.solver.next_iter(problem, state)
    }
    fn terminate(&mut self, state: &I) -> TerminationStatus {
        self.trace.push(-state.get_best_cost() * self.scale);
        match self.solver.terminate(state) {
            TerminationStatus::NotTerminated if self.stopping.converged(&self.trace) => {
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            }
            status => status,
        }
    }
}

/// L-BFGS's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LbfgsOptions {
    /// Past steps kept to approximate the inverse Hessian (default 50: for the tens of
    /// parameters of a calibration, nearly full BFGS at a cost that is negligible beside a
    /// gradient).
    pub memory: usize,
    /// When to stop (default: 2000 iterations, or when 20 iterations in a row raise the best
    /// value by at most 1e-8 relative, or a gradient norm of 1e-6). The evaluation budget is
    /// not available for L-BFGS (argmin counts iterations).
    pub stopping: Stopping,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            memory: 50,
            stopping: Stopping { max_iterations: 2000, relative_change: 1e-8, ..Stopping::default() },
        }
    }
}

/// Maximises `objective` from `start` with L-BFGS.
pub fn maximize<O: Objective + ?Sized>(
    objective: &O,
    start: &[f64],
    options: &LbfgsOptions,
) -> Result<Optimum, CalibrationError> {
    options.stopping.check()?;
    if options.memory == 0 {
        return Err(CalibrationError::Options("lbfgs: the memory must be at least 1".into()));
    }
    if options.stopping.max_evaluations > 0 {
        return Err(CalibrationError::Options(
            "lbfgs: an evaluation budget is not available; limit the iterations instead".into(),
        ));
    }
    let mut grad = vec![0.0; objective.dim()];
    objective
        .value_and_gradient(start, &mut grad)
        .map_err(|source| CalibrationError::Start { what: "lbfgs".into(), source })?;
    let stopping = options.stopping;
    let optimiser = |e: argmin::core::Error| CalibrationError::Optimiser(e.to_string());
    let scale = grad.iter().fold(1.0f64, |m, g| m.max(g.abs()));
    // (argmin's own cost tolerance is per step: off; the windowed one is Traced's)
    let lbfgs = LBFGS::new(MoreThuenteLineSearch::new(), options.memory)
        .with_tolerance_grad(stopping.gradient_norm / scale)
        .and_then(|s| s.with_tolerance_cost(0.0))
        .map_err(optimiser)?;
    let solver = Traced { solver: lbfgs, stopping, scale, trace: Vec::new() };
    let scaled = Scaled { objective, scale, evaluations: AtomicUsize::new(0) };
    let problem = ArgminProblem::maximize(&scaled);
    let mut result = Executor::new(problem, solver)
        .configure(|s| s.param(start.to_vec()).max_iters(stopping.max_iterations as u64))
        .ctrlc(false)
        .run()
        .map_err(optimiser)?;
    let evaluations = scaled.evaluations.load(Ordering::Relaxed);
    let trace = std::mem::take(&mut result.solver.trace);
    let state = result.state();
    let x = state.get_best_param().cloned().unwrap_or_else(|| start.to_vec());
    let iterations = state.get_iter() as usize;
    // the value and gradient at the best point (argmin keeps the cost only)
    let value = objective.value_and_gradient(&x, &mut grad)?;
    let stop = if stopping.gradient_norm > 0.0 && crate::optimise::norm(&grad) <= stopping.gradient_norm {
        Stop::GradientNorm
    } else {
        match state.get_termination_status() {
            TerminationStatus::Terminated(TerminationReason::SolverConverged) => Stop::RelativeChange,
            TerminationStatus::Terminated(TerminationReason::MaxItersReached) => Stop::Iterations,
            _ => Stop::LineSearch,
        }
    };
    Ok(Optimum::new(start, x, value, grad, (iterations, trace), evaluations + 2, stop))
}
