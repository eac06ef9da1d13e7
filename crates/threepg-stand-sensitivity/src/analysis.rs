//! Morris, Sobol and DGSM on a stand, from design to result: sample the design, evaluate it on
//! the batch engine (or take the reverse-mode gradients), analyse it, and collect what the user
//! should be told (points dropped, factors without effect). The command line and the R and
//! Python packages (through threepg-bindings) all call these and differ only in how they show
//! the result.

use crate::{flat, EvalOptions, StandProblem};
use threepg_problem::EvalError;
use threepg_sensitivity::{dgsm, morris, sobol, BootstrapOptions, Matrix};

/// How an analysis runs besides its design.
#[derive(Clone, Copy)]
pub struct AnalysisOptions<'a> {
    /// How the design is evaluated (threads, chunks, progress). Its `blocks` is set by the
    /// method (a Morris trajectory, a Saltelli block), unless `strict`.
    pub eval: EvalOptions<'a>,
    /// The bootstrap of the confidence intervals.
    pub bootstrap: BootstrapOptions,
    /// Fail when any point gives a non-finite objective, instead of dropping it (a trajectory,
    /// a Saltelli block, a DGSM point) and saying how many.
    pub strict: bool,
}

/// The result of an analysis with its design and what the user should be told.
#[derive(Debug, Clone)]
pub struct Analysis<R> {
    /// The indices, one entry per objective.
    pub result: R,
    /// The design that was evaluated (one row per point, one column per factor).
    pub design: Matrix,
    /// Warnings about the design (a Sobol `N` that is not a power of two).
    pub warnings: Vec<String>,
    /// Notes: points not run or not finite, points dropped, factors with no effect (with why).
    pub notes: Vec<String>,
}

/// Why an analysis did not give a result.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The design or the analysis cannot be made with these options.
    #[error(transparent)]
    Method(#[from] threepg_sensitivity::Error),
    /// The design could not be evaluated.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// `strict`: an objective is not finite at some points.
    #[error("{objective} is not finite at {points} of the {total} points of the design (an implausible corner of the factor box?)")]
    NotFinite {
        /// The objective's name.
        objective: String,
        /// Points where it is not finite.
        points: usize,
        /// Points of the design.
        total: usize,
    },
}

/// A result as a table: one row per objective and factor, these columns.
pub trait ResultTable {
    /// The columns after `objective` and `factor` (SALib's names).
    const COLUMNS: &'static [&'static str];
    /// The row of factor `factor` for objective `objective`.
    fn row(&self, objective: usize, factor: usize) -> Vec<f64>;
}

impl ResultTable for morris::MorrisResult {
    const COLUMNS: &'static [&'static str] = &["mu", "mu_star", "sigma", "mu_star_conf"];
    fn row(&self, o: usize, j: usize) -> Vec<f64> {
        let x = &self.objectives[o];
        vec![x.stats.mu[j], x.stats.mu_star[j], x.stats.sigma[j], x.mu_star_conf[j]]
    }
}

impl ResultTable for sobol::SobolResult {
    const COLUMNS: &'static [&'static str] = &["S1", "S1_conf", "ST", "ST_conf"];
    fn row(&self, o: usize, j: usize) -> Vec<f64> {
        let x = &self.objectives[o];
        vec![x.s1[j], x.s1_conf[j], x.st[j], x.st_conf[j]]
    }
}

impl ResultTable for dgsm::DgsmResult {
    const COLUMNS: &'static [&'static str] = &["nu", "nu_scaled", "ST_upper"];
    fn row(&self, o: usize, j: usize) -> Vec<f64> {
        let x = &self.objectives[o];
        vec![x.nu[j], x.nu_scaled[j], x.st_upper[j]]
    }
}

/// Morris elementary effects of every objective of `stand` on the design `design`.
pub fn morris(
    stand: &StandProblem,
    design: &morris::MorrisOptions,
    options: &AnalysisOptions,
) -> Result<Analysis<morris::MorrisResult>, AnalysisError> {
    let x = morris::sample(stand.problem(), design)?;
    let mut notes = Vec::new();
    let y = evaluate(stand, &x, Some(x.cols() + 1), "trajectories", options, &mut notes)?;
    let result = morris::analyze(stand.problem(), &x, &y, &options.bootstrap)?;
    for (o, (name, r)) in stand.objective_names().iter().zip(&result.objectives).enumerate() {
        if r.trajectories_dropped > 0 {
            notes.push(format!(
                "{name}: {} of {} trajectories dropped (a non-finite value at one of their points)",
                r.trajectories_dropped, design.trajectories
            ));
        }
        let zero = |j: usize| (0..r.effects.rows()).all(|t| r.effects.get(t, j) == 0.0);
        notes.extend(flat_note(stand, o, (0..x.cols()).filter(|&j| zero(j))));
    }
    Ok(Analysis { result, design: x, warnings: Vec::new(), notes })
}

/// Sobol first- and total-order indices (and second-order ones when `design` asks) of every
/// objective of `stand`.
pub fn sobol(
    stand: &StandProblem,
    design: &sobol::SobolOptions,
    options: &AnalysisOptions,
) -> Result<Analysis<sobol::SobolResult>, AnalysisError> {
    let d = sobol::sample(stand.problem(), design)?;
    let warnings = d.warnings.iter().map(ToString::to_string).collect();
    let mut notes = Vec::new();
    let block = if d.second_order { 2 * d.x.cols() + 2 } else { d.x.cols() + 2 };
    let y = evaluate(stand, &d.x, Some(block), "base points' blocks", options, &mut notes)?;
    let result = sobol::analyze(stand.problem(), &d.x, &y, d.second_order, &options.bootstrap)?;
    for (o, (name, r)) in stand.objective_names().iter().zip(&result.objectives).enumerate() {
        if r.base_rows_dropped > 0 {
            notes.push(format!(
                "{name}: {} of {} base points dropped with their blocks (a non-finite value)",
                r.base_rows_dropped, design.n
            ));
        }
        notes.extend(flat_note(stand, o, (0..d.x.cols()).filter(|&j| r.st[j] == 0.0 && r.s1[j] == 0.0)));
    }
    Ok(Analysis { result, design: d.x, warnings, notes })
}

/// Derivative-based measures (DGSM) of every objective of `stand`, from the reverse-mode
/// gradients at the points of `design`.
pub fn dgsm(
    stand: &StandProblem,
    design: &dgsm::DgsmOptions,
    options: &AnalysisOptions,
) -> Result<Analysis<dgsm::DgsmResult>, AnalysisError> {
    let x = dgsm::sample(stand.problem(), design)?;
    let eval = EvalOptions { blocks: None, ..options.eval };
    let g = stand.gradients(&x, &eval)?;
    let mut notes = Vec::new();
    check_finite(stand, &g.nonfinite, x.rows(), options.strict, &mut notes)?;
    let result = dgsm::analyze(stand.problem(), &x, &g.values, &g.gradients, &options.bootstrap)?;
    for (o, (name, r)) in stand.objective_names().iter().zip(&result.objectives).enumerate() {
        if r.points_dropped > 0 {
            notes.push(format!(
                "{name}: {} of {} points dropped (a non-finite value or derivative)",
                r.points_dropped, design.n
            ));
        }
        notes.extend(flat_note(stand, o, r.flat.iter().copied()));
    }
    Ok(Analysis { result, design: x, warnings: Vec::new(), notes })
}

/// The objectives at the rows of `x`, which come in `blocks` of rows (`what`) that the
/// analysis keeps or drops whole: blocks dropped anyway are not run (`strict` runs all).
fn evaluate(
    stand: &StandProblem,
    x: &Matrix,
    blocks: Option<usize>,
    what: &str,
    options: &AnalysisOptions,
    notes: &mut Vec<String>,
) -> Result<Matrix, AnalysisError> {
    let blocks = if options.strict { None } else { blocks };
    let e = stand.evaluate(x, &EvalOptions { blocks, ..options.eval })?;
    if e.not_run > 0 {
        notes.push(format!(
            "{} of {} points not run: their {what} have an error sigma <= 0 at some point (the likelihood is not finite there), so the analysis drops them anyway",
            e.not_run,
            x.rows()
        ));
    }
    check_finite(stand, &e.nonfinite, x.rows() - e.not_run, options.strict, notes)?;
    Ok(e.values)
}

/// `strict`: fails when any objective is non-finite somewhere; otherwise notes how often.
fn check_finite(
    stand: &StandProblem,
    nonfinite: &[usize],
    points: usize,
    strict: bool,
    notes: &mut Vec<String>,
) -> Result<(), AnalysisError> {
    let names = stand.objective_names();
    if let Some((o, &n)) = nonfinite.iter().enumerate().find(|&(_, &n)| n > 0) {
        if strict {
            return Err(AnalysisError::NotFinite { objective: names[o].clone(), points: n, total: points });
        }
    }
    for (name, &n) in names.iter().zip(nonfinite) {
        if n > 0 {
            notes.push(format!("{name} is not finite at {n} of the {points} points run"));
        }
    }
    Ok(())
}

/// The note on the factors `flat` of objective `o`, with their reasons, if there is any.
fn flat_note(stand: &StandProblem, o: usize, flat: impl Iterator<Item = usize>) -> Option<String> {
    let objective = stand.objective();
    let lines: Vec<String> = flat
        .map(|j| {
            let factor = &stand.problem().factors()[j].name;
            format!("  {factor}: {}", flat::reason(&stand.wrt()[j], objective.inputs(), &objective.targets()[o]))
        })
        .collect();
    (!lines.is_empty()).then(|| {
        format!(
            "{}: {} factor{} with no effect at any point sampled:\n{}",
            stand.objective_names()[o],
            lines.len(),
            if lines.len() == 1 { "" } else { "s" },
            lines.join("\n")
        )
    })
}
