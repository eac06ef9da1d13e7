//! Adam: stochastic-gradient ascent with bias-corrected moment estimates (Kingma & Ba 2015,
//! "Adam: a method for stochastic optimization", ICLR, Algorithm 1), here on an exact gradient,
//! maximising the objective (a log posterior or log-likelihood on unbounded coordinates).
//!
//! With `g_t` the gradient at step `t`:
//! `m_t = β₁ m_{t−1} + (1 − β₁) g_t`, `v_t = β₂ v_{t−1} + (1 − β₂) g_t²`,
//! `x_t = x_{t−1} + α m_t/(1 − β₁ᵗ) / (√(v_t/(1 − β₂ᵗ)) + ε)`.
//! Each step moves every coordinate by about `α` at most, so the learning rate is a step length
//! in the objective's coordinates (logits of the prior box for a calibration). A step to a point
//! where the objective is not finite is undone and the learning rate halved for the rest of
//! the run.

use crate::optimise::{Optimum, Stop, Stopping};
use crate::CalibrationError;
use threepg_problem::Objective;

/// Adam's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamOptions {
    /// The learning rate `α` (default 1e-3, as the TrunX paper's calibration).
    pub learning_rate: f64,
    /// `β₁`, the decay of the first-moment estimate (default 0.9).
    pub beta1: f64,
    /// `β₂`, the decay of the second-moment estimate (default 0.999).
    pub beta2: f64,
    /// `ε` in the denominator (default 1e-8).
    pub epsilon: f64,
    /// When to stop.
    pub stopping: Stopping,
}

impl Default for AdamOptions {
    fn default() -> Self {
        AdamOptions {
            learning_rate: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
            stopping: Stopping { max_iterations: 10_000, ..Stopping::default() },
        }
    }
}

impl AdamOptions {
    fn check(&self) -> Result<(), CalibrationError> {
        let bad = |what: &str| Err(CalibrationError::Options(what.to_string()));
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return bad("adam: the learning rate must be positive");
        }
        if !((0.0..1.0).contains(&self.beta1) && (0.0..1.0).contains(&self.beta2)) {
            return bad("adam: beta1 and beta2 must be in [0, 1)");
        }
        if self.epsilon.is_nan() || self.epsilon <= 0.0 {
            return bad("adam: epsilon must be positive");
        }
        self.stopping.check()
    }
}

/// Maximises `objective` from `start` with Adam.
pub fn maximize<O: Objective + ?Sized>(
    objective: &O,
    start: &[f64],
    options: &AdamOptions,
) -> Result<Optimum, CalibrationError> {
    options.check()?;
    let n = objective.dim();
    let mut x = start.to_vec();
    let mut grad = vec![0.0; n];
    let mut value = objective
        .value_and_gradient(&x, &mut grad)
        .map_err(|source| CalibrationError::Start { what: "adam".into(), source })?;
    let (mut m, mut v) = (vec![0.0; n], vec![0.0; n]);
    let mut alpha = options.learning_rate;
    let mut evaluations = 1;
    let mut trace = vec![value];
    let (mut b1t, mut b2t) = (1.0, 1.0);
    let mut candidate = vec![0.0; n];
    let mut candidate_grad = vec![0.0; n];
    let stop = loop {
        if let Some(stop) = options.stopping.before_step(trace.len() - 1, evaluations, &grad) {
            break stop;
        }
        b1t *= options.beta1;
        b2t *= options.beta2;
        for i in 0..n {
            m[i] = options.beta1 * m[i] + (1.0 - options.beta1) * grad[i];
            v[i] = options.beta2 * v[i] + (1.0 - options.beta2) * grad[i] * grad[i];
            let m_hat = m[i] / (1.0 - b1t);
            let v_hat = v[i] / (1.0 - b2t);
            candidate[i] = x[i] + alpha * m_hat / (v_hat.sqrt() + options.epsilon);
        }
        evaluations += 1;
        match objective.value_and_gradient(&candidate, &mut candidate_grad) {
            Ok(new) => {
                std::mem::swap(&mut x, &mut candidate);
                std::mem::swap(&mut grad, &mut candidate_grad);
                value = new;
                trace.push(value);
                if options.stopping.converged(&trace) {
                    break Stop::RelativeChange;
                }
            }
            Err(e) if e.is_recoverable() => {
                // the step left the region where the model is finite: stay, smaller steps
                alpha *= 0.5;
                trace.push(value);
            }
            Err(e) => return Err(e.into()),
        }
    };
    Ok(Optimum::new(start, x, value, grad, (trace.len() - 1, trace), evaluations, stop))
}
