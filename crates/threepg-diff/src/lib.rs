//! # threepg-diff
//!
//! Exact derivatives of the 3-PG model of `threepg-core`, whose code is written once against the
//! number trait [`threepg_core::Real`]: the same model runs here on
//!
//! - [`Dual<N>`]: forward mode, a value with `N` tangents (Jacobian-vector products, gradients
//!   of up to a few dozen inputs per pass), and
//! - [`TapeVar`]: reverse mode, a thread-local tape (the gradient of one scalar with respect to any
//!   number of inputs — parameters, initial state, every climate value — in one sweep).
//!
//! Both compute the primal value with exactly the `f64` operations of the `f64` model (bitwise
//! equal), look at values only in comparisons, and take the derivative of the branch that
//! `select` chose: the one-sided-derivative policy of `docs/gradients.md`, identical in both
//! modes (they share [`partials`]).
//!
//! ```no_run
//! use threepg_diff::{gradient, Mode, Objective, Wrt};
//! # let inputs = threepg_core::example::inputs();
//! let objective = Objective::Output { species: 0, variable: threepg_core::Var::biom_stem, month: 100 };
//! let wrt = [Wrt::parameter("alphaCx", 0), Wrt::initial("stems_n", 0), Wrt::climate("srad", 50)];
//! let (value, grad) = gradient(&inputs, &wrt, &objective, Mode::Reverse).unwrap();
//! ```
#![warn(missing_docs)]

/// The comparisons and `select` of a number type that carries derivatives: branches are decided
/// on the value alone, and `select` passes the chosen operand through with its derivatives (the
/// one-sided derivative policy of `docs/gradients.md`).
macro_rules! compare_by_value {
    () => {
        #[inline(always)]
        fn lt(self, o: Self) -> bool {
            self.v < o.v
        }
        #[inline(always)]
        fn le(self, o: Self) -> bool {
            self.v <= o.v
        }
        #[inline(always)]
        fn gt(self, o: Self) -> bool {
            self.v > o.v
        }
        #[inline(always)]
        fn ge(self, o: Self) -> bool {
            self.v >= o.v
        }
        #[inline(always)]
        fn eq(self, o: Self) -> bool {
            self.v == o.v
        }
        #[inline(always)]
        fn ne(self, o: Self) -> bool {
            self.v != o.v
        }
        #[inline(always)]
        fn select(m: bool, a: Self, b: Self) -> Self {
            if m {
                a
            } else {
                b
            }
        }
    };
}

pub mod dual;
pub mod objective;
pub mod partials;
pub mod spec;
pub mod tape;
pub mod wrt;

pub use dual::Dual;
pub use objective::{evaluate, evaluate_all, evaluate_with, LogLikelihood, NanCells, Objective, Observation, Reduce};
pub use tape::{Tape, TapeVar};
pub use wrt::Wrt;

use threepg_core::{Inputs, RunOptions};

/// How to compute a gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Dual numbers, [`FORWARD_CHUNK`] inputs per model run.
    Forward,
    /// One taped model run and one reverse sweep.
    Reverse,
}

/// Tangents per forward-mode pass of [`gradient`].
pub const FORWARD_CHUNK: usize = 16;

/// A gradient and how it was obtained.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradient {
    /// The objective (bitwise the `f64` run's).
    pub value: f64,
    /// d objective / d `wrt[i]`; NaN in every entry where the objective is NaN.
    pub gradient: Vec<f64>,
    /// Model runs made (forward mode: one per chunk of inputs).
    pub runs: usize,
    /// Reverse mode: nodes on the tape and their memory, bytes.
    pub tape_nodes: usize,
    /// Memory of the tape (bytes).
    pub tape_bytes: usize,
}

/// The value of `objective` and its gradient with respect to `wrt`, with the default
/// [`RunOptions`]. `Err` names a `Wrt` that the inputs or the objective do not have.
///
/// This is the entry point for the command line: `gradient(&inputs, &wrt, &objective, mode)`.
pub fn gradient(
    inputs: &Inputs<f64>,
    wrt: &[Wrt],
    objective: &Objective,
    mode: Mode,
) -> Result<(f64, Vec<f64>), String> {
    let g = gradient_with(inputs, &RunOptions::default(), wrt, objective, mode)?;
    Ok((g.value, g.gradient))
}

/// [`gradient`] with run options and diagnostics.
pub fn gradient_with(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
    mode: Mode,
) -> Result<Gradient, String> {
    gradient_nan(inputs, options, wrt, objective, mode, NanCells::Skip)
}

/// [`gradient_with`] with the treatment `nan_cells` of the NaN cells of a log-likelihood.
pub fn gradient_nan(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
    mode: Mode,
    nan_cells: NanCells,
) -> Result<Gradient, String> {
    match mode {
        Mode::Forward => forward::<FORWARD_CHUNK>(inputs, options, wrt, objective, nan_cells),
        Mode::Reverse => reverse(inputs, options, wrt, objective, nan_cells),
    }
}

/// The objective in plain `f64`.
pub fn value(inputs: &Inputs<f64>, options: &RunOptions, objective: &Objective) -> f64 {
    let (_, sigmas) = objective.sigmas();
    evaluate(inputs, options, objective, &sigmas)
}

/// The current value of `wrt` in the inputs or the objective.
pub fn get(inputs: &Inputs<f64>, objective: &Objective, wrt: &Wrt) -> Result<f64, String> {
    let mut i = inputs.clone();
    let (vars, mut sigmas) = objective.sigmas();
    Ok(*wrt::slot(&mut i, &mut sigmas, &vars, wrt)?)
}

/// Sets `wrt` to `value` in the inputs or the objective (e.g. for finite differences).
pub fn set(inputs: &mut Inputs<f64>, objective: &mut Objective, wrt: &Wrt, value: f64) -> Result<(), String> {
    let (vars, mut sigmas) = objective.sigmas();
    if let Wrt::Sigma { variable } = wrt {
        if !objective.set_sigma(*variable, value) {
            return Err(format!("{wrt}: the objective has no standard deviation for `{}`", variable.name()));
        }
        return Ok(());
    }
    *wrt::slot(inputs, &mut sigmas, &vars, wrt)? = value;
    Ok(())
}

/// Forward mode with `N` tangents per run: `ceil(wrt.len() / N)` runs.
pub fn forward_gradient<const N: usize>(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
) -> Result<Gradient, String> {
    forward::<N>(inputs, options, wrt, objective, NanCells::Skip)
}

fn forward<const N: usize>(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
    nan_cells: NanCells,
) -> Result<Gradient, String> {
    let (vars, sigmas) = objective.sigmas();
    let base: Inputs<Dual<N>> = inputs.lift();
    let base_sigmas: Vec<Dual<N>> = sigmas.iter().map(|&s| Dual::constant(s)).collect();
    let mut grad = Vec::with_capacity(wrt.len());
    let mut value = None;
    let mut runs = 0;
    // validate every entry up front, also when there is nothing to differentiate
    for w in wrt {
        let mut i = base.clone();
        let mut s = base_sigmas.clone();
        wrt::slot(&mut i, &mut s, &vars, w)?;
    }
    for chunk in wrt.chunks(N) {
        let mut i = base.clone();
        let mut s = base_sigmas.clone();
        for (k, w) in chunk.iter().enumerate() {
            wrt::slot(&mut i, &mut s, &vars, w)?.d[k] += 1.0;
        }
        let y = evaluate_with(&i, options, objective, &s, nan_cells);
        runs += 1;
        value = Some(y.v);
        grad.extend_from_slice(&y.d[..chunk.len()]);
    }
    let value = match value {
        Some(v) => v,
        None => {
            runs += 1;
            evaluate_with(inputs, options, objective, &sigmas, nan_cells)
        }
    };
    Ok(Gradient { value, gradient: nan_if_nan(value, grad), runs, tape_nodes: 0, tape_bytes: 0 })
}

/// The gradient of a NaN objective is NaN in every entry, never 0: a masked output (r3PG's NA)
/// or a non-finite stand (r3PG's D4) is a constant NaN to the model's arithmetic, whose
/// derivative would otherwise read as "no sensitivity".
fn nan_if_nan(value: f64, mut grad: Vec<f64>) -> Vec<f64> {
    if value.is_nan() {
        grad.fill(f64::NAN);
    }
    grad
}

/// A Jacobian-vector product: the directional derivative of the objective along `direction`
/// (one entry per `wrt`), with the value, in one forward run.
pub fn jvp(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    direction: &[f64],
    objective: &Objective,
) -> Result<(f64, f64), String> {
    assert_eq!(wrt.len(), direction.len(), "one direction entry per wrt");
    let (vars, sigmas) = objective.sigmas();
    let mut i: Inputs<Dual<1>> = inputs.lift();
    let mut s: Vec<Dual<1>> = sigmas.iter().map(|&s| Dual::constant(s)).collect();
    for (w, &d) in wrt.iter().zip(direction) {
        wrt::slot(&mut i, &mut s, &vars, w)?.d[0] += d;
    }
    let y = evaluate(&i, options, objective, &s);
    Ok((y.v, if y.v.is_nan() { f64::NAN } else { y.d[0] }))
}

/// Reverse mode: one taped run, one sweep. Clears this thread's tape before and after.
pub fn reverse_gradient(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
) -> Result<Gradient, String> {
    reverse(inputs, options, wrt, objective, NanCells::Skip)
}

fn reverse(
    inputs: &Inputs<f64>,
    options: &RunOptions,
    wrt: &[Wrt],
    objective: &Objective,
    nan_cells: NanCells,
) -> Result<Gradient, String> {
    let (vars, sigmas) = objective.sigmas();
    Tape::start();
    let mut i: Inputs<TapeVar> = inputs.lift();
    let mut s: Vec<TapeVar> = sigmas.iter().map(|&s| TapeVar::constant(s)).collect();
    let mut leaves = Vec::with_capacity(wrt.len());
    for w in wrt {
        let slot = wrt::slot(&mut i, &mut s, &vars, w)?;
        if !slot.is_active() {
            *slot = TapeVar::input(slot.v);
        }
        leaves.push(*slot);
    }
    let y = evaluate_with(&i, options, objective, &s, nan_cells);
    let tape_nodes = Tape::len();
    let tape_bytes = Tape::bytes();
    let gradient = nan_if_nan(y.v, Tape::gradient(y, &leaves));
    Tape::start();
    Ok(Gradient { value: y.v, gradient, runs: 1, tape_nodes, tape_bytes })
}
