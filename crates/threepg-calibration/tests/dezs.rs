//! DEzs on densities whose moments are known: correlated Gaussians, the twisted Gaussian of
//! Haario et al. (1999), a bounded uniform through a `Posterior`, a density that is −∞ on half
//! the plane; and its reproducibility (threads, bulk splitting, checkpoint and resume).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use threepg_calibration::dezs::{sample, DezsOptions, DezsState, Start};
use threepg_calibration::{CalibrationError, Draws};
use threepg_problem::{Bulk, EvalError, Factor, FnObjective, Objective, ParameterSpace, Posterior};

fn names(d: usize) -> Vec<String> {
    (0..d).map(|i| format!("x{i}")).collect()
}

/// Starts drawn uniformly in the box `[lo, hi]ᵈ`, with BayesianTools' archive of `10 d` points.
fn start_in_box(d: usize, options: &DezsOptions, lo: f64, hi: f64) -> Start {
    Start::from_unit(d, options, 10 * d, |u| u.iter().map(|u| lo + (hi - lo) * u).collect())
}

/// The inverse of a small symmetric positive definite matrix (Gauss–Jordan).
fn inverse(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| f64::from(i == j)).collect()).collect();
    for k in 0..n {
        let p = m[k][k];
        for j in 0..n {
            m[k][j] /= p;
            inv[k][j] /= p;
        }
        for i in (0..n).filter(|&i| i != k) {
            let f = m[i][k];
            for j in 0..n {
                m[i][j] -= f * m[k][j];
                inv[i][j] -= f * inv[k][j];
            }
        }
    }
    inv
}

/// The log density (up to a constant) of `N(mean, cov)`, with its gradient.
fn gaussian(mean: Vec<f64>, cov: &[Vec<f64>]) -> FnObjective<impl Fn(&[f64], &mut [f64]) -> f64 + Sync> {
    let precision = inverse(cov);
    FnObjective::new(mean.len(), move |x: &[f64], g: &mut [f64]| {
        let r: Vec<f64> = x.iter().zip(&mean).map(|(x, m)| x - m).collect();
        let mut q = 0.0;
        for (i, row) in precision.iter().enumerate() {
            let pr: f64 = row.iter().zip(&r).map(|(p, r)| p * r).sum();
            g[i] = -pr;
            q += r[i] * pr;
        }
        -0.5 * q
    })
}

/// An estimate and its Monte Carlo standard error.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    value: f64,
    mcse: f64,
}

/// The mean of series (one per chain) and its MCSE by batch means (20 batches per chain, each far
/// longer than the autocorrelation of these runs).
fn batch_mean(series: &[Vec<f64>]) -> Estimate {
    let batches: Vec<f64> = series
        .iter()
        .flat_map(|s| {
            let len = s.len() / 20;
            (0..20).map(move |b| s[b * len..(b + 1) * len].iter().sum::<f64>() / len as f64)
        })
        .collect();
    let k = batches.len() as f64;
    let value = batches.iter().sum::<f64>() / k;
    let var = batches.iter().map(|b| (b - value) * (b - value)).sum::<f64>() / (k - 1.0);
    Estimate { value, mcse: (var / k).sqrt() }
}

/// The mean of quantity `q`.
fn mean_of(draws: &Draws, q: usize) -> Estimate {
    batch_mean(&draws.quantity(q))
}

/// The covariance of quantities `p` and `q` (the variance for `p == q`), about their means.
fn covariance_of(draws: &Draws, p: usize, q: usize) -> Estimate {
    let (mp, mq) = (mean_of(draws, p).value, mean_of(draws, q).value);
    let products: Vec<Vec<f64>> = draws
        .quantity(p)
        .iter()
        .zip(&draws.quantity(q))
        .map(|(a, b)| a.iter().zip(b).map(|(a, b)| (a - mp) * (b - mq)).collect())
        .collect();
    batch_mean(&products)
}

/// Asserts that `estimate` is within 4 MCSE of `truth`, and that the MCSE is below `max_mcse`
/// (so that the check means something).
fn check(what: &str, estimate: Estimate, truth: f64, max_mcse: f64) {
    eprintln!("{what}: {:.4} ± {:.4} (truth {truth:.4})", estimate.value, estimate.mcse);
    assert!(estimate.mcse < max_mcse, "{what}: MCSE {} is above {max_mcse}", estimate.mcse);
    assert!(
        (estimate.value - truth).abs() < 4.0 * estimate.mcse,
        "{what}: {} ± {} is not {truth}",
        estimate.value,
        estimate.mcse
    );
}

fn run(objective: &impl Objective, options: &DezsOptions, start: &Start, iterations: u64) -> DezsState {
    sample(objective, options, start, iterations, &Bulk::default(), |_| {}).unwrap()
}

/// A correlated 2-D Gaussian: means, variances and the covariance.
#[test]
fn correlated_gaussian_2d() {
    let (mean, sd, rho) = ([1.0, -2.0], [1.0, 2.0], 0.8);
    let cov = vec![vec![sd[0] * sd[0], rho * sd[0] * sd[1]], vec![rho * sd[0] * sd[1], sd[1] * sd[1]]];
    let f = gaussian(mean.to_vec(), &cov);
    let options = DezsOptions { seed: 1, burnin: 1000, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -10.0, 10.0);
    let state = run(&f, &options, &start, 21_000);
    let draws = state.draws(names(2), |z| z.to_vec()).unwrap();
    assert_eq!((draws.chains.len(), draws.draws()), (3, 20_000));
    assert_eq!(state.evaluations(), 3 + 3 * 21_000);
    let rate = state.acceptance_rate();
    eprintln!("acceptance rate {rate:.3}");
    assert!((0.1..0.6).contains(&rate), "acceptance rate {rate}");
    for q in 0..2 {
        check(&format!("2-D mean {q}"), mean_of(&draws, q), mean[q], 0.05 * sd[q]);
        check(&format!("2-D variance {q}"), covariance_of(&draws, q, q), cov[q][q], 0.08 * cov[q][q]);
    }
    check("2-D covariance", covariance_of(&draws, 0, 1), cov[0][1], 0.08 * cov[0][1]);
}

/// A 5-D Gaussian with AR(1) correlations 0.7^|i−j| and scales from 0.5 to 3.
fn gaussian_5d() -> (Vec<f64>, Vec<Vec<f64>>) {
    let mean = vec![0.0, 1.0, -1.0, 2.0, 0.5];
    let sd = [1.0, 0.5, 2.0, 1.0, 3.0];
    let cov = (0..5).map(|i| (0..5).map(|j| sd[i] * sd[j] * 0.7f64.powi((i as i32 - j as i32).abs())).collect());
    (mean, cov.collect())
}

fn check_5d(label: &str, draws: &Draws, mean: &[f64], cov: &[Vec<f64>]) {
    for q in 0..5 {
        let sd = cov[q][q].sqrt();
        check(&format!("{label} mean {q}"), mean_of(draws, q), mean[q], 0.06 * sd);
        check(&format!("{label} variance {q}"), covariance_of(draws, q, q), cov[q][q], 0.1 * cov[q][q]);
    }
    check(&format!("{label} covariance 0,1"), covariance_of(draws, 0, 1), cov[0][1], 0.1 * cov[0][1]);
}

#[test]
fn correlated_gaussian_5d() {
    let (mean, cov) = gaussian_5d();
    let f = gaussian(mean.clone(), &cov);
    let options = DezsOptions { seed: 5, burnin: 3000, ..DezsOptions::default() };
    let start = start_in_box(5, &options, -15.0, 15.0);
    let state = run(&f, &options, &start, 33_000);
    let draws = state.draws(names(5), |z| z.to_vec()).unwrap();
    assert_eq!(draws.draws(), 30_000);
    eprintln!("acceptance rate {:.3}", state.acceptance_rate());
    check_5d("5-D", &draws, &mean, &cov);
}

/// Snooker updates only: the `(d − 1)` power of the distances in the acceptance ratio is what
/// keeps the variances right in 5-D.
#[test]
fn snooker_updates_alone_keep_the_target() {
    let (mean, cov) = gaussian_5d();
    let f = gaussian(mean.clone(), &cov);
    let options = DezsOptions { seed: 9, burnin: 3000, p_snooker: 1.0, ..DezsOptions::default() };
    let start = start_in_box(5, &options, -15.0, 15.0);
    let state = run(&f, &options, &start, 33_000);
    let draws = state.draws(names(5), |z| z.to_vec()).unwrap();
    eprintln!("snooker acceptance rate {:.3}", state.acceptance_rate());
    check_5d("snooker 5-D", &draws, &mean, &cov);
}

/// The twisted Gaussian of Haario, Saksman & Tamminen (1999): `x₁ ~ N(0, 100)`,
/// `x₂ | x₁ ~ N(−b (x₁² − 100), 1)`; `E x₂ = 0`, `Var x₂ = 1 + 2·100² b²`.
#[test]
fn twisted_gaussian() {
    let b = 0.03;
    let f = FnObjective::new(2, move |x: &[f64], g: &mut [f64]| {
        let y = x[1] + b * (x[0] * x[0] - 100.0);
        g[0] = -x[0] / 100.0 - y * 2.0 * b * x[0];
        g[1] = -y;
        -x[0] * x[0] / 200.0 - 0.5 * y * y
    });
    let options = DezsOptions { seed: 3, burnin: 3000, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -30.0, 30.0);
    let state = run(&f, &options, &start, 123_000);
    let draws = state.draws(names(2), |z| z.to_vec()).unwrap();
    eprintln!("banana acceptance rate {:.3}", state.acceptance_rate());
    check("banana mean x1", mean_of(&draws, 0), 0.0, 0.5);
    check("banana variance x1", covariance_of(&draws, 0, 0), 100.0, 5.0);
    check("banana mean x2", mean_of(&draws, 1), 0.0, 0.3);
    check("banana variance x2", covariance_of(&draws, 1, 1), 1.0 + 2.0 * 1e4 * b * b, 2.5);
}

/// A flat likelihood and uniform priors through a `Posterior` on the logit coordinates: the draws,
/// mapped back, stay in the box with the uniform's mean and variance.
#[test]
fn bounded_uniform_through_a_posterior() {
    let space =
        ParameterSpace::new(vec![Factor::uniform("a", 3.0, 2.0, 5.0), Factor::uniform("b", 0.0, -1.0, 1.0)]).unwrap();
    let flat = FnObjective::new(2, |_: &[f64], g: &mut [f64]| {
        g.fill(0.0);
        0.0
    });
    let posterior = Posterior::new(&space, flat);
    let options = DezsOptions { seed: 11, burnin: 1000, ..DezsOptions::default() };
    let start = Start::from_unit(2, &options, 20, |u| space.to_unbounded(&space.from_unit(u)));
    let state = run(&posterior, &options, &start, 41_000);
    let draws = state.draws(vec!["a".into(), "b".into()], |z| space.from_unbounded(z)).unwrap();
    assert!(draws.points().iter().all(|x| space.contains(x)));
    for (q, f) in space.factors().iter().enumerate() {
        let width = f.upper - f.lower;
        check(&format!("uniform mean {}", f.name), mean_of(&draws, q), 0.5 * (f.lower + f.upper), 0.02 * width);
        let var = width * width / 12.0;
        check(&format!("uniform variance {}", f.name), covariance_of(&draws, q, q), var, 0.05 * var);
    }
}

/// A standard normal on the half-plane `x₀ > 0` (−∞ elsewhere: recoverable errors, rejected
/// proposals): `x₀` is half-normal, mean `√(2/π)`, variance `1 − 2/π`.
#[test]
fn density_minus_infinity_on_half_the_plane() {
    let f = FnObjective::new(2, |x: &[f64], g: &mut [f64]| {
        g[0] = -x[0];
        g[1] = -x[1];
        if x[0] > 0.0 {
            -0.5 * (x[0] * x[0] + x[1] * x[1])
        } else {
            f64::NEG_INFINITY
        }
    });
    assert!(f.value(&[-1.0, 0.0]).unwrap_err().is_recoverable());
    let options = DezsOptions { seed: 13, burnin: 1000, ..DezsOptions::default() };
    let start = Start::from_unit(2, &options, 20, |u| vec![4.0 * u[0], 8.0 * u[1] - 4.0]);
    let state = run(&f, &options, &start, 21_000);
    let draws = state.draws(names(2), |z| z.to_vec()).unwrap();
    assert!(draws.points().iter().all(|x| x[0] > 0.0));
    assert!(draws.chains.iter().all(|c| c.log_density.iter().all(|lp| lp.is_finite())));
    let pi = std::f64::consts::PI;
    check("half-normal mean", mean_of(&draws, 0), (2.0 / pi).sqrt(), 0.02);
    check("half-normal variance", covariance_of(&draws, 0, 0), 1.0 - 2.0 / pi, 0.02);
    check("normal mean", mean_of(&draws, 1), 0.0, 0.03);
    check("normal variance", covariance_of(&draws, 1, 1), 1.0, 0.05);
}

/// An objective that evaluates a bulk point by point, in reverse order, and counts its bulk calls.
struct Reversed<'a, O> {
    inner: &'a O,
    calls: AtomicUsize,
    sizes: Mutex<Vec<usize>>,
}

impl<O: Objective> Objective for Reversed<'_, O> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        self.inner.value(x)
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        self.inner.value_and_gradient(x, grad)
    }
    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        self.sizes.lock().unwrap().push(points.len());
        let mut out: Vec<_> =
            points.iter().rev().map(|p| self.inner.values(std::slice::from_ref(p), bulk).remove(0)).collect();
        out.reverse();
        out
    }
}

/// The same seed gives bitwise the same draws with 1 or 2 threads or the global pool, and
/// however the objective splits its bulk evaluation; each generation is one bulk call of all the
/// chains' proposals.
#[test]
fn same_draws_whatever_the_threads_and_bulk_splitting() {
    let f = gaussian(vec![0.0, 0.0], &[vec![1.0, 0.5], vec![0.5, 2.0]]);
    let options = DezsOptions { seed: 17, chains: 4, p_snooker: 0.3, eps_add: 0.01, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -5.0, 5.0);
    let plain = |threads| sample(&f, &options, &start, 300, &Bulk { threads }, |_| {}).unwrap();
    let one = plain(1);
    assert_eq!(one, plain(2));
    assert_eq!(one, plain(0));
    let reversed = Reversed { inner: &f, calls: AtomicUsize::new(0), sizes: Mutex::new(vec![]) };
    let split = sample(&reversed, &options, &start, 300, &Bulk { threads: 2 }, |_| {}).unwrap();
    assert_eq!(one, split);
    assert_eq!(reversed.calls.load(Ordering::Relaxed), 301);
    assert!(reversed.sizes.lock().unwrap().iter().all(|&n| n == 4));
    let d = one.draws(names(2), |z| z.to_vec()).unwrap();
    assert_eq!(d, split.draws(names(2), |z| z.to_vec()).unwrap());
    assert_eq!(d.draws(), 300);
    // a different seed gives different draws
    let other = sample(&f, &DezsOptions { seed: 18, ..options.clone() }, &start, 300, &Bulk::default(), |_| {});
    assert_ne!(other.unwrap().draws(names(2), |z| z.to_vec()).unwrap(), d);
}

/// `n₁` generations, a checkpoint through JSON, and `n − n₁` more after resuming are bitwise one
/// run of `n`; the progress callback sees every generation.
#[test]
fn resume_gives_the_draws_of_one_run() {
    let f = gaussian(vec![1.0, 2.0, 3.0], &[vec![1.0, 0.3, 0.0], vec![0.3, 1.0, 0.3], vec![0.0, 0.3, 1.0]]);
    let options =
        DezsOptions { seed: 23, burnin: 50, thin: 3, z_update_frequency: 4, eps_add: 1e-3, ..DezsOptions::default() };
    let start = start_in_box(3, &options, -5.0, 5.0);
    let bulk = Bulk::default();
    let whole = sample(&f, &options, &start, 500, &bulk, |_| {}).unwrap();
    assert_eq!(whole.archive_len(), 30 + 3 * (500 / 4));
    let mut first = DezsState::new(&f, &options, &start, &bulk).unwrap();
    let mut seen = vec![];
    let mut checkpoint = String::new();
    first
        .run(&f, 201, &bulk, |p| {
            seen.push(p.iteration);
            assert_eq!(p.until, 201);
            assert_eq!(p.evaluations, p.state.evaluations());
            assert!((0.0..=1.0).contains(&p.acceptance_rate));
            if p.iteration % 67 == 0 {
                checkpoint = p.state.to_json().unwrap();
            }
        })
        .unwrap();
    assert_eq!(seen, (1..=201).collect::<Vec<u64>>());
    let mut resumed = DezsState::resume(&checkpoint, "(text)", &f, &options, &start, &bulk).unwrap();
    assert_eq!(resumed.iteration(), 201);
    assert_eq!(resumed, first);
    resumed.run(&f, 299, &Bulk { threads: 2 }, |_| {}).unwrap();
    assert_eq!(resumed, whole);
    let names = names(3);
    let draws = whole.draws(names.clone(), |z| z.to_vec()).unwrap();
    assert_eq!(resumed.draws(names, |z| z.to_vec()).unwrap(), draws);
    assert_eq!(draws.draws(), (500 - 50) / 3);
    assert!(draws.chains[0]
        .stat("acceptance_rate")
        .unwrap()
        .iter()
        .all(|r| [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].contains(r)));
    // a resume of the finished run is still the same
    let text = whole.to_json().unwrap();
    assert_eq!(DezsState::resume(&text, "(text)", &f, &options, &start, &bulk).unwrap(), whole);
}

/// A checkpoint file written and read back.
#[test]
fn checkpoint_file_round_trip() {
    let f = gaussian(vec![0.0, 0.0], &[vec![1.0, 0.0], vec![0.0, 1.0]]);
    let options = DezsOptions { seed: 29, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -3.0, 3.0);
    let bulk = Bulk::default();
    let state = sample(&f, &options, &start, 100, &bulk, |_| {}).unwrap();
    let path = std::env::temp_dir().join(format!("threepg-dezs-{}.json", std::process::id()));
    state.save(&path).unwrap();
    let back = DezsState::load(&path, &f, &options, &start, &bulk);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(back.unwrap(), state);
    let missing = DezsState::load(&path, &f, &options, &start, &bulk);
    assert!(matches!(missing, Err(CalibrationError::Checkpoint { .. })));
}

fn checkpoint_reason(r: Result<DezsState, CalibrationError>) -> String {
    match r {
        Err(CalibrationError::Checkpoint { path, reason }) => {
            assert_eq!(path, "ck.json");
            reason
        }
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

/// Resuming against another problem (dimension, options, start, objective) is an error.
#[test]
fn resume_against_another_problem_is_an_error() {
    let f = gaussian(vec![0.0, 0.0], &[vec![1.0, 0.0], vec![0.0, 1.0]]);
    let options = DezsOptions { seed: 31, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -3.0, 3.0);
    let bulk = Bulk::default();
    let text = sample(&f, &options, &start, 50, &bulk, |_| {}).unwrap().to_json().unwrap();
    let resume = |f: &dyn Fn(&str) -> Result<DezsState, CalibrationError>| checkpoint_reason(f(&text));

    let g3 = gaussian(vec![0.0; 3], &[vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]]);
    let reason = resume(&|t| DezsState::resume(t, "ck.json", &g3, &options, &start, &bulk));
    assert!(reason.contains("2 coordinates, the objective takes 3"), "{reason}");

    let other = DezsOptions { seed: 32, thin: 2, ..options.clone() };
    let reason = resume(&|t| DezsState::resume(t, "ck.json", &f, &other, &start, &bulk));
    assert!(reason.contains("`seed`") && reason.contains("`thin`") && !reason.contains("`chains`"), "{reason}");

    let moved = start_in_box(2, &options, -3.0, 3.1);
    let reason = resume(&|t| DezsState::resume(t, "ck.json", &f, &options, &moved, &bulk));
    assert!(reason.contains("another start"), "{reason}");

    let shifted = gaussian(vec![0.1, 0.0], &[vec![1.0, 0.0], vec![0.0, 1.0]]);
    let reason = resume(&|t| DezsState::resume(t, "ck.json", &shifted, &options, &start, &bulk));
    assert!(reason.contains("chain 0") && reason.contains("another objective"), "{reason}");

    let reason = checkpoint_reason(DezsState::resume("{\"format\": 1}", "ck.json", &f, &options, &start, &bulk));
    assert!(reason.contains("missing field"), "{reason}");
    let broken = text.replacen("\"iteration\":50", "\"iteration\":49", 1);
    let reason = checkpoint_reason(DezsState::resume(&broken, "ck.json", &f, &options, &start, &bulk));
    assert!(reason.contains("do not fit 49 generations"), "{reason}");
}

/// A chain whose start has a non-finite log density is an error naming the chain.
#[test]
fn non_finite_start_is_an_error() {
    let f = FnObjective::new(2, |x: &[f64], g: &mut [f64]| {
        g.fill(0.0);
        if x[0] > 5.0 {
            f64::NAN
        } else {
            -0.5 * (x[0] * x[0] + x[1] * x[1])
        }
    });
    let options = DezsOptions::default();
    let mut start = start_in_box(2, &options, -1.0, 1.0);
    start.chains[1] = vec![6.0, 0.0];
    match DezsState::new(&f, &options, &start, &Bulk::default()) {
        Err(CalibrationError::Start { what, source }) => {
            assert_eq!(what, "DEzs chain 1");
            assert!(source.is_recoverable());
        }
        other => panic!("expected a start error, got {other:?}"),
    }
}

/// An objective that fails unrecoverably where `x₀ > 2.5` (a standard normal elsewhere).
struct Fails;

impl Objective for Fails {
    fn dim(&self) -> usize {
        2
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        if x[0] > 2.5 {
            Err(EvalError::Factor { index: 0, factor: "x0".into(), reason: "beyond the model".into() })
        } else {
            Ok(-0.5 * (x[0] * x[0] + x[1] * x[1]))
        }
    }
    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        grad.fill(f64::NAN);
        self.value(x)
    }
}

/// An unrecoverable failure stops the run, the state left after the last whole generation.
#[test]
fn unrecoverable_failure_stops_the_run() {
    let options = DezsOptions { seed: 37, ..DezsOptions::default() };
    let start = start_in_box(2, &options, -1.0, 1.0);
    let mut state = DezsState::new(&Fails, &options, &start, &Bulk::default()).unwrap();
    let mut generations = 0;
    let r = state.run(&Fails, 20_000, &Bulk::default(), |_| generations += 1);
    assert!(matches!(r, Err(CalibrationError::Eval(EvalError::Factor { index: 0, .. }))), "{r:?}");
    assert!(generations < 20_000);
    assert_eq!(state.iteration(), generations);
    assert_eq!(state.draws(names(2), |z| z.to_vec()).unwrap().draws() as u64, generations);
    assert!(state.points().iter().all(|x| x[0] <= 2.5));
    let text = state.to_json().unwrap();
    assert_eq!(DezsState::resume(&text, "(text)", &Fails, &options, &start, &Bulk::default()).unwrap(), state);
}

fn options_error(options: &DezsOptions, start: &Start) -> String {
    let f = gaussian(vec![0.0, 0.0], &[vec![1.0, 0.0], vec![0.0, 1.0]]);
    match DezsState::new(&f, options, start, &Bulk::default()) {
        Err(CalibrationError::Options(msg)) => msg,
        other => panic!("expected an options error, got {other:?}"),
    }
}

/// Options that cannot work are errors naming the option (no panic).
#[test]
fn bad_options_are_named() {
    let good = DezsOptions::default();
    let start = start_in_box(2, &good, -1.0, 1.0);
    let cases: Vec<(DezsOptions, &str)> = vec![
        (DezsOptions { chains: 0, ..good.clone() }, "`chains`"),
        (DezsOptions { p_snooker: 1.5, ..good.clone() }, "`p_snooker`"),
        (DezsOptions { f: 0.0, ..good.clone() }, "`f`"),
        (DezsOptions { p_gamma1: f64::NAN, ..good.clone() }, "`p_gamma1`"),
        (DezsOptions { eps_mult: -0.1, ..good.clone() }, "`eps_mult`"),
        (DezsOptions { eps_add: f64::INFINITY, ..good.clone() }, "`eps_add`"),
        (DezsOptions { z_update_frequency: 0, ..good.clone() }, "`z_update_frequency`"),
        (DezsOptions { thin: 0, ..good.clone() }, "`thin`"),
    ];
    for (options, name) in &cases {
        let msg = options_error(options, &start);
        assert!(msg.contains(name), "{msg}");
    }
    let msg = options_error(&DezsOptions { chains: 4, ..good.clone() }, &start);
    assert!(msg.contains("3 chains' starts for option `chains` = 4"), "{msg}");
    let small = Start { chains: start.chains.clone(), archive: start.archive[..2].to_vec() };
    assert!(options_error(&good, &small).contains("at least 3"));
    let mut wrong = start.clone();
    wrong.archive[4] = vec![0.0];
    assert!(options_error(&good, &wrong).contains("archive point 4 has 1 coordinates"));
}

/// BayesianTools' defaults.
#[test]
fn defaults_are_bayesiantools() {
    let o = DezsOptions::default();
    assert_eq!((o.chains, o.z_update_frequency, o.burnin, o.thin), (3, 1, 0, 1));
    assert_eq!((o.p_snooker, o.f, o.p_gamma1, o.eps_mult, o.eps_add), (0.1, 2.38, 0.1, 0.2, 0.0));
    let start = start_in_box(4, &o, 0.0, 1.0);
    assert_eq!((start.chains.len(), start.archive.len()), (3, 40));
    assert!(start.chains.iter().chain(&start.archive).flatten().all(|u| *u > 0.0 && *u < 1.0));
}
