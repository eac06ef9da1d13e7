//! The no-U-turn sampler (Hoffman & Gelman 2014, JMLR 15; with multinomial trajectory sampling,
//! Betancourt 2017) of nuts-rs, the sampler behind nutpie: step size adapted by dual averaging
//! towards a target acceptance rate, a mass matrix adapted from the draws and gradients of the
//! tuning phase (Seyboldt's nutpie scheme): diagonal, or diagonal plus a low-rank part along the
//! directions where draws and gradients disagree most (for correlated posteriors). Chains run in
//! parallel, each on its own random stream, so the draws depend on the seed only.
//!
//! The density is a [`threepg_problem::Objective`] on unbounded coordinates (usually a
//! [`threepg_problem::Posterior`]); a point where it is not finite ends the trajectory as a
//! divergence.

use crate::draws::{Chain, Draws};
use crate::CalibrationError;
use nuts_rs::{Chain as _, CpuMath, DiagNutsSettings, LowRankNutsSettings, NutsSettings, Settings};
use rayon::prelude::*;
use std::sync::Mutex;
use threepg_problem::adapters::nuts::NutsDensity;
use threepg_problem::{seed, Bulk, EvalError, Objective};

/// NUTS settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NutsOptions {
    /// Chains (default 4), run in parallel.
    pub chains: usize,
    /// Tuning draws per chain, discarded (default 1000).
    pub tune: u64,
    /// Draws per chain kept (default 1000).
    pub draws: u64,
    /// The acceptance rate the step size is adapted to (default 0.8, as Stan and nutpie).
    pub target_accept: f64,
    /// The tree depth at most: at most `2^max_depth` leapfrog steps per draw (default 10).
    pub max_depth: u64,
    /// The mass matrix adapted in tuning (default diagonal).
    pub mass_matrix: MassMatrix,
    /// The seed of every chain's random stream.
    pub seed: u64,
}

/// The mass matrix NUTS adapts in tuning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassMatrix {
    /// Diagonal: one scale per coordinate.
    #[default]
    Diag,
    /// Diagonal plus low rank: also the directions whose draws' and gradients' variances differ
    /// most (nutpie's low-rank adaptation), for strongly correlated coordinates.
    LowRank,
}

impl Default for NutsOptions {
    fn default() -> Self {
        NutsOptions {
            chains: 4,
            tune: 1000,
            draws: 1000,
            target_accept: 0.8,
            max_depth: 10,
            mass_matrix: MassMatrix::Diag,
            seed: 0,
        }
    }
}

/// What a chain reports after each draw (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NutsProgress<'a> {
    /// The chain.
    pub chain: usize,
    /// Draws done in this chain, tuning included.
    pub done: u64,
    /// Whether the chain is still tuning.
    pub tuning: bool,
    /// Divergent draws after tuning in this chain so far.
    pub divergences: usize,
    /// The draw, once tuning is over (in the objective's coordinates): for a running R-hat.
    pub draw: Option<&'a [f64]>,
}

/// The draws and what the sampler did.
#[derive(Debug, Clone)]
pub struct NutsRun {
    /// The kept draws, in the objective's coordinates unless mapped by the caller; sample
    /// statistics `diverging`, `step_size` and `n_steps` (leapfrog steps) per draw.
    pub draws: Draws,
    /// Divergent draws after tuning, per chain.
    pub divergences: Vec<usize>,
    /// Evaluations of the density and its gradient (all chains, tuning included).
    pub evaluations: usize,
}

/// An objective that remembers the values it computed since it was last cleared, so that the
/// log density of each draw (a point the trajectory evaluated) is known without evaluating it
/// again.
struct Recording<'a, O: ?Sized> {
    objective: &'a O,
    seen: Mutex<Vec<(Vec<f64>, f64)>>,
    evaluations: std::sync::atomic::AtomicUsize,
}

impl<O: Objective + ?Sized> Recording<'_, O> {
    /// The log density recorded at `x` (bitwise), or computed if it was not.
    fn take(&self, x: &[f64]) -> f64 {
        let mut seen = self.seen.lock().unwrap_or_else(|p| p.into_inner());
        let found = seen.iter().rev().find(|(p, _)| p.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits()));
        let value = match found {
            Some((_, v)) => *v,
            None => self.objective.value(x).unwrap_or(f64::NEG_INFINITY),
        };
        seen.clear();
        value
    }
}

impl<O: Objective + ?Sized> Objective for Recording<'_, O> {
    fn dim(&self) -> usize {
        self.objective.dim()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        self.objective.value(x)
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        self.evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let r = self.objective.value_and_gradient(x, grad);
        if let Ok(v) = r {
            self.seen.lock().unwrap_or_else(|p| p.into_inner()).push((x.to_vec(), v));
        }
        r
    }
}

impl NutsOptions {
    fn check(&self) -> Result<(), CalibrationError> {
        if self.chains == 0 || self.draws == 0 {
            return Err(CalibrationError::Options("nuts: chains and draws must be at least 1".into()));
        }
        if !(self.target_accept > 0.0 && self.target_accept < 1.0) {
            return Err(CalibrationError::Options("nuts: the target acceptance rate must be in (0, 1)".into()));
        }
        if self.max_depth == 0 {
            return Err(CalibrationError::Options("nuts: the maximum tree depth must be at least 1".into()));
        }
        Ok(())
    }

    /// nuts-rs' settings of these options, for adaptation options `A`.
    fn settings<A: std::fmt::Debug + Copy + Default + serde::Serialize>(
        &self,
        mut settings: NutsSettings<nuts_rs::EuclideanAdaptOptions<A>>,
    ) -> NutsSettings<nuts_rs::EuclideanAdaptOptions<A>> {
        settings.num_tune = self.tune;
        settings.num_draws = self.draws;
        settings.maxdepth = self.max_depth;
        settings.adapt_options.step_size_settings.target_accept = self.target_accept;
        settings
    }
}

/// Samples `objective` with NUTS, chain `c` starting at `starts[c]` (one start per chain, in
/// the objective's coordinates); `names` name the coordinates. `progress` is called from the
/// chains' threads after every draw.
pub fn sample<O: Objective + ?Sized>(
    objective: &O,
    names: &[String],
    starts: &[Vec<f64>],
    options: &NutsOptions,
    bulk: &Bulk,
    progress: &(dyn Fn(NutsProgress<'_>) + Sync),
) -> Result<NutsRun, CalibrationError> {
    options.check()?;
    if starts.len() != options.chains {
        return Err(CalibrationError::Options(format!(
            "nuts: {} chains need {} starts, got {}",
            options.chains,
            options.chains,
            starts.len()
        )));
    }
    let dim = objective.dim();
    let chains: Vec<Result<(Chain, usize, usize), CalibrationError>> = bulk.install(|| {
        starts
            .par_iter()
            .enumerate()
            .map(|(c, start)| match options.mass_matrix {
                MassMatrix::Diag => {
                    run_chain(objective, c, start, options.settings(DiagNutsSettings::default()), options, progress)
                }
                MassMatrix::LowRank => {
                    run_chain(objective, c, start, options.settings(LowRankNutsSettings::default()), options, progress)
                }
            })
            .collect()
    });
    let mut draws = Draws { names: names.to_vec(), chains: Vec::with_capacity(options.chains) };
    let (mut divergences, mut evaluations) = (Vec::new(), 0);
    for chain in chains {
        let (chain, diverging, evals) = chain?;
        debug_assert_eq!(chain.values.len(), dim * options.draws as usize);
        draws.chains.push(chain);
        divergences.push(diverging);
        evaluations += evals;
    }
    Ok(NutsRun { draws, divergences, evaluations })
}

fn run_chain<O: Objective + ?Sized, S: Settings>(
    objective: &O,
    c: usize,
    start: &[f64],
    settings: S,
    options: &NutsOptions,
    progress: &(dyn Fn(NutsProgress<'_>) + Sync),
) -> Result<(Chain, usize, usize), CalibrationError> {
    let what = format!("chain {c}");
    objective.value(start).map_err(|source| CalibrationError::Start { what: what.clone(), source })?;
    let recording = Recording { objective, seen: Mutex::new(Vec::new()), evaluations: Default::default() };
    let mut rng = seed::stream(options.seed, c as u64);
    let total = options.tune + options.draws;
    let failed = |e| CalibrationError::Sampler(format!("{what}: {e}"));
    let mut sampler =
        settings.new_chain(c as u64, CpuMath::new(NutsDensity::new(&recording)), &mut rng).map_err(failed)?;
    sampler.set_position(start).map_err(failed)?;
    let mut chain = Chain::default();
    let mut stats: [Vec<f64>; 3] = Default::default();
    let mut divergences = 0;
    for i in 0..total {
        let (position, info) = sampler.draw().map_err(failed)?;
        let lp = recording.take(&position);
        let tuning = i < options.tune;
        if !tuning {
            divergences += usize::from(info.diverging);
            chain.values.extend_from_slice(&position);
            chain.log_density.push(lp);
            for (s, v) in
                stats.iter_mut().zip([f64::from(u8::from(info.diverging)), info.step_size, info.num_steps as f64])
            {
                s.push(v);
            }
        }
        let draw = (!tuning).then_some(&position[..]);
        progress(NutsProgress { chain: c, done: i + 1, tuning, divergences, draw });
    }
    drop(sampler);
    chain.stats = ["diverging", "step_size", "n_steps"].iter().map(|s| s.to_string()).zip(stats).collect();
    Ok((chain, divergences, recording.evaluations.into_inner()))
}
