//! Posterior draws of a calibration problem: NUTS (with the gradient) or DEzs (without; with
//! checkpoints for long runs), on the unbounded coordinates of the prior ranges, returned in the
//! model's (natural) coordinates.

use crate::{CalibrationProblem, Error};
use std::path::PathBuf;
use threepg_calibration::dezs::{self, DezsOptions, DezsState};
use threepg_calibration::laplace::Laplace;
use threepg_calibration::lbfgs::LbfgsOptions;
use threepg_calibration::nuts::{self, NutsOptions, NutsProgress};
use threepg_calibration::{prior, Draws};
use threepg_problem::joint::Joint;
use threepg_problem::{Bulk, ParameterSpace, Posterior, StandObjective};

/// Draws of a sampler, in natural coordinates.
pub struct Sampled {
    /// The chains (with each draw's log density on the sampler's coordinates and its
    /// statistics).
    pub draws: Draws,
    /// Evaluations of the log density.
    pub evaluations: u64,
}

/// The log posterior that the samplers run on: the likelihood and the priors, on the unbounded
/// coordinates.
type LogPosterior<'a> = Posterior<'a, &'a Joint<StandObjective>>;

fn posterior(problem: &CalibrationProblem) -> LogPosterior<'_> {
    Posterior::new(problem.space(), problem.likelihood())
}

/// `draws` (unbounded coordinates of `space`) in natural coordinates.
pub fn natural(space: &ParameterSpace, draws: &Draws) -> Draws {
    let d = space.dim();
    let chains = draws
        .chains
        .iter()
        .map(|c| {
            let mut c = c.clone();
            for k in 0..c.values.len() / d {
                let x = space.from_unbounded(&c.values[k * d..(k + 1) * d]);
                c.values[k * d..(k + 1) * d].copy_from_slice(&x);
            }
            c
        })
        .collect();
    Draws { names: draws.names.clone(), chains }
}

/// The draw with the highest log density (NaN coordinates when there is none).
pub fn best_draw(draws: &Draws) -> Vec<f64> {
    let d = draws.dim();
    let mut best = (f64::NEG_INFINITY, vec![f64::NAN; d]);
    for c in &draws.chains {
        for (k, &lp) in c.log_density.iter().enumerate() {
            if lp > best.0 {
                best = (lp, c.values[k * d..(k + 1) * d].to_vec());
            }
        }
    }
    best.1
}

/// Where the samplers' chains (and DEzs's archive) start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Init {
    /// Prior draws (DEzs, as BayesianTools), or points drawn in the middle half of every range
    /// (NUTS).
    #[default]
    Prior,
    /// Draws from the [`Laplace`] approximation of the posterior (on the unbounded
    /// coordinates) at its mode, which L-BFGS finds from the centre of the box: the chains
    /// start in the mode's basin, spread by its curvature. Quicker to converge where the
    /// posterior has one dominant mode; the chains no longer explore other modes from the
    /// start.
    Laplace,
}

impl Init {
    /// `n` starts on the unbounded coordinates from random stream `stream` of `seed`: the
    /// Laplace draws, or `prior(n, seed, stream)` (natural coordinates) mapped to them.
    fn starts(
        self,
        problem: &CalibrationProblem,
        n: usize,
        (seed, stream): (u64, u64),
        prior: impl FnOnce(usize, u64, u64) -> Vec<Vec<f64>>,
    ) -> Result<Vec<Vec<f64>>, Error> {
        let space = problem.space();
        Ok(match self {
            Init::Prior => prior(n, seed, stream).iter().map(|x| space.to_unbounded(x)).collect(),
            Init::Laplace => {
                let centre = space.to_unbounded(&space.centre());
                Laplace::at_mode(&posterior(problem), &centre, &LbfgsOptions::default())?.draws(n, seed, stream)
            }
        })
    }
}

/// NUTS draws with the divergent transitions after tuning, per chain.
pub struct NutsSampled {
    /// The draws.
    pub sampled: Sampled,
    /// Divergences after tuning, per chain.
    pub divergences: Vec<usize>,
}

/// NUTS on `problem` with `options`, the chains started as `init` says: [`Init::Prior`] in the
/// middle half of every range (as nutpie starts in (-2, 2) on the unbounded scale: away from
/// the edges of the box); `progress` is called after every draw of every chain (its draw on the
/// unbounded coordinates).
pub fn nuts(
    problem: &CalibrationProblem,
    options: &NutsOptions,
    init: Init,
    bulk: &Bulk,
    progress: &(dyn Fn(NutsProgress<'_>) + Sync),
) -> Result<NutsSampled, Error> {
    let space = problem.space();
    let starts = init.starts(problem, options.chains, (options.seed, 1), |n, seed, stream| {
        prior::around_centre(space, n, 0.5, seed, stream)
    })?;
    let run = nuts::sample(&posterior(problem), &problem.names(), &starts, options, bulk, progress)?;
    Ok(NutsSampled {
        sampled: Sampled { draws: natural(space, &run.draws), evaluations: run.evaluations as u64 },
        divergences: run.divergences,
    })
}

/// Where a DEzs run keeps its state.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// The file: resumed from when it exists, written every `every` generations and at the end.
    pub path: PathBuf,
    /// Generations between writes.
    pub every: u64,
}

/// A DEzs run's settings.
#[derive(Debug, Clone)]
pub struct DezsRun {
    /// Chains.
    pub chains: usize,
    /// Generations in all (those of a resumed checkpoint included).
    pub iterations: u64,
    /// Generations not kept; `None`: the resumed checkpoint's, or the first half.
    pub burnin: Option<u64>,
    /// Keep the draws of every `thin`-th generation after the burn-in (1: all). Long runs (the
    /// millions of evaluations DEzs needs) keep a readable number of draws this way.
    pub thin: u64,
    /// Where the chains and the archive start.
    pub init: Init,
    /// The seed of every random stream.
    pub seed: u64,
    /// The checkpoint, if any.
    pub checkpoint: Option<Checkpoint>,
}

/// A DEzs sampler on a calibration problem, at its start or resumed from its checkpoint.
pub struct Dezs<'a> {
    problem: &'a CalibrationProblem,
    posterior: LogPosterior<'a>,
    state: DezsState,
    run: DezsRun,
    bulk: Bulk,
    resumed: bool,
}

impl<'a> Dezs<'a> {
    /// The sampler: its chains' starts and archive (10 points per dimension, as BayesianTools)
    /// drawn from the prior or the Laplace approximation (`run.init`), or the state of
    /// `run.checkpoint` when that file exists.
    ///
    /// # Errors
    /// A burn-in that leaves no draws (without a checkpoint, whose run may continue), a
    /// checkpoint that does not fit, a start whose log density is not finite.
    pub fn new(problem: &'a CalibrationProblem, run: &DezsRun, bulk: &Bulk) -> Result<Self, Error> {
        let resumed = run.checkpoint.as_ref().map(|c| c.path.clone()).filter(|p| p.exists());
        let burnin = match (run.burnin, &resumed) {
            (Some(b), _) => b,
            (None, Some(p)) => DezsState::options_of(p)?.burnin,
            (None, None) => run.iterations / 2,
        };
        if burnin >= run.iterations && run.checkpoint.is_none() {
            return Err(Error::Burnin { burnin, iterations: run.iterations });
        }
        let options =
            DezsOptions { chains: run.chains, burnin, thin: run.thin, seed: run.seed, ..DezsOptions::default() };
        let space = problem.space();
        let draws = run.init.starts(problem, options.chains + 10 * space.dim(), (run.seed, 2), |n, seed, stream| {
            prior::draws(space, n, seed, stream)
        })?;
        let start = dezs::Start { chains: draws[..options.chains].to_vec(), archive: draws[options.chains..].to_vec() };
        let posterior = posterior(problem);
        let state = match &resumed {
            Some(path) => DezsState::load(path, &posterior, &options, &start, bulk)?,
            None => DezsState::new(&posterior, &options, &start, bulk)?,
        };
        Ok(Dezs { problem, posterior, state, run: run.clone(), bulk: *bulk, resumed: resumed.is_some() })
    }

    /// The generation of the checkpoint resumed, if one was.
    pub fn resumed_at(&self) -> Option<u64> {
        self.resumed.then(|| self.state.iteration())
    }

    /// The sampler's state.
    pub fn state(&self) -> &DezsState {
        &self.state
    }

    /// Runs the remaining generations, calling `progress` after each (and writing the
    /// checkpoint when due), then writes the checkpoint. Returns the draws after the burn-in
    /// with the acceptance rate, or `None` when every generation so far is in the burn-in (the
    /// checkpoint's run is to be continued).
    pub fn run(mut self, mut progress: impl FnMut(&dezs::Progress)) -> Result<Option<(Sampled, f64)>, Error> {
        let remaining = self.run.iterations.saturating_sub(self.state.iteration());
        let mut saved = Ok(());
        let checkpoint = self.run.checkpoint.clone();
        self.state.run(&self.posterior, remaining, &self.bulk, |p| {
            progress(p);
            if let Some(c) = &checkpoint {
                if c.every > 0 && p.iteration % c.every == 0 && saved.is_ok() {
                    saved = p.state.save(&c.path);
                }
            }
        })?;
        saved?;
        if let Some(c) = &checkpoint {
            self.state.save(&c.path)?;
        }
        let draws = match self.state.draws(self.problem.names(), |z| z.to_vec()) {
            Ok(d) if d.draws() > 0 => d,
            Ok(_) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        let sampled = Sampled { draws: natural(self.problem.space(), &draws), evaluations: self.state.evaluations() };
        Ok(Some((sampled, self.state.acceptance_rate())))
    }
}
