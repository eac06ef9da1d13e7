//! NUTS (nuts-rs) on densities with known moments; draws reproducible from the seed.

use threepg_calibration::nuts::{self, MassMatrix, NutsOptions};
use threepg_calibration::Draws;
use threepg_problem::{Bulk, Factor, FnObjective, Objective, ParameterSpace, Posterior};
use threepg_testkit::analytic;

fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("x{i}")).collect()
}

fn pooled(d: &Draws, q: usize) -> Vec<f64> {
    d.quantity(q).concat()
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
}

const MU: [f64; 2] = [1.0, -2.0];
const SD: [f64; 2] = [0.5, 3.0];
const RHO: f64 = 0.9;

fn correlated() -> FnObjective<impl Fn(&[f64], &mut [f64]) -> f64 + Sync> {
    FnObjective::new(2, |x: &[f64], g: &mut [f64]| analytic::correlated_gaussian_logp(MU, SD, RHO, x, g))
}

/// A Gaussian with correlation 0.99, where a diagonal mass matrix cannot align the momentum
/// with the long axis: the low-rank mass matrix recovers the same moments (means within 5
/// Monte Carlo errors, standard deviations and correlation within 10 % and 0.01) with fewer than
/// half the leapfrog steps per draw.
#[test]
fn the_low_rank_mass_matrix_follows_a_correlation_in_fewer_steps() {
    const RHO: f64 = 0.99;
    let objective =
        FnObjective::new(2, |x: &[f64], g: &mut [f64]| analytic::correlated_gaussian_logp(MU, SD, RHO, x, g));
    let starts = vec![vec![0.1, 0.2], vec![-0.3, 1.0], vec![2.0, -1.0], vec![0.5, 0.5]];
    let steps = |mass_matrix| {
        let options = NutsOptions { tune: 500, seed: 5, mass_matrix, ..NutsOptions::default() };
        let run = nuts::sample(&objective, &names(2), &starts, &options, &Bulk::default(), &|_| {}).unwrap();
        let (x, y) = (pooled(&run.draws, 0), pooled(&run.draws, 1));
        let ((mx, sx), (my, sy)) = (mean_sd(&x), mean_sd(&y));
        for (q, (m, s)) in [(mx, sx), (my, sy)].into_iter().enumerate() {
            assert!((m - MU[q]).abs() < 5.0 * SD[q] / 1000f64.sqrt(), "{mass_matrix:?}: mean {q}: {m}");
            assert!((s / SD[q] - 1.0).abs() < 0.1, "{mass_matrix:?}: sd {q}: {s}");
        }
        let r = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum::<f64>() / ((x.len() - 1) as f64 * sx * sy);
        assert!((r - RHO).abs() < 0.01, "{mass_matrix:?}: correlation {r}");
        let n: Vec<f64> = run.draws.chains.iter().flat_map(|c| c.stat("n_steps").unwrap().to_vec()).collect();
        n.iter().sum::<f64>() / n.len() as f64
    };
    let (diag, low_rank) = (steps(MassMatrix::Diag), steps(MassMatrix::LowRank));
    assert!(low_rank < 0.5 * diag, "leapfrog steps per draw: low rank {low_rank}, diagonal {diag}");
}

/// 4 chains x 1000 draws of a strongly correlated Gaussian: means within 5 Monte Carlo
/// standard errors of the truth (taking the draws as at least 1,000 effective), standard
/// deviations and the correlation within 10 %.
#[test]
fn nuts_recovers_a_correlated_gaussian() {
    let options = NutsOptions { tune: 500, seed: 7, ..NutsOptions::default() };
    let starts = vec![vec![0.1, 0.2], vec![-0.3, 1.0], vec![2.0, -1.0], vec![0.5, 0.5]];
    let run = nuts::sample(&correlated(), &names(2), &starts, &options, &Bulk::default(), &|_| {}).unwrap();
    assert_eq!(run.draws.chains.len(), 4);
    assert_eq!(run.draws.draws(), 1000);
    let (x, y) = (pooled(&run.draws, 0), pooled(&run.draws, 1));
    for (q, v) in [&x, &y].into_iter().enumerate() {
        let (m, s) = mean_sd(v);
        assert!((m - MU[q]).abs() < 5.0 * SD[q] / 1000f64.sqrt(), "mean {q}: {m}");
        assert!((s / SD[q] - 1.0).abs() < 0.1, "sd {q}: {s}");
    }
    let ((mx, sx), (my, sy)) = (mean_sd(&x), mean_sd(&y));
    let r = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum::<f64>() / ((x.len() - 1) as f64 * sx * sy);
    assert!((r - RHO).abs() < 0.03, "correlation {r}");
    assert!(run.divergences.iter().all(|&d| d == 0), "{:?}", run.divergences);
    // each draw's recorded log density is the density at that draw
    let objective = correlated();
    for chain in &run.draws.chains {
        for (d, lp) in chain.log_density.iter().enumerate().step_by(97) {
            assert_eq!(*lp, objective.value(&chain.values[2 * d..2 * d + 2]).unwrap());
        }
        for stat in ["diverging", "step_size", "n_steps"] {
            assert_eq!(chain.stat(stat).unwrap().len(), 1000, "{stat}");
        }
    }
    assert!(run.evaluations > 8000, "{} evaluations", run.evaluations);
}

#[test]
fn nuts_draws_depend_on_the_seed_only() {
    let options = NutsOptions { chains: 3, tune: 100, draws: 100, seed: 11, ..NutsOptions::default() };
    let starts = vec![vec![0.1, 0.2], vec![-0.3, 1.0], vec![2.0, -1.0]];
    let run = |threads| nuts::sample(&correlated(), &names(2), &starts, &options, &Bulk { threads }, &|_| {}).unwrap();
    let (one, two) = (run(1), run(2));
    assert_eq!(one.draws, two.draws);
    let other = NutsOptions { seed: 12, ..options };
    let three = nuts::sample(&correlated(), &names(2), &starts, &other, &Bulk::default(), &|_| {}).unwrap();
    assert_ne!(one.draws.chains[0].values, three.draws.chains[0].values);
}

/// A bounded uniform prior through the logit transform: draws mapped back stay in the box
/// with the uniform's mean and standard deviation.
#[test]
fn nuts_samples_a_box_through_its_transform() {
    let space =
        ParameterSpace::new(vec![Factor::uniform("a", 2.0, 1.0, 3.0), Factor::uniform("b", 0.5, 0.0, 1.0)]).unwrap();
    let flat = FnObjective::new(2, |_: &[f64], g: &mut [f64]| {
        g.fill(0.0);
        0.0
    });
    let posterior = Posterior::new(&space, flat);
    let options = NutsOptions { chains: 2, tune: 300, draws: 1000, seed: 3, ..NutsOptions::default() };
    let starts = vec![vec![0.3, -0.2], vec![-0.4, 0.6]];
    let run = nuts::sample(&posterior, &names(2), &starts, &options, &Bulk::default(), &|_| {}).unwrap();
    let x: Vec<Vec<f64>> = run.draws.points().iter().map(|z| space.from_unbounded(z)).collect();
    assert!(x.iter().all(|p| (1.0..=3.0).contains(&p[0]) && (0.0..=1.0).contains(&p[1])));
    let a: Vec<f64> = x.iter().map(|p| p[0]).collect();
    let (m, s) = mean_sd(&a);
    assert!((m - 2.0).abs() < 0.1, "mean {m}");
    assert!((s - 2.0 / 12f64.sqrt()).abs() < 0.06, "sd {s}");
}

#[test]
fn nuts_reports_progress_and_rejects_bad_starts() {
    let options = NutsOptions { chains: 2, tune: 20, draws: 30, seed: 1, ..NutsOptions::default() };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    // the draws as the progress reports them, per chain (for a running R-hat)
    let seen = std::sync::Mutex::new(vec![Vec::new(), Vec::new()]);
    let progress = |p: nuts::NutsProgress| {
        assert!(p.chain < 2 && p.done <= 50 && p.tuning == (p.done <= 20));
        assert_eq!(p.draw.is_some(), !p.tuning);
        if let Some(d) = p.draw {
            seen.lock().unwrap()[p.chain].extend_from_slice(d);
        }
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let starts = vec![vec![0.1, 0.2], vec![-0.3, 1.0]];
    let run = nuts::sample(&correlated(), &names(2), &starts, &options, &Bulk::default(), &progress).unwrap();
    assert_eq!(calls.into_inner(), 100);
    let seen = seen.into_inner().unwrap();
    for (c, chain) in run.draws.chains.iter().enumerate() {
        assert_eq!(chain.values, seen[c], "chain {c}");
    }
    let table = threepg_calibration::summary::Summary::new(&run.draws);
    let worst = table.rows.iter().map(|r| r.r_hat).fold(f64::NEG_INFINITY, f64::max);
    assert!(worst.is_finite() && worst > 0.9);
    assert_eq!(threepg_calibration::summary::Summary::max_r_hat(&run.draws), worst);
    let mut short = run.draws.clone();
    short.chains.iter_mut().for_each(|c| c.values.truncate(3 * 2));
    assert!(threepg_calibration::summary::Summary::max_r_hat(&short).is_nan());
    let e = nuts::sample(&correlated(), &names(2), &starts[..1], &options, &Bulk::default(), &|_| {}).unwrap_err();
    assert!(e.to_string().contains("2 chains need 2 starts"), "{e}");
    let nan = FnObjective::new(2, |_: &[f64], g: &mut [f64]| {
        g.fill(0.0);
        f64::NAN
    });
    let e = nuts::sample(&nan, &names(2), &starts, &options, &Bulk::default(), &|_| {}).unwrap_err();
    assert!(e.to_string().starts_with("at the start (chain 0)"), "{e}");
}
