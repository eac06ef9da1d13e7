//! A stand, its factors and its objectives as a sensitivity problem, evaluated on designs.

use rayon::prelude::*;
use threepg_batch::Kernel;
use threepg_core::{Inputs, RunOptions};
use threepg_diff::{LogLikelihood, Objective as Target, Wrt};
use threepg_problem::{Bulk, EvalError, ParameterSpace, SpaceError, StandObjective};
use threepg_sensitivity::{Factor, Matrix, Problem};

/// Why a stand, its factors and objectives do not make a sensitivity problem.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A factor or fixed value that the stand does not have (file, row, closest name).
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// Factors the methods cannot take (none at all).
    #[error(transparent)]
    Factors(#[from] threepg_sensitivity::Error),
}

/// An objective with the name its output column carries (`loglik`, `loglik:dbh`,
/// `biom_stem@2013-12`, `mean:npp@1990-01..1999-12`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    /// The column name.
    pub name: String,
    /// What is computed.
    pub target: Target,
}

/// The log-likelihood `ll` in total (`loglik`) and, when it has several observed variables, the
/// term of each (`loglik:VARIABLE`: the same sum over that variable's observations only, with
/// the same standard deviations, so that the terms add up to the total).
pub fn likelihood_terms(ll: &LogLikelihood) -> Vec<Named> {
    let mut out = vec![Named { name: "loglik".into(), target: Target::LogLikelihood(ll.clone()) }];
    let observed: Vec<_> =
        ll.sigmas.iter().map(|s| s.0).filter(|v| ll.observations.iter().any(|o| o.variable == *v)).collect();
    if observed.len() > 1 {
        for v in observed {
            let observations = ll.observations.iter().filter(|o| o.variable == v).copied().collect();
            let term = LogLikelihood { observations, sigmas: ll.sigmas.clone() };
            out.push(Named { name: format!("loglik:{}", v.name()), target: Target::LogLikelihood(term) });
        }
    }
    out
}

/// How a design is evaluated.
#[derive(Clone, Copy, Default)]
pub struct EvalOptions<'a> {
    /// Threads of the bulk evaluation (0: all cores).
    pub bulk: Bulk,
    /// Points per bulk call (0: 4096); progress is reported after each.
    pub chunk: usize,
    /// Called with `(points done, points)` after each chunk.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// The design's rows come in blocks of this many (a Morris trajectory): a block that has,
    /// for every objective, a row where it is known to be non-finite without a run (an error
    /// sigma ≤ 0: [`StandObjective::known_nonfinite`]) is dropped by the analysis whatever
    /// its other rows give, so none of its rows is run (all NaN, counted in
    /// [`Evaluation::not_run`]). `None` or 0: every row is run.
    pub blocks: Option<usize>,
}

/// The objectives' values at the rows of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// One row per design row, one column per objective; NaN where the model's value is not
    /// finite.
    pub values: Matrix,
    /// Per objective, the number of rows where it is not finite (rows that were not run
    /// excluded).
    pub nonfinite: Vec<usize>,
    /// Rows not run: their block is dropped anyway ([`EvalOptions::blocks`]).
    pub not_run: usize,
}

/// The objectives' values and gradients at the rows of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    /// Values, as [`Evaluation::values`].
    pub values: Matrix,
    /// Per objective: one row per design row, one column per factor (NaN rows where the value
    /// is not finite).
    pub gradients: Vec<Matrix>,
    /// Per objective, the number of rows where the value is not finite.
    pub nonfinite: Vec<usize>,
}

/// A stand with factors and objectives: what the samplers and analysers of
/// [`threepg_sensitivity`] need ([`StandProblem::problem`]) and how to evaluate their designs.
pub struct StandProblem {
    names: Vec<String>,
    objective: StandObjective,
    problem: Problem,
}

impl StandProblem {
    /// The objectives `objectives` of `inputs` on the factors of `space` (fixed rows applied),
    /// run with `options`; bulk evaluations use `kernel` (`Libm`: every value bit for bit as one
    /// `f64` run; `Vector`: the vector kernels, within 1e-12).
    pub fn new(
        inputs: &Inputs<f64>,
        objectives: &[Named],
        space: &ParameterSpace,
        options: RunOptions,
        kernel: Kernel,
    ) -> Result<Self, Error> {
        let targets: Vec<Target> = objectives.iter().map(|o| o.target.clone()).collect();
        let objective = StandObjective::new_many(inputs, &targets, space)?.with_options(options).with_kernel(kernel);
        let factors = space.factors().iter().map(|f| Factor::new(f.name.clone(), f.lower, f.upper)).collect();
        let problem = Problem::new(factors)?;
        Ok(StandProblem { names: objectives.iter().map(|o| o.name.clone()).collect(), objective, problem })
    }

    /// The factors as the sensitivity methods see them.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The objectives' names, in column order.
    pub fn objective_names(&self) -> &[String] {
        &self.names
    }

    /// The model input each factor sets.
    pub fn wrt(&self) -> &[Wrt] {
        self.objective.wrt()
    }

    /// The problem layer's objective (all targets).
    pub fn objective(&self) -> &StandObjective {
        &self.objective
    }

    /// The values of every objective at every row of `design`, from one run per row. A
    /// non-finite value is NaN in the matrix and counted; any other failure is an error.
    pub fn evaluate(&self, design: &Matrix, options: &EvalOptions) -> Result<Evaluation, EvalError> {
        let k = self.names.len();
        let rows = design.rows();
        let dropped = self.dropped_blocks(design, options.blocks.unwrap_or(0));
        let points: Vec<Vec<f64>> =
            design.iter_rows().zip(&dropped).filter(|(_, &d)| !d).map(|(x, _)| x.to_vec()).collect();
        let chunk = if options.chunk == 0 { 4096 } else { options.chunk };
        let mut run = Vec::with_capacity(points.len() * k);
        let mut nonfinite = vec![0; k];
        let not_run = rows - points.len();
        for (c, block) in points.chunks(chunk).enumerate() {
            for row in self.objective.values_all(block, &options.bulk) {
                for (o, v) in row.into_iter().enumerate() {
                    run.push(value_or_nan(v, &mut nonfinite[o])?);
                }
            }
            if let Some(p) = options.progress {
                p(not_run + (c * chunk + block.len()).min(points.len()), rows);
            }
        }
        let mut run = run.chunks(k.max(1));
        let mut data = Vec::with_capacity(rows * k);
        for &d in &dropped {
            match d {
                true => data.extend(std::iter::repeat(f64::NAN).take(k)),
                false => data.extend_from_slice(run.next().unwrap_or(&[])),
            }
        }
        Ok(Evaluation { values: matrix(rows, k, data), nonfinite, not_run })
    }

    /// Per row of `design`, whether its block of `size` rows is dropped without a run
    /// ([`EvalOptions::blocks`]).
    fn dropped_blocks(&self, design: &Matrix, size: usize) -> Vec<bool> {
        let rows = design.rows();
        if size == 0 {
            return vec![false; rows];
        }
        let known: Vec<Vec<bool>> = design.iter_rows().map(|x| self.objective.known_nonfinite(x)).collect();
        known
            .chunks(size)
            .flat_map(|block| {
                let drop = (0..self.names.len()).all(|o| block.iter().any(|r| r[o]));
                std::iter::repeat(drop).take(block.len())
            })
            .collect()
    }

    /// The value and reverse-mode gradient of every objective at every row of `design` (one
    /// taped run and one sweep per row and objective, rows in parallel).
    pub fn gradients(&self, design: &Matrix, options: &EvalOptions) -> Result<Gradients, EvalError> {
        let (n, k, d) = (design.rows(), self.names.len(), self.problem.dim());
        let done = std::sync::atomic::AtomicUsize::new(0);
        /// Per objective, the value and the gradient at one row.
        type Row = Result<Vec<(f64, Vec<f64>)>, EvalError>;
        let rows: Vec<Row> = options.bulk.install(|| {
            design
                .iter_rows()
                .collect::<Vec<_>>()
                .par_iter()
                .map(|x| {
                    let row = (0..k)
                        .map(|o| {
                            let mut grad = vec![0.0; d];
                            match self.objective.value_and_gradient_of(o, x, &mut grad) {
                                Ok(v) => Ok((v, grad)),
                                Err(e) if e.is_recoverable() => Ok((f64::NAN, grad)),
                                Err(e) => Err(e),
                            }
                        })
                        .collect();
                    let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    if let Some(p) = options.progress {
                        p(finished, n);
                    }
                    row
                })
                .collect()
        });
        let mut values = Vec::with_capacity(n * k);
        let mut grads = vec![Vec::with_capacity(n * d); k];
        let mut nonfinite = vec![0; k];
        for row in rows {
            for (o, (v, g)) in row?.into_iter().enumerate() {
                if v.is_nan() {
                    nonfinite[o] += 1;
                    let g = &mut grads[o];
                    g.resize(g.len() + d, f64::NAN);
                } else {
                    grads[o].extend(g);
                }
                values.push(v);
            }
        }
        Ok(Gradients {
            values: matrix(n, k, values),
            gradients: grads.into_iter().map(|g| matrix(n, d, g)).collect(),
            nonfinite,
        })
    }
}

/// A matrix of `rows` × `cols` values filled row by row above (always that many).
fn matrix(rows: usize, cols: usize, data: Vec<f64>) -> Matrix {
    Matrix::new(rows, cols, data).expect("one value per row and column")
}

/// The value of `v`, or NaN counted in `count` for a non-finite one; other failures pass.
fn value_or_nan(v: Result<f64, EvalError>, count: &mut usize) -> Result<f64, EvalError> {
    match v {
        Ok(v) => Ok(v),
        Err(e) if e.is_recoverable() => {
            *count += 1;
            Ok(f64::NAN)
        }
        Err(e) => Err(e),
    }
}
