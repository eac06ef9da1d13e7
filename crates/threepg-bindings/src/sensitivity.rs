//! What both packages' sensitivity functions do between reading their arguments and returning
//! the table (R's `sensitivity_3PG`, Python's `threepg.sensitivity`): the likelihood of the
//! observations, the objectives, the stand's problem, the design of the method and its
//! analysis through threepg-stand-sensitivity, exactly as `threepg sensitivity` runs them; the
//! result as the rows `objective, factor` and SALib's columns of the method. Errors are worded
//! with the arguments the packages share (`objective`, `sigma`, `method`, `strict`, ...).

use threepg_batch::Kernel;
use threepg_core::{Inputs, RunOptions};
use threepg_io::Table;
use threepg_problem::ParameterSpace;
use threepg_sensitivity::{dgsm, morris, sobol, BootstrapOptions};
use threepg_stand_sensitivity::{AnalysisError, AnalysisOptions, EvalOptions, ResultTable, StandProblem};

/// The method and its design, as the packages name their arguments.
pub struct Design {
    /// `morris`, `sobol` or `dgsm`.
    pub method: String,
    /// Morris: trajectories kept.
    pub trajectories: usize,
    /// Morris: grid levels p.
    pub levels: usize,
    /// Morris: the jump in grid steps (`None`: p / 2).
    pub jump: Option<usize>,
    /// Morris: the pool out of which the most dispersed trajectories are kept (`None`: none).
    pub pool: Option<usize>,
    /// Sobol: base points N (`None`: 1024); DGSM: points (`None`: 1000).
    pub n: Option<usize>,
    /// Sobol: also the rows of the second-order indices.
    pub second_order: bool,
    /// DGSM: `sobol` (a scrambled Sobol sequence) or `uniform` (independent points).
    pub sampling: String,
    /// The seed of the design and of the bootstrap.
    pub seed: u64,
}

/// An analysis as a package asks for it.
pub struct Request<'a> {
    /// The objectives, as `threepg sensitivity --objective` takes them (`loglik`,
    /// `biom_stem@last`, `mean:NAME@A..B`, ...).
    pub objectives: &'a [String],
    /// The observations of the log-likelihood (`date`, optionally `species`, one column per
    /// variable), if any.
    pub observations: Option<&'a Table>,
    /// Standard deviations of observed variables, besides the `err_` rows of the factors.
    pub sigmas: &'a [(String, f64)],
    /// The method and its design.
    pub design: Design,
    /// Resamples of the bootstrap of the confidence intervals.
    pub resamples: usize,
    /// Confidence level of the intervals, in (0, 1).
    pub conf_level: f64,
    /// An error when an objective is not finite at some point, instead of dropping the point.
    pub strict: bool,
    /// Options of every run.
    pub run_options: RunOptions,
    /// The elementary-function kernel of the runs.
    pub kernel: Kernel,
}

/// The result: one row per objective and factor (objective-major), with the method's columns.
pub struct Outcome {
    /// The objective of each row.
    pub objective: Vec<String>,
    /// The factor of each row.
    pub factor: Vec<String>,
    /// The method's columns (SALib's names: `mu, mu_star, sigma, mu_star_conf`; `S1, S1_conf,
    /// ST, ST_conf`; `nu, nu_scaled, ST_upper`), one value per row each.
    pub columns: Vec<(String, Vec<f64>)>,
    /// Warnings (a Sobol N that is not a power of two).
    pub warnings: Vec<String>,
    /// Notes (points dropped, factors without effect with why, observed variables without a
    /// sigma).
    pub notes: Vec<String>,
}

/// The analysis `request` of the stand `inputs` over the factors of `space`.
pub fn analyse(inputs: &Inputs<f64>, space: &ParameterSpace, request: &Request) -> Result<Outcome, String> {
    let mut notes = Vec::new();
    let likelihood = match request.observations {
        Some(t) => {
            let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
            let points = threepg_io::observations(t, &names).map_err(|e| e.to_string())?;
            let (ll, unused) = threepg_problem::likelihood::likelihood(points, request.sigmas, space)
                .map_err(|e| format!("sigma: {e}"))?;
            if !unused.is_empty() {
                notes.push(format!(
                    "observed variables without a sigma are left out of the likelihood: {}",
                    unused.join(", ")
                ));
            }
            Some(ll)
        }
        None if !request.sigmas.is_empty() => return Err("sigma: standard deviations need observations".into()),
        None => None,
    };
    let named = threepg_stand_sensitivity::parse_objectives(request.objectives, inputs, likelihood.as_ref())
        .map_err(|e| format!("objective {e}"))?;
    let stand =
        StandProblem::new(inputs, &named, space, request.run_options, request.kernel).map_err(|e| e.to_string())?;
    if !(request.conf_level > 0.0 && request.conf_level < 1.0) {
        return Err(format!("conf_level: {} is not between 0 and 1", request.conf_level));
    }
    let d = &request.design;
    let analysis = AnalysisOptions {
        eval: EvalOptions::default(),
        bootstrap: BootstrapOptions { num_resamples: request.resamples, conf_level: request.conf_level, seed: d.seed },
        strict: request.strict,
    };
    let failed = |e: AnalysisError| match e {
        AnalysisError::NotFinite { .. } => format!("strict: {e}"),
        e => e.to_string(),
    };
    let mut outcome = match d.method.as_str() {
        "morris" => {
            let design = morris::MorrisOptions {
                levels: d.levels,
                jump: d.jump,
                trajectories: d.trajectories,
                pool: d.pool,
                seed: d.seed,
            };
            let a = threepg_stand_sensitivity::morris(&stand, &design, &analysis).map_err(failed)?;
            rows(&stand, &a.result, a.warnings, a.notes)
        }
        "sobol" => {
            let design = sobol::SobolOptions {
                n: d.n.unwrap_or(1024),
                second_order: d.second_order,
                scramble: true,
                seed: d.seed,
            };
            let a = threepg_stand_sensitivity::sobol(&stand, &design, &analysis).map_err(failed)?;
            rows(&stand, &a.result, a.warnings, a.notes)
        }
        "dgsm" => {
            let sampling = match d.sampling.as_str() {
                "sobol" => dgsm::DgsmSampling::Sobol,
                "uniform" => dgsm::DgsmSampling::Uniform,
                s => return Err(format!("sampling: `{s}` is not sobol or uniform")),
            };
            let design = dgsm::DgsmOptions { n: d.n.unwrap_or(1000), sampling, seed: d.seed };
            let a = threepg_stand_sensitivity::dgsm(&stand, &design, &analysis).map_err(failed)?;
            rows(&stand, &a.result, a.warnings, a.notes)
        }
        m => return Err(format!("method: `{m}` is not morris, sobol or dgsm")),
    };
    notes.append(&mut outcome.notes);
    outcome.notes = notes;
    Ok(outcome)
}

/// A result of threepg-stand-sensitivity as rows `objective, factor` and the method's columns.
fn rows<R: ResultTable>(stand: &StandProblem, result: &R, warnings: Vec<String>, notes: Vec<String>) -> Outcome {
    let factors = stand.problem().factors();
    let (mut objective, mut factor) = (Vec::new(), Vec::new());
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); R::COLUMNS.len()];
    for (o, name) in stand.objective_names().iter().enumerate() {
        for (j, f) in factors.iter().enumerate() {
            objective.push(name.clone());
            factor.push(f.name.clone());
            for (c, v) in result.row(o, j).into_iter().enumerate() {
                values[c].push(v);
            }
        }
    }
    let columns = R::COLUMNS.iter().map(|c| c.to_string()).zip(values).collect();
    Outcome { objective, factor, columns, warnings, notes }
}
