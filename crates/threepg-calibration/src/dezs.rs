//! DEzs: differential evolution Markov chains that propose from an archive of past states, with
//! snooker updates (ter Braak & Vrugt 2008, "Differential Evolution Markov Chain with snooker
//! updater and fewer chains", Stat Comput 18:435–446), as BayesianTools' `DEzs` (R package
//! `BayesianTools`, `R/mcmcDEzs.R`, by Minunno and Paul) runs it.
//!
//! # The algorithm
//!
//! A few chains (3 by default) move together in generations. The archive `Z` starts with `M₀`
//! points drawn from the prior ([`Start`]; BayesianTools' default `Z = prior$sampler(10 d)`,
//! the `M₀ = 10 d` of ter Braak & Vrugt). In each generation every chain `i`, at `xᵢ`, proposes
//! from the archive as it stood at the start of the generation:
//!
//! - with probability `p_snooker`, a *snooker update* (ter Braak & Vrugt, section 3.2 and
//!   fig. 1): three distinct archive points `z_a, z_b, z`; the proposal moves `xᵢ` along the line
//!   through `xᵢ` and `z` by `γ_s` times the projection of `z_a − z_b` on that line,
//!   `x* = xᵢ + γ_s ⟨z_a − z_b, xᵢ − z⟩ / ‖xᵢ − z‖² (xᵢ − z)`, `γ_s ~ U(1.2, 2.2)`, and is accepted
//!   with the Metropolis ratio times `(‖x* − z‖ / ‖xᵢ − z‖)^(d−1)` (their eq. 4; BayesianTools'
//!   `r_extra = (d−1)/2 (ln D2prop − ln D2)`, squared distances floored at 10⁻³⁰⁰);
//! - otherwise a *parallel-direction update* (ter Braak & Vrugt, eq. 2, sampling the pair from
//!   `Z` instead of the current population): two distinct archive points `z_a, z_b` and
//!   `x* = xᵢ + γ (z_a − z_b) + e`, where `γ = 1` with probability `p_gamma1` (to jump between
//!   modes) and otherwise, coordinate by coordinate, `γⱼ = f/√(2d) · U(1 − eps_mult, 1 + eps_mult)`
//!   (`f = 2.38`), and `e ~ N(0, eps_add² I)` (none when `eps_add = 0`).
//!
//! The proposals of all chains are evaluated together, with one call of [`Objective::values`]
//! per generation (so that 3-PG runs them on its SIMD lanes and threads), then each is accepted
//! when `ln u < ln p(x*) − ln p(xᵢ) + r_extra`. A failed evaluation that is recoverable
//! ([`EvalError::is_recoverable`], a non-finite log density) is a rejected proposal (log density
//! −∞); any other failure stops the run with [`CalibrationError::Eval`]. Every
//! `z_update_frequency` generations the chains' states are appended to the archive (BayesianTools'
//! `zUpdateFrequency`, ter Braak & Vrugt's `K`), after the acceptance step.
//!
//! # Differences from BayesianTools
//!
//! - `iterations` and `burnin` count generations (one proposal per chain); BayesianTools counts
//!   evaluations, `n.iter = ceiling(iterations / nChains)` generations, burn-in
//!   `burnin / nChains`.
//! - The draws are the states after generations `t > burnin` with `t % thin == 0`; BayesianTools
//!   also records the start (prior draws) as its first row.
//! - Each chain has its own snooker correction: BayesianTools' parallel branch resets the
//!   corrections of all chains (`r_extra = rep(0, Npop)`) whenever one makes a
//!   parallel-direction update; its serial branch, which this follows, does not.
//! - A proposal with a non-finite coordinate is rejected without being evaluated.
//! - Block updates (`blockUpdate`) are not implemented; BayesianTools' `eps` setting and the
//!   `0.98` of every tenth generation in its code are unused there too.
//!
//! # Random streams and checkpoints
//!
//! Chain `c` draws every random number it uses (its update's kind, archive indices, `γ`,
//! perturbations, acceptance), in that order and always all of them, from
//! [`threepg_problem::seed::stream`]`(seed, c)`; the prior draws of [`Start::from_unit`] come
//! from the stream [`ARCHIVE_STREAM`]. Nothing depends on the order or the threads in which the
//! objective evaluates the points, so the same seed gives the same draws whatever the number of
//! threads or however the objective splits a bulk evaluation.
//!
//! The [`DezsState`] is the whole sampler: the chains' points and log densities, the archive, the
//! draws so far, the generation count and each chain's ChaCha word position (the generator is
//! rebuilt from seed, stream and position). It serialises to JSON ([`DezsState::to_json`],
//! [`DezsState::save`]), with a fingerprint of the problem (dimension, options, a hash of the
//! start, and the log densities at the chains' points, which are evaluated again on resuming),
//! so that resuming against another problem is an error. Running `n₁` generations, saving,
//! resuming and running `n − n₁` more gives bitwise the state and the draws of one run of `n`.
//!
//! The sampler works on the objective's coordinates (for a [`threepg_problem::Posterior`], the
//! unbounded ones); [`DezsState::draws`] maps them to the reported (natural) coordinates with a
//! function given by the caller.
//!
//! ```
//! use threepg_calibration::dezs::{DezsOptions, DezsState, Start};
//! use threepg_problem::{Bulk, FnObjective};
//! // a standard normal in 2-D
//! let f = FnObjective::new(2, |x: &[f64], g: &mut [f64]| {
//!     g.iter_mut().zip(x).for_each(|(g, x)| *g = -x);
//!     -0.5 * x.iter().map(|x| x * x).sum::<f64>()
//! });
//! let options = DezsOptions { seed: 7, burnin: 500, ..DezsOptions::default() };
//! let start = Start::from_unit(2, &options, 20, |u| u.iter().map(|u| 8.0 * u - 4.0).collect());
//! let mut state = DezsState::new(&f, &options, &start, &Bulk::default()).unwrap();
//! state.run(&f, 3000, &Bulk::default(), |_| {}).unwrap();
//! let draws = state.draws(vec!["a".into(), "b".into()], |z| z.to_vec()).unwrap();
//! assert_eq!(draws.draws(), 2500);
//! let mean: f64 = draws.quantity(0).concat().iter().sum::<f64>() / 7500.0;
//! assert!(mean.abs() < 0.2);
//! ```

use crate::draws::{Chain, Draws};
use crate::error::CalibrationError;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;
use threepg_problem::seed::{stream, ChaCha8Rng};
use threepg_problem::{Bulk, EvalError, Objective};

/// The random stream of the prior draws of [`Start::from_unit`]: the last ChaCha stream of the
/// seed, which no chain (stream `c` for chain `c`) reaches.
pub const ARCHIVE_STREAM: u64 = u64::MAX;

/// The range of the snooker update's `γ_s ~ U(1.2, 2.2)` (ter Braak & Vrugt 2008, section 3.2;
/// BayesianTools' `runif(1, min = 1.2, max = 2.2)`).
const SNOOKER_GAMMA: (f64, f64) = (1.2, 2.2);

/// The floor of a squared distance in the snooker update (BayesianTools' `1.0e-300`).
const MIN_SQUARED_DISTANCE: f64 = 1.0e-300;

/// The version of the checkpoint layout.
const FORMAT: u32 = 1;

/// The settings of a DEzs run; the defaults are BayesianTools' (`applySettingsDefault` for
/// `DEzs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DezsOptions {
    /// The number of chains (BayesianTools: the rows of `startValue`, by default
    /// `prior$sampler(3)`): 3.
    pub chains: usize,
    /// The probability of a snooker update (`pSnooker`): 0.1.
    pub p_snooker: f64,
    /// The scale of the parallel-direction jump, `γ = f/√(2d)` (`f`; ter Braak & Vrugt's
    /// `2.38/√(2d)`): 2.38.
    pub f: f64,
    /// The probability of a jump with `γ = 1` (`pGamma1`): 0.1.
    pub p_gamma1: f64,
    /// The multiplicative perturbation of `γ`, coordinate by coordinate `U(1 − e, 1 + e)`
    /// (`eps.mult`): 0.2.
    pub eps_mult: f64,
    /// The standard deviation of the additive normal perturbation (`eps.add`): 0.
    pub eps_add: f64,
    /// Generations between appends of the chains' states to the archive (`zUpdateFrequency`, ter
    /// Braak & Vrugt's `K`): 1.
    pub z_update_frequency: u64,
    /// Generations not recorded as draws (BayesianTools' `burnin`, which counts evaluations, is
    /// `burnin × chains` of these): 0.
    pub burnin: u64,
    /// Record every `thin`-th generation (`thin`): 1.
    pub thin: u64,
    /// The seed of every random stream (0 is a seed like any other): 0.
    pub seed: u64,
}

impl Default for DezsOptions {
    fn default() -> Self {
        DezsOptions {
            chains: 3,
            p_snooker: 0.1,
            f: 2.38,
            p_gamma1: 0.1,
            eps_mult: 0.2,
            eps_add: 0.0,
            z_update_frequency: 1,
            burnin: 0,
            thin: 1,
            seed: 0,
        }
    }
}

impl DezsOptions {
    /// Checks that the options can work; the error names the option.
    pub fn check(&self) -> Result<(), CalibrationError> {
        let bad = |name: &str, value: String, want: &str| {
            Err(CalibrationError::Options(format!("DEzs option `{name}` = {value}: it must be {want}")))
        };
        let probability = |p: f64| (0.0..=1.0).contains(&p);
        if self.chains == 0 {
            return bad("chains", "0".into(), "at least 1");
        }
        if !probability(self.p_snooker) {
            return bad("p_snooker", self.p_snooker.to_string(), "a probability in [0, 1]");
        }
        if !(self.f > 0.0 && self.f.is_finite()) {
            return bad("f", self.f.to_string(), "positive and finite");
        }
        if !probability(self.p_gamma1) {
            return bad("p_gamma1", self.p_gamma1.to_string(), "a probability in [0, 1]");
        }
        if !(self.eps_mult >= 0.0 && self.eps_mult.is_finite()) {
            return bad("eps_mult", self.eps_mult.to_string(), "at least 0 and finite");
        }
        if !(self.eps_add >= 0.0 && self.eps_add.is_finite()) {
            return bad("eps_add", self.eps_add.to_string(), "at least 0 and finite");
        }
        if self.z_update_frequency == 0 {
            return bad("z_update_frequency", "0".into(), "at least 1");
        }
        if self.thin == 0 {
            return bad("thin", "0".into(), "at least 1");
        }
        Ok(())
    }
}

/// The starting points, in the objective's coordinates: one per chain, and the initial archive
/// (BayesianTools' `startValue` and `Z`, both drawn from the prior by default).
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The chains' starting points (`chains` of them).
    pub chains: Vec<Vec<f64>>,
    /// The initial archive (at least 3 points; BayesianTools draws `10 d`).
    pub archive: Vec<Vec<f64>>,
}

impl Start {
    /// Prior draws from the open unit cube `(0, 1)ᵈ` mapped by `map` to the objective's
    /// coordinates (e.g. `|u| space.to_unbounded(&space.from_unit(u))` for the uniform priors
    /// of a [`threepg_problem::ParameterSpace`]): first `options.chains` chains' starts, then
    /// `archive` archive points (BayesianTools' default is `10 * dim`), all from the stream
    /// [`ARCHIVE_STREAM`] of `options.seed`.
    pub fn from_unit(dim: usize, options: &DezsOptions, archive: usize, map: impl Fn(&[f64]) -> Vec<f64>) -> Start {
        let mut rng = stream(options.seed, ARCHIVE_STREAM);
        let mut draw = |_| {
            let u: Vec<f64> = (0..dim).map(|_| unit(&mut rng)).collect();
            map(&u)
        };
        let chains = (0..options.chains).map(&mut draw).collect();
        let archive = (0..archive).map(&mut draw).collect();
        Start { chains, archive }
    }

    /// FNV-1a (64 bits) of the points' counts and coordinates' bits: the start's part of a
    /// checkpoint's fingerprint, the same on every platform and Rust version.
    fn hash(&self) -> u64 {
        let mut h = Fnv::default();
        for points in [&self.chains, &self.archive] {
            h.write(points.len() as u64);
            for p in points {
                h.write(p.len() as u64);
                p.iter().for_each(|x| h.write(x.to_bits()));
            }
        }
        h.0
    }

    /// Checks the start against the options and the objective's dimension.
    fn check(&self, options: &DezsOptions, dim: usize) -> Result<(), CalibrationError> {
        let bad = |msg: String| Err(CalibrationError::Options(format!("DEzs start: {msg}")));
        if self.chains.len() != options.chains {
            return bad(format!("{} chains' starts for option `chains` = {}", self.chains.len(), options.chains));
        }
        if self.archive.len() < 3 {
            return bad(format!("the archive has {} points; it needs at least 3", self.archive.len()));
        }
        for (what, points) in [("chain", &self.chains), ("archive point", &self.archive)] {
            for (i, p) in points.iter().enumerate() {
                if p.len() != dim {
                    return bad(format!("{what} {i} has {} coordinates, the objective takes {dim}", p.len()));
                }
                if p.iter().any(|x| !x.is_finite()) {
                    return bad(format!("{what} {i} has a non-finite coordinate"));
                }
            }
        }
        Ok(())
    }
}

/// 64-bit FNV-1a over `u64` words (little-endian bytes).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, word: u64) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// A uniform draw in the open interval `(0, 1)`: the top 53 bits of a word, plus one half.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A uniform integer in `0..m` (`m ≥ 1`), by Lemire's multiply-and-reject (unbiased).
fn below(rng: &mut ChaCha8Rng, m: u64) -> u64 {
    let threshold = m.wrapping_neg() % m;
    loop {
        let product = u128::from(rng.next_u64()) * u128::from(m);
        if product as u64 >= threshold {
            return (product >> 64) as u64;
        }
    }
}

/// `K` distinct uniform indices in `0..m` (`m ≥ K`), as R's `sample.int(m, K, replace = FALSE)`:
/// the `k`-th is uniform among the `m − k` not yet taken.
fn distinct<const K: usize>(rng: &mut ChaCha8Rng, m: usize) -> [usize; K] {
    let mut out = [0; K];
    for k in 0..K {
        let mut i = below(rng, (m - k) as u64) as usize;
        let mut taken = out;
        taken[..k].sort_unstable();
        for &t in &taken[..k] {
            if i >= t {
                i += 1;
            }
        }
        out[k] = i;
    }
    out
}

/// A standard normal draw (Box–Muller, one of the pair).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2) = (unit(rng), unit(rng));
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// The draws of one chain, in the objective's coordinates.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
struct ChainDraws {
    /// Draw-major points (`dim` values per draw).
    values: Vec<f64>,
    /// The log density of each draw.
    log_density: Vec<f64>,
    /// The fraction of the chain's proposals accepted in the `thin` generations that led to the
    /// draw.
    acceptance_rate: Vec<f64>,
}

/// How far a run is, after each generation (for a progress bar, or to write a checkpoint of
/// [`Progress::state`] every so many generations).
#[derive(Debug)]
pub struct Progress<'a> {
    /// Generations done since the start (over every run and resume).
    pub iteration: u64,
    /// The generation at which this call of [`DezsState::run`] ends.
    pub until: u64,
    /// Evaluations of the objective since the start (the chains' starts included).
    pub evaluations: u64,
    /// The fraction of all proposals since the start that were accepted.
    pub acceptance_rate: f64,
    /// The sampler after this generation.
    pub state: &'a DezsState,
}

/// The whole state of a DEzs run, serialisable as a checkpoint (see the [module](self) docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DezsState {
    /// The checkpoint layout's version.
    format: u32,
    /// The objective's dimension.
    dim: usize,
    /// The options of the run.
    options: DezsOptions,
    /// [`Start::hash`] of the start.
    start_hash: u64,
    /// Generations done.
    iteration: u64,
    /// Evaluations of the objective (the starts included).
    evaluations: u64,
    /// Proposals accepted, all chains together.
    accepted: u64,
    /// Each chain's current point.
    points: Vec<Vec<f64>>,
    /// The log density at each chain's point.
    log_density: Vec<f64>,
    /// Each chain's ChaCha word position in its stream.
    word_pos: Vec<u128>,
    /// Proposals each chain accepted since the last generation that is a multiple of `thin`.
    window: Vec<u64>,
    /// The archive, point-major (`dim` values per point).
    archive: Vec<f64>,
    /// The draws of each chain.
    draws: Vec<ChainDraws>,
}

/// How the bulk evaluations of a run are made: where `bulk` asks for threads of its own, one pool
/// for the whole run (rather than one per generation) in which the objective is told to use the
/// current pool.
struct Evaluator {
    pool: Option<rayon::ThreadPool>,
    bulk: Bulk,
}

impl Evaluator {
    fn new(bulk: &Bulk) -> Self {
        let pool = match bulk.threads {
            0 => None,
            n => rayon::ThreadPoolBuilder::new().num_threads(n).build().ok(),
        };
        Evaluator { pool, bulk: *bulk }
    }

    /// One call of [`Objective::values`] on `points`.
    fn values<O: Objective + ?Sized>(&self, objective: &O, points: &[Vec<f64>]) -> Vec<Result<f64, EvalError>> {
        match &self.pool {
            Some(pool) => {
                let mut in_pool = self.bulk;
                in_pool.threads = 0;
                pool.install(|| objective.values(points, &in_pool))
            }
            // no threads of its own asked, or none could be started: the objective's own way
            None => objective.values(points, &self.bulk),
        }
    }
}

/// A log density that is a finite value, else why not.
fn finite_log_density(result: Result<f64, EvalError>) -> Result<f64, EvalError> {
    match result {
        Ok(v) if !v.is_finite() => Err(EvalError::NonFinite { value: v }),
        r => r,
    }
}

fn checkpoint_error(label: &str, reason: impl Into<String>) -> CalibrationError {
    CalibrationError::Checkpoint { path: label.to_string(), reason: reason.into() }
}

impl DezsState {
    /// A sampler at its start: checks the options and the start, and evaluates the chains'
    /// starts (one bulk call); a start whose log density is not finite, or whose evaluation
    /// fails, is [`CalibrationError::Start`] naming the chain.
    pub fn new<O: Objective + ?Sized>(
        objective: &O,
        options: &DezsOptions,
        start: &Start,
        bulk: &Bulk,
    ) -> Result<Self, CalibrationError> {
        options.check()?;
        let dim = objective.dim();
        if dim == 0 {
            return Err(CalibrationError::Options("DEzs: the objective has no coordinates".into()));
        }
        start.check(options, dim)?;
        let mut log_density = Vec::with_capacity(options.chains);
        for (c, r) in Evaluator::new(bulk).values(objective, &start.chains).into_iter().enumerate() {
            let v = finite_log_density(r)
                .map_err(|source| CalibrationError::Start { what: format!("DEzs chain {c}"), source })?;
            log_density.push(v);
        }
        Ok(DezsState {
            format: FORMAT,
            dim,
            options: options.clone(),
            start_hash: start.hash(),
            iteration: 0,
            evaluations: options.chains as u64,
            accepted: 0,
            points: start.chains.clone(),
            log_density,
            word_pos: vec![0; options.chains],
            window: vec![0; options.chains],
            archive: start.archive.concat(),
            draws: vec![ChainDraws::default(); options.chains],
        })
    }

    /// Runs `iterations` more generations, calling `progress` after each. On an unrecoverable
    /// failure of the objective the state stays as it was after the last whole generation.
    pub fn run<O: Objective + ?Sized>(
        &mut self,
        objective: &O,
        iterations: u64,
        bulk: &Bulk,
        mut progress: impl FnMut(&Progress),
    ) -> Result<(), CalibrationError> {
        if objective.dim() != self.dim {
            return Err(CalibrationError::Options(format!(
                "DEzs: the objective takes {} coordinates, the sampler's points have {}",
                objective.dim(),
                self.dim
            )));
        }
        let evaluator = Evaluator::new(bulk);
        let mut rngs: Vec<ChaCha8Rng> = (0..self.options.chains)
            .map(|c| {
                let mut rng = stream(self.options.seed, c as u64);
                rng.set_word_pos(self.word_pos[c]);
                rng
            })
            .collect();
        let until = self.iteration.saturating_add(iterations);
        while self.iteration < until {
            self.generation(objective, &evaluator, &mut rngs)?;
            progress(&Progress {
                iteration: self.iteration,
                until,
                evaluations: self.evaluations,
                acceptance_rate: self.acceptance_rate(),
                state: self,
            });
        }
        Ok(())
    }

    /// Chain `c`'s proposal from the archive (snooker or parallel direction), and the log of the
    /// snooker's Metropolis correction (0 for a parallel-direction update).
    fn propose(&self, c: usize, rng: &mut ChaCha8Rng) -> (Vec<f64>, f64) {
        let (d, o) = (self.dim, &self.options);
        let z = |i: usize| &self.archive[i * d..(i + 1) * d];
        let m = self.archive.len() / d;
        let x = &self.points[c];
        if unit(rng) < o.p_snooker {
            // ter Braak & Vrugt 2008, section 3.2: project z_a − z_b on the line through x and z
            let [a, b, zi] = distinct::<3>(rng, m);
            let gamma = SNOOKER_GAMMA.0 + (SNOOKER_GAMMA.1 - SNOOKER_GAMMA.0) * unit(rng);
            let xz: Vec<f64> = x.iter().zip(z(zi)).map(|(x, z)| x - z).collect();
            let d2 = dot(&xz, &xz).max(MIN_SQUARED_DISTANCE);
            let diff: Vec<f64> = z(a).iter().zip(z(b)).map(|(a, b)| a - b).collect();
            let step = gamma * dot(&diff, &xz) / d2;
            let proposal: Vec<f64> = x.iter().zip(&xz).map(|(x, xz)| x + step * xz).collect();
            let pz: Vec<f64> = proposal.iter().zip(z(zi)).map(|(p, z)| p - z).collect();
            let d2_proposal = dot(&pz, &pz).max(MIN_SQUARED_DISTANCE);
            // their eq. 4: (‖x* − z‖ / ‖x − z‖)^(d−1), on the log scale
            (proposal, (d as f64 - 1.0) / 2.0 * (d2_proposal.ln() - d2.ln()))
        } else {
            // ter Braak & Vrugt 2008, eq. 2 with the pair from the archive (DE-MCz)
            let gamma: Vec<f64> = if unit(rng) < o.p_gamma1 {
                vec![1.0; d]
            } else {
                let scale = o.f / (2.0 * d as f64).sqrt();
                (0..d).map(|_| scale * (1.0 - o.eps_mult + 2.0 * o.eps_mult * unit(rng))).collect()
            };
            let [a, b] = distinct::<2>(rng, m);
            let mut proposal: Vec<f64> =
                (0..d).map(|j| x[j] + gamma[j] * (self.archive[a * d + j] - self.archive[b * d + j])).collect();
            if o.eps_add > 0.0 {
                proposal.iter_mut().for_each(|p| *p += o.eps_add * normal(rng));
            }
            (proposal, 0.0)
        }
    }

    /// One generation: every chain proposes, one bulk evaluation, every chain accepts or not,
    /// then the archive and the draws are updated. Nothing of `self` changes on an error.
    fn generation<O: Objective + ?Sized>(
        &mut self,
        objective: &O,
        evaluator: &Evaluator,
        rngs: &mut [ChaCha8Rng],
    ) -> Result<(), CalibrationError> {
        let chains = self.options.chains;
        let (proposals, corrections): (Vec<Vec<f64>>, Vec<f64>) =
            (0..chains).map(|c| self.propose(c, &mut rngs[c])).unzip();
        let evaluated: Vec<usize> = (0..chains).filter(|&c| proposals[c].iter().all(|x| x.is_finite())).collect();
        let points: Vec<Vec<f64>> = evaluated.iter().map(|&c| proposals[c].clone()).collect();
        let mut proposed_log_density = vec![f64::NEG_INFINITY; chains];
        for (&c, r) in evaluated.iter().zip(evaluator.values(objective, &points)) {
            match finite_log_density(r) {
                Ok(v) => proposed_log_density[c] = v,
                Err(e) if e.is_recoverable() => {}
                Err(e) => return Err(e.into()),
            }
        }
        self.evaluations += points.len() as u64;
        for (c, proposal) in proposals.into_iter().enumerate() {
            let u = unit(&mut rngs[c]);
            if u.ln() < proposed_log_density[c] - self.log_density[c] + corrections[c] {
                self.points[c] = proposal;
                self.log_density[c] = proposed_log_density[c];
                self.accepted += 1;
                self.window[c] += 1;
            }
            self.word_pos[c] = rngs[c].get_word_pos();
        }
        self.iteration += 1;
        let t = self.iteration;
        if t % self.options.z_update_frequency == 0 {
            self.points.iter().for_each(|p| self.archive.extend_from_slice(p));
        }
        if t % self.options.thin == 0 {
            if t > self.options.burnin {
                let thin = self.options.thin as f64;
                for (c, draws) in self.draws.iter_mut().enumerate() {
                    draws.values.extend_from_slice(&self.points[c]);
                    draws.log_density.push(self.log_density[c]);
                    draws.acceptance_rate.push(self.window[c] as f64 / thin);
                }
            }
            self.window.fill(0);
        }
        Ok(())
    }

    /// The draws so far, named `names`, each point mapped by `map` from the objective's
    /// coordinates to the reported ones (`|z| z.to_vec()` to keep them; `|z|
    /// space.from_unbounded(z)` for a [`threepg_problem::Posterior`]). `log_density` is the
    /// objective's at each draw; the statistic `acceptance_rate` is the fraction of the chain's
    /// proposals accepted in the `thin` generations that led to the draw (0 or 1 when
    /// `thin = 1`). An error if `map` does not give one value per name.
    pub fn draws(&self, names: Vec<String>, map: impl Fn(&[f64]) -> Vec<f64>) -> Result<Draws, CalibrationError> {
        let mut chains = Vec::with_capacity(self.draws.len());
        for d in &self.draws {
            let mut values = Vec::with_capacity(d.log_density.len() * names.len());
            for z in d.values.chunks(self.dim) {
                let x = map(z);
                if x.len() != names.len() {
                    return Err(CalibrationError::Options(format!(
                        "DEzs draws: {} names for points mapped to {} values",
                        names.len(),
                        x.len()
                    )));
                }
                values.extend(x);
            }
            let stats = vec![("acceptance_rate".to_string(), d.acceptance_rate.clone())];
            chains.push(Chain { values, log_density: d.log_density.clone(), stats });
        }
        Ok(Draws { names, chains })
    }

    /// The number of coordinates of a point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The options of the run.
    pub fn options(&self) -> &DezsOptions {
        &self.options
    }

    /// Generations done.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }

    /// Evaluations of the objective (the chains' starts included; not the check of
    /// [`DezsState::resume`]).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The fraction of all proposals accepted (0 before the first generation).
    pub fn acceptance_rate(&self) -> f64 {
        let proposals = self.iteration * self.options.chains as u64;
        if proposals == 0 {
            0.0
        } else {
            self.accepted as f64 / proposals as f64
        }
    }

    /// The chains' current points, in the objective's coordinates.
    pub fn points(&self) -> &[Vec<f64>] {
        &self.points
    }

    /// The log density at each chain's current point.
    pub fn log_densities(&self) -> &[f64] {
        &self.log_density
    }

    /// The number of points in the archive.
    pub fn archive_len(&self) -> usize {
        self.archive.len() / self.dim
    }

    /// The state as a JSON checkpoint (floats written so that they read back bitwise).
    pub fn to_json(&self) -> Result<String, CalibrationError> {
        serde_json::to_string(self).map_err(|e| checkpoint_error("(JSON)", e.to_string()))
    }

    /// Writes the checkpoint to `path`, through a temporary file beside it renamed over it (so
    /// that an interrupted write leaves the previous checkpoint).
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        let text = self.to_json()?;
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = std::path::PathBuf::from(tmp);
        let io = |p: &Path, source| CalibrationError::Io { path: p.display().to_string(), source };
        std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| io(path, e))
    }

    /// The sampler of a checkpoint `text` (named `label` in errors), for the same problem: the
    /// same dimension, options and start (the start is hashed), and an objective that gives the
    /// recorded log density, bitwise, at every chain's point (one bulk evaluation, not counted
    /// in [`DezsState::evaluations`]). Anything else is [`CalibrationError::Checkpoint`].
    pub fn resume<O: Objective + ?Sized>(
        text: &str,
        label: &str,
        objective: &O,
        options: &DezsOptions,
        start: &Start,
        bulk: &Bulk,
    ) -> Result<Self, CalibrationError> {
        let state: DezsState = serde_json::from_str(text).map_err(|e| checkpoint_error(label, e.to_string()))?;
        state.check_layout().map_err(|reason| checkpoint_error(label, reason))?;
        if state.dim != objective.dim() {
            let reason = format!("it has {} coordinates, the objective takes {}", state.dim, objective.dim());
            return Err(checkpoint_error(label, reason));
        }
        if state.options != *options {
            let names = differing_options(&state.options, options);
            return Err(checkpoint_error(label, format!("it was written with other options ({names})")));
        }
        if state.start_hash != start.hash() {
            return Err(checkpoint_error(label, "it was written from another start"));
        }
        let now = Evaluator::new(bulk).values(objective, &state.points);
        for (c, (r, &then)) in now.into_iter().zip(&state.log_density).enumerate() {
            let same = matches!(r, Ok(v) if v.to_bits() == then.to_bits());
            if !same {
                let now = r.map(|v| v.to_string()).unwrap_or_else(|e| e.to_string());
                let reason = format!(
                    "the log density at chain {c}'s point is {now}, the checkpoint has {then}: another objective or data"
                );
                return Err(checkpoint_error(label, reason));
            }
        }
        Ok(state)
    }

    /// The options a checkpoint file was written with (to resume it with the same ones, e.g. a
    /// burn-in that was chosen from the first run's length), without checking the rest.
    pub fn options_of(path: &Path) -> Result<DezsOptions, CalibrationError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| checkpoint_error(&label, e.to_string()))?;
        let state: DezsState = serde_json::from_str(&text).map_err(|e| checkpoint_error(&label, e.to_string()))?;
        Ok(state.options)
    }

    /// [`DezsState::resume`] from the checkpoint file `path`.
    pub fn load<O: Objective + ?Sized>(
        path: &Path,
        objective: &O,
        options: &DezsOptions,
        start: &Start,
        bulk: &Bulk,
    ) -> Result<Self, CalibrationError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| checkpoint_error(&label, e.to_string()))?;
        Self::resume(&text, &label, objective, options, start, bulk)
    }

    /// Checks that the parts of a read state fit together.
    fn check_layout(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!("layout version {}, this program reads {FORMAT}", self.format));
        }
        self.options.check().map_err(|e| e.to_string())?;
        let (n, d, o) = (self.options.chains, self.dim, &self.options);
        let per_chain = [self.points.len(), self.log_density.len(), self.word_pos.len(), self.window.len()];
        if d == 0 || per_chain.iter().chain([&self.draws.len()]).any(|&k| k != n) {
            return Err(format!("its parts do not have {n} chains of dimension {d}"));
        }
        let recorded = |t: u64| t / o.thin - o.burnin.min(t) / o.thin;
        let draws = recorded(self.iteration) as usize;
        let appended = (self.iteration / o.z_update_frequency) as usize * n;
        let fits = self.points.iter().all(|p| p.len() == d)
            && self.archive.len() % d == 0
            && self.archive.len() / d >= 3 + appended
            && self.draws.iter().all(|c| {
                c.values.len() == draws * d && c.log_density.len() == draws && c.acceptance_rate.len() == draws
            });
        if fits {
            Ok(())
        } else {
            Err(format!("its points, archive and draws do not fit {} generations", self.iteration))
        }
    }
}

/// The names of the options that differ.
fn differing_options(a: &DezsOptions, b: &DezsOptions) -> String {
    let (a, b) = (serde_json::to_value(a), serde_json::to_value(b));
    match (a, b) {
        (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) => {
            let names: Vec<String> =
                a.iter().filter(|(k, v)| b.get(k.as_str()) != Some(*v)).map(|(k, _)| format!("`{k}`")).collect();
            names.join(", ")
        }
        _ => "unknown".into(),
    }
}

/// Runs DEzs from `start` for `iterations` generations: [`DezsState::new`] then
/// [`DezsState::run`].
pub fn sample<O: Objective + ?Sized>(
    objective: &O,
    options: &DezsOptions,
    start: &Start,
    iterations: u64,
    bulk: &Bulk,
    progress: impl FnMut(&Progress),
) -> Result<DezsState, CalibrationError> {
    let mut state = DezsState::new(objective, options, start, bulk)?;
    state.run(objective, iterations, bulk, progress)?;
    Ok(state)
}
