//! Scalar objectives of a run: one output value, or the Gaussian log-likelihood of
//! observations (the r3PG vignette's calibration target).

use threepg_core::{run, Inputs, Mask, MonthView, Observer, Real, RunOptions, Var};

pub use threepg_core::Observation;

/// The Gaussian log-likelihood `Σ log N(obs | model, σ_var)` over the observed cells, as the
/// r3PG vignette computes it with `sum(dnorm(obs, sim, sd, log = TRUE), na.rm = TRUE)`:
/// each term is `−(ln √(2π) + ½ ((obs − model)/σ)² + ln σ)` (R's `dnorm`). Cells are matched by
/// calendar month (the output row of that month: the state at its end; the first row is the
/// initial state). Skipped, as `na.rm` does: observations of variables without a σ, of months
/// outside the run, and cells the model masks (species not planted yet or without trees) or
/// computes as NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLikelihood {
    /// The observations.
    pub observations: Vec<Observation>,
    /// One standard deviation per observed variable.
    pub sigmas: Vec<(Var, f64)>,
}

/// What a gradient is the gradient of.
#[derive(Debug, Clone, PartialEq)]
pub enum Objective {
    /// The output `variable` of `species` in output row `month` (0 = initial state). A masked
    /// cell (r3PG's NA) gives NaN.
    Output {
        /// Species index (0-based).
        species: usize,
        /// Output variable.
        variable: Var,
        /// Output row (0 = initial state).
        month: usize,
    },
    /// The Gaussian log-likelihood of observations.
    LogLikelihood(LogLikelihood),
    /// The sum or mean (`reduce`) of the output `variable` of `species` over the output rows
    /// `months` (a row listed twice counts twice). A masked cell among them gives NaN.
    Outputs {
        /// Species index (0-based).
        species: usize,
        /// Output variable.
        variable: Var,
        /// Output rows (0 = initial state).
        months: Vec<usize>,
        /// Sum or mean.
        reduce: Reduce,
    },
}

/// How [`Objective::Outputs`] combines its months.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduce {
    /// The sum over the months.
    Sum,
    /// The sum divided by the number of months.
    Mean,
}

impl Objective {
    /// The standard deviations (variables and values) the objective carries.
    pub fn sigmas(&self) -> (Vec<Var>, Vec<f64>) {
        match self {
            Objective::Output { .. } | Objective::Outputs { .. } => (vec![], vec![]),
            Objective::LogLikelihood(l) => l.sigmas.iter().copied().unzip(),
        }
    }

    /// Replaces the standard deviation of `variable` (for finite differences).
    pub fn set_sigma(&mut self, variable: Var, value: f64) -> bool {
        if let Objective::LogLikelihood(l) = self {
            if let Some(s) = l.sigmas.iter_mut().find(|s| s.0 == variable) {
                s.1 = value;
                return true;
            }
        }
        false
    }
}

/// `ln √(2π)`, R's `M_LN_SQRT_2PI`.
const LN_SQRT_2PI: f64 = 0.918938533204672741780329736406;

/// Per output row: (species, variable, observed value, index of σ).
type Targets = Vec<Vec<(usize, Var, f64, usize)>>;

/// What a log-likelihood does with an observed cell that the model computes as NaN (where it
/// does not mask it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NanCells {
    /// Leaves it out, as the r3PG vignette's `sum(..., na.rm = TRUE)` does (the default).
    #[default]
    Skip,
    /// Makes the log-likelihood NaN: a stand that became non-finite (r3PG's D4) is then a
    /// failed evaluation for a calibration, not a likelihood with fewer (negative) terms.
    Propagate,
}

struct Accumulate<'a, R> {
    targets: Targets,
    nan_cells: NanCells,
    sigmas: &'a [R],
    ln_sigmas: Vec<R>,
    output: Option<(usize, Var, usize)>,
    /// For [`Objective::Outputs`]: the species, the variable and how often each output row
    /// counts.
    outputs: Option<(usize, Var, Vec<usize>)>,
    sum: R,
}

impl<R: Real> Observer<R> for Accumulate<'_, R> {
    /// The objective's variables only, so that the run skips the output-only quantities it
    /// does not use (for a log-likelihood of sizes and stocks: volume and efficiencies).
    fn reads(&self, var: Var) -> bool {
        if let Some((_, v, _)) = self.output {
            return v == var;
        }
        if let Some((_, v, _)) = &self.outputs {
            return *v == var;
        }
        self.targets.iter().flatten().any(|&(_, v, _, _)| v == var)
    }

    fn month(&mut self, view: &MonthView<'_, R>) {
        if let Some((s, v, m)) = self.output {
            if view.index == m {
                self.sum = R::select(view.masked(s), R::cst(f64::NAN), view.value(s, v));
            }
            return;
        }
        if let Some((s, v, counts)) = &self.outputs {
            let times = counts.get(view.index).copied().unwrap_or(0);
            if times > 0 {
                let x = R::select(view.masked(*s), R::cst(f64::NAN), view.value(*s, *v));
                for _ in 0..times {
                    self.sum += x;
                }
            }
            return;
        }
        let Some(cells) = self.targets.get(view.index) else { return };
        for &(s, v, obs, k) in cells {
            // per lane: a cell counts where the model does not mask it and, unless NaN cells
            // propagate, is not NaN (`m == m` is false exactly for NaN); other lanes keep their sum
            let m = view.value(s, v);
            let counted = match self.nan_cells {
                NanCells::Skip => !view.masked(s) & m.eq(m),
                NanCells::Propagate => !view.masked(s),
            };
            if !counted.any() {
                continue;
            }
            let z = (R::cst(obs) - m) / self.sigmas[k];
            let term = -(R::cst(LN_SQRT_2PI) + R::cst(0.5) * z * z + self.ln_sigmas[k]);
            self.sum = R::select(counted, self.sum + term, self.sum);
        }
    }
}

/// The objective on one run in the number type `R`, with the standard deviations `sigmas`
/// (in the order of [`Objective::sigmas`]); NaN cells of a log-likelihood are skipped.
pub fn evaluate<R: Real>(inputs: &Inputs<R>, options: &RunOptions, objective: &Objective, sigmas: &[R]) -> R {
    evaluate_with(inputs, options, objective, sigmas, NanCells::Skip)
}

/// [`evaluate`] with the treatment `nan_cells` of the NaN cells of a log-likelihood.
pub fn evaluate_with<R: Real>(
    inputs: &Inputs<R>,
    options: &RunOptions,
    objective: &Objective,
    sigmas: &[R],
    nan_cells: NanCells,
) -> R {
    let mut acc = accumulator(inputs, objective, sigmas, nan_cells);
    run(inputs, options, &mut acc);
    finish(acc, objective)
}

/// Several objectives from one run: `objectives[k]` with its standard deviations `sigmas[k]`
/// (as [`evaluate_with`] takes them), each computed exactly as [`evaluate_with`] computes it
/// alone.
pub fn evaluate_all<R: Real>(
    inputs: &Inputs<R>,
    options: &RunOptions,
    objectives: &[Objective],
    sigmas: &[Vec<R>],
    nan_cells: NanCells,
) -> Vec<R> {
    struct All<'a, R>(Vec<Accumulate<'a, R>>);
    impl<R: Real> Observer<R> for All<'_, R> {
        fn month(&mut self, view: &MonthView<'_, R>) {
            for a in &mut self.0 {
                a.month(view);
            }
        }
        fn reads(&self, var: Var) -> bool {
            self.0.iter().any(|a| a.reads(var))
        }
    }
    let mut all = All(objectives.iter().zip(sigmas).map(|(o, s)| accumulator(inputs, o, s, nan_cells)).collect());
    run(inputs, options, &mut all);
    all.0.into_iter().zip(objectives).map(|(a, o)| finish(a, o)).collect()
}

/// The value of an accumulated objective after the run.
fn finish<R: Real>(acc: Accumulate<'_, R>, objective: &Objective) -> R {
    match objective {
        Objective::Outputs { months, reduce: Reduce::Mean, .. } => acc.sum / R::cst(months.len() as f64),
        _ => acc.sum,
    }
}

/// The observer that accumulates `objective` during a run of `inputs`.
fn accumulator<'a, R: Real>(
    inputs: &Inputs<R>,
    objective: &Objective,
    sigmas: &'a [R],
    nan_cells: NanCells,
) -> Accumulate<'a, R> {
    let n_m = inputs.n_months();
    let mut acc = Accumulate {
        targets: vec![],
        nan_cells,
        sigmas,
        ln_sigmas: sigmas.iter().map(|s| s.ln()).collect(),
        output: None,
        outputs: None,
        sum: R::cst(0.0),
    };
    match objective {
        Objective::Output { species, variable, month } => {
            acc.output = Some((*species, *variable, *month));
            acc.sum = R::cst(f64::NAN);
        }
        Objective::Outputs { species, variable, months, .. } => {
            let mut counts = vec![0; n_m];
            for &m in months.iter().filter(|&&m| m < n_m) {
                counts[m] += 1;
            }
            acc.outputs = Some((*species, *variable, counts));
        }
        Objective::LogLikelihood(l) => {
            let from = inputs.site.from.index();
            acc.targets = vec![Vec::new(); n_m];
            for o in &l.observations {
                let row = o.date.index() - from;
                let Some(k) = l.sigmas.iter().position(|s| s.0 == o.variable) else { continue };
                if row < 0 || row as usize >= n_m || o.species >= inputs.species.len() {
                    continue;
                }
                acc.targets[row as usize].push((o.species, o.variable, o.value, k));
            }
        }
    }
    acc
}
