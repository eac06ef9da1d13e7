//! What both packages' calibration functions do between reading their arguments and returning
//! results (R's `calibrate_3PG`, Python's `threepg.calibrate`): the stands' observations
//! checked and kept, the problem made, the samplers run with their notes and warnings, and the
//! errors worded with the arguments the packages share (`priors`, `stands`, `sigma`, `start`,
//! `burnin`).

use threepg_batch::Kernel;
use threepg_calibration::{nuts, Draws};
use threepg_core::{Inputs, RunOptions};
use threepg_io::Table;
use threepg_problem::ParameterSpace;
use threepg_stand_calibration::{sample, CalibrationProblem, Error as E, SigmaSharing, Stand};

/// A calibration error with the argument it concerns.
pub fn message(e: E) -> String {
    match e {
        E::NothingToCalibrate | E::Priors(_) => format!("priors: {e}"),
        E::SameLabel(_) => {
            format!("stands: {e} (the first stand is labelled by `label`, the others by their names in `stands`)")
        }
        E::Sigma(m) => format!("sigma: {m}"),
        E::DefaultStart { .. } => format!("start = \"defaults\": {e}"),
        E::Burnin { .. } => format!("burnin: {e}"),
        e => e.to_string(),
    }
}

/// One stand as a package hands it over: its label, prepared inputs and observation table.
pub struct GivenStand {
    /// The label (messages and per-stand sigmas).
    pub label: String,
    /// The prepared inputs.
    pub inputs: Inputs<f64>,
    /// The observations (`date`, optionally `species`, one column per variable).
    pub observations: Table,
}

/// The choices of a calibration problem.
pub struct Setup<'a> {
    /// The priors (factors with ranges) and fixed values.
    pub space: ParameterSpace,
    /// The factors to calibrate, by name (empty: all of `space`).
    pub calibrate: &'a [String],
    /// Leave observations outside the simulated months out (else an error).
    pub ignore_outside: bool,
    /// How the package names that option, for the error's hint (`ignore_outside = TRUE`).
    pub ignore_outside_option: &'a str,
    /// Error standard deviations by variable, where not calibrated.
    pub sigmas: &'a [(String, f64)],
    /// `shared` or `per_stand`.
    pub sharing: &'a str,
    /// Options of every run.
    pub run_options: RunOptions,
    /// The elementary-function kernel of the bulk evaluations.
    pub kernel: Kernel,
}

/// The problem of `stands` under `setup`, with notes (observations left out, variables
/// without a sigma). Errors name the stand (where there are several) and the argument.
pub fn problem(stands: Vec<GivenStand>, setup: Setup) -> Result<(CalibrationProblem, Vec<String>), String> {
    let space = if setup.calibrate.is_empty() {
        setup.space
    } else {
        setup.space.select(setup.calibrate).map_err(|e| format!("calibrate: {e}"))?
    };
    let several = stands.len() > 1;
    let mut notes = Vec::new();
    let mut given = Vec::with_capacity(stands.len());
    for s in stands {
        let at = |m: String| if several { format!("stand {}: {m}", s.label) } else { m };
        let names: Vec<String> = s.inputs.species.iter().map(|x| x.name.clone()).collect();
        let points = threepg_io::observations(&s.observations, &names).map_err(|e| at(e.to_string()))?;
        let kept = threepg_stand_calibration::simulated(points, &s.inputs, setup.ignore_outside).map_err(|e| {
            let hint = if matches!(e, E::Outside { .. }) {
                format!(" ({} leaves such observations out)", setup.ignore_outside_option)
            } else {
                String::new()
            };
            at(format!("observations: {e}{hint}"))
        })?;
        if kept.left_out > 0 {
            notes.push(at(format!(
                "observations: {} observations outside {} to {} left out",
                kept.left_out, kept.first, kept.last
            )));
        }
        given.push(Stand { label: s.label, inputs: s.inputs, observations: kept.observations });
    }
    let sharing = match setup.sharing {
        "shared" => SigmaSharing::Shared,
        "per_stand" => SigmaSharing::PerStand,
        s => return Err(format!("sigmas: `{s}` is not shared or per_stand")),
    };
    let problem = CalibrationProblem::new(given, space, setup.sigmas, sharing, setup.run_options, setup.kernel)
        .map_err(message)?;
    let unused = problem.unused();
    if !unused.is_empty() {
        notes.push(format!("observed variables without a sigma are left out of the likelihood: {}", unused.join(", ")));
    }
    Ok((problem, notes))
}

/// How to sample a posterior.
pub struct Sampling {
    /// `nuts` or `dezs`.
    pub method: String,
    /// Chains (`None`: 4 for NUTS, 3 for DEzs).
    pub chains: Option<usize>,
    /// NUTS: tuning and kept draws per chain.
    pub tune: u64,
    /// NUTS: draws per chain kept.
    pub draws: u64,
    /// NUTS: the mass matrix, `diag` or `low-rank`.
    pub mass_matrix: String,
    /// Where the chains start: `prior` or `laplace` (draws of the Laplace approximation at the
    /// posterior's mode).
    pub init: String,
    /// DEzs: generations in all (`None`: 10,000).
    pub iterations: Option<u64>,
    /// DEzs: generations not kept (`None`: the first half, or a resumed checkpoint's).
    pub burnin: Option<u64>,
    /// DEzs: keep every `thin`-th generation after the burn-in.
    pub thin: u64,
    /// The seed.
    pub seed: u64,
    /// DEzs: a checkpoint file and the generations between writes.
    pub checkpoint: Option<(std::path::PathBuf, u64)>,
}

/// A posterior and what the sampler reported.
pub struct Posterior {
    /// The draws (model coordinates, per chain, with `lp` and the sampler's statistics).
    pub draws: Draws,
    /// Evaluations of the log density.
    pub evaluations: u64,
    /// NUTS: divergent transitions per chain after tuning.
    pub divergences: Option<Vec<usize>>,
    /// DEzs: the acceptance rate.
    pub acceptance_rate: Option<f64>,
}

/// Samples the posterior of `problem`; `Ok(None)` when a DEzs run is still within its
/// burn-in (its checkpoint written). Warnings (divergences) and notes (a resumed checkpoint)
/// are appended.
pub fn posterior(
    problem: &CalibrationProblem,
    s: &Sampling,
    warnings: &mut Vec<String>,
    notes: &mut Vec<String>,
) -> Result<Option<Posterior>, String> {
    let init = match s.init.as_str() {
        "prior" => sample::Init::Prior,
        "laplace" => sample::Init::Laplace,
        i => return Err(format!("init: `{i}` is not prior or laplace")),
    };
    match s.method.as_str() {
        "nuts" => {
            let mass_matrix = match s.mass_matrix.as_str() {
                "diag" => nuts::MassMatrix::Diag,
                "low-rank" => nuts::MassMatrix::LowRank,
                m => return Err(format!("mass_matrix: `{m}` is not diag or low-rank")),
            };
            let opts = nuts::NutsOptions {
                chains: s.chains.unwrap_or(4),
                tune: s.tune,
                draws: s.draws,
                mass_matrix,
                seed: s.seed,
                ..nuts::NutsOptions::default()
            };
            let run = sample::nuts(problem, &opts, init, &Default::default(), &|_| {}).map_err(message)?;
            let total: usize = run.divergences.iter().sum();
            if total > 0 {
                warnings.push(format!("{total} divergent transitions after tuning (per chain {:?})", run.divergences));
            }
            Ok(Some(Posterior {
                draws: run.sampled.draws,
                evaluations: run.sampled.evaluations,
                divergences: Some(run.divergences),
                acceptance_rate: None,
            }))
        }
        "dezs" => {
            let run = sample::DezsRun {
                chains: s.chains.unwrap_or(3),
                iterations: s.iterations.unwrap_or(10_000),
                burnin: s.burnin,
                thin: s.thin,
                init,
                seed: s.seed,
                checkpoint: s
                    .checkpoint
                    .as_ref()
                    .map(|(path, every)| sample::Checkpoint { path: path.clone(), every: *every }),
            };
            let sampler = sample::Dezs::new(problem, &run, &Default::default()).map_err(message)?;
            if let (Some(g), Some(c)) = (sampler.resumed_at(), &run.checkpoint) {
                notes.push(format!("resuming {} at generation {g}", c.path.display()));
            }
            match sampler.run(|_| {}).map_err(message)? {
                Some((sampled, rate)) => Ok(Some(Posterior {
                    draws: sampled.draws,
                    evaluations: sampled.evaluations,
                    divergences: None,
                    acceptance_rate: Some(rate),
                })),
                None => {
                    notes.push(
                        "no draws yet (every generation so far is in the burn-in): the checkpoint is written; resume \
                         with more iterations"
                            .into(),
                    );
                    Ok(None)
                }
            }
        }
        m => Err(format!("method: `{m}` is not dezs or nuts")),
    }
}

/// The warning of chains that have not converged (an R-hat above 1.01), if any.
pub fn convergence_warning(summary: &threepg_calibration::summary::Summary) -> Option<String> {
    let worst = summary.rows.iter().map(|r| r.r_hat).fold(f64::NAN, f64::max);
    (worst.is_nan() || worst > 1.01).then(|| "R-hat above 1.01: the chains have not converged (run longer)".into())
}

/// How to find a point estimate, as the packages name their arguments.
pub struct Optimising {
    /// `lbfgs` or `adam`.
    pub method: String,
    /// Iterations at most per start (`None`: 2000 for L-BFGS, 10,000 for Adam).
    pub iterations: Option<usize>,
    /// Stop when the gradient's norm (unbounded coordinates) is below this.
    pub gradient_tolerance: f64,
    /// Stop when the objective changed by at most this, relative, over each of the last 20
    /// iterations (0: never; `None`: 1e-8 for L-BFGS, never for Adam).
    pub relative_tolerance: Option<f64>,
    /// Adam: the learning rate (unbounded coordinates).
    pub learning_rate: f64,
    /// `map` (the log posterior) or `mle` (the log-likelihood).
    pub estimate: String,
    /// The first start: `centre` of the prior box or the `defaults`.
    pub start: String,
    /// Starts in all (at least 1): the first, and the others drawn from the prior.
    pub starts: usize,
    /// The seed of the drawn starts.
    pub seed: u64,
}

/// One start's optimisation: its final objective, log-likelihood, iterations, evaluations,
/// why it stopped and the point reached (natural coordinates; NaN where the start failed,
/// `stop` then its error).
pub struct StartResult {
    /// The maximised objective at the point reached.
    pub objective: f64,
    /// The log-likelihood there.
    pub loglik: f64,
    /// Iterations.
    pub iterations: usize,
    /// Evaluations of value and gradient.
    pub evaluations: usize,
    /// Why it stopped (or the error).
    pub stop: String,
    /// The point reached.
    pub x: Vec<f64>,
}

/// A point estimate and what the packages report of it.
pub struct PointEstimate {
    /// `lbfgs` or `adam`.
    pub method: &'static str,
    /// The estimate with every start's optimisation.
    pub estimated: threepg_stand_calibration::Estimated,
    /// Every start's result.
    pub starts: Vec<StartResult>,
    /// The root mean square error of each observed variable at the first start and at the
    /// estimate: `(variable, at the start, at the estimate, observations)`.
    pub rmse: Vec<(String, f64, f64, usize)>,
}

/// The point estimate of `problem` under `o` (threepg-stand-calibration's `estimate`, as
/// `threepg calibrate --method lbfgs|adam` finds it).
pub fn point_estimate(problem: &CalibrationProblem, o: &Optimising) -> Result<PointEstimate, String> {
    use threepg_calibration::{adam, lbfgs, optimise};
    use threepg_stand_calibration::{EstimateOptions, FirstStart, Kind};
    let stopping = |default: optimise::Stopping| optimise::Stopping {
        max_iterations: o.iterations.unwrap_or(default.max_iterations),
        max_evaluations: 0,
        gradient_norm: o.gradient_tolerance,
        relative_change: o.relative_tolerance.unwrap_or(default.relative_change),
        window: default.window,
    };
    let (method, name) = match o.method.as_str() {
        "adam" => (
            optimise::Method::Adam(adam::AdamOptions {
                learning_rate: o.learning_rate,
                stopping: stopping(adam::AdamOptions::default().stopping),
                ..Default::default()
            }),
            "adam",
        ),
        "lbfgs" => {
            let defaults = lbfgs::LbfgsOptions::default();
            (
                optimise::Method::Lbfgs(lbfgs::LbfgsOptions { stopping: stopping(defaults.stopping), ..defaults }),
                "lbfgs",
            )
        }
        m => return Err(format!("method: `{m}` is not lbfgs or adam")),
    };
    let kind = match o.estimate.as_str() {
        "map" => Kind::Map,
        "mle" => Kind::Mle,
        k => return Err(format!("estimate: `{k}` is not map or mle")),
    };
    let first = match o.start.as_str() {
        "centre" => FirstStart::Centre,
        "defaults" => FirstStart::Defaults,
        k => return Err(format!("start: `{k}` is not centre or defaults")),
    };
    if o.starts == 0 {
        return Err("starts: at least 1 is needed".into());
    }
    let opts = EstimateOptions { kind, method, first, starts: o.starts, seed: o.seed, bulk: Default::default() };
    let estimated = threepg_stand_calibration::estimate(problem, &opts).map_err(message)?;
    let dim = problem.space().dim();
    let starts = estimated
        .per_start(problem)
        .map(|r| match r {
            Ok((o, x, loglik)) => StartResult {
                objective: o.value,
                loglik,
                iterations: o.iterations,
                evaluations: o.evaluations,
                stop: o.stop.to_string(),
                x,
            },
            Err(stop) => StartResult {
                objective: f64::NAN,
                loglik: f64::NAN,
                iterations: 0,
                evaluations: 0,
                stop,
                x: vec![f64::NAN; dim],
            },
        })
        .collect();
    let rmse = rmse(problem, &estimated.starts[0], &estimated.x)?;
    Ok(PointEstimate { method: name, estimated, starts, rmse })
}

/// The root mean square error of each observed variable at `start` and at `x` (natural
/// coordinates): `(variable, at start, at x, observations)`.
pub fn rmse(problem: &CalibrationProblem, start: &[f64], x: &[f64]) -> Result<Vec<(String, f64, f64, usize)>, String> {
    let at_start = problem.rmse(start).map_err(message)?;
    let at_x = problem.rmse(x).map_err(message)?;
    Ok(at_start.into_iter().zip(at_x).map(|((v, a, n), (_, b, _))| (v, a, b, n)).collect())
}
