//! argmin: an [`Objective`] as a `CostFunction + Gradient` to minimise.
//!
//! argmin asks for the cost and the gradient of a point in separate calls; the adapter
//! evaluates both at once ([`Objective::value_and_gradient`], one reverse sweep for 3-PG) and
//! keeps the last `(x, value, gradient)`, so the second call at the same point is free.
//! A recoverable failure ([`EvalError::is_recoverable`], a non-finite stand) is an infinite
//! cost, which line searches reject; its gradient, and any unrecoverable failure, is an error
//! that stops the run.

use crate::error::EvalError;
use crate::objective::Objective;
use argmin::core::{CostFunction, Error, Gradient};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The last evaluation.
struct Last {
    x: Vec<f64>,
    value: Result<f64, EvalError>,
    gradient: Vec<f64>,
}

/// An [`Objective`] to minimise (or, with [`ArgminProblem::maximize`], its negative).
pub struct ArgminProblem<O> {
    objective: O,
    /// +1 to minimise the objective, −1 to maximise it.
    sign: f64,
    last: Mutex<Option<Last>>,
    sweeps: AtomicUsize,
}

impl<O: Objective> ArgminProblem<O> {
    /// argmin minimises `objective`.
    pub fn minimize(objective: O) -> Self {
        ArgminProblem { objective, sign: 1.0, last: Mutex::new(None), sweeps: AtomicUsize::new(0) }
    }

    /// argmin minimises `−objective` (e.g. a log-likelihood or log posterior).
    pub fn maximize(objective: O) -> Self {
        ArgminProblem { sign: -1.0, ..Self::minimize(objective) }
    }

    /// Evaluations of the objective (value and gradient) so far.
    pub fn evaluations(&self) -> usize {
        self.sweeps.load(Ordering::Relaxed)
    }

    /// The objective.
    pub fn objective(&self) -> &O {
        &self.objective
    }

    /// Runs `f` on the evaluation at `x` (computed unless it is the last one).
    fn at<T>(&self, x: &[f64], f: impl FnOnce(&Last) -> T) -> T {
        let mut last = self.last.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let hit = last
            .as_ref()
            .is_some_and(|l| l.x.len() == x.len() && l.x.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits()));
        if !hit {
            let mut gradient = vec![0.0; x.len()];
            let value = self.objective.value_and_gradient(x, &mut gradient);
            self.sweeps.fetch_add(1, Ordering::Relaxed);
            *last = Some(Last { x: x.to_vec(), value, gradient });
        }
        f(last.as_ref().expect("just evaluated"))
    }
}

impl<O: Objective> CostFunction for ArgminProblem<O> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        self.at(x, |l| match &l.value {
            Ok(v) => Ok(self.sign * v),
            Err(e) if e.is_recoverable() => Ok(f64::INFINITY),
            Err(e) => Err(e.clone().into()),
        })
    }
}

impl<O: Objective> Gradient for ArgminProblem<O> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;

    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, Error> {
        self.at(x, |l| match &l.value {
            Ok(_) => Ok(l.gradient.iter().map(|g| self.sign * g).collect()),
            Err(e) => Err(e.clone().into()),
        })
    }
}
