//! The Laplace approximation on densities whose mode and curvature are known.

use threepg_calibration::laplace::Laplace;
use threepg_calibration::lbfgs::LbfgsOptions;
use threepg_problem::FnObjective;
use threepg_testkit::analytic;

const MU: [f64; 2] = [1.0, -2.0];
const SD: [f64; 2] = [0.5, 3.0];
const RHO: f64 = 0.9;

fn moments(draws: &[Vec<f64>]) -> ([f64; 2], [f64; 2], f64) {
    let n = draws.len() as f64;
    let m = [0, 1].map(|q| draws.iter().map(|d| d[q]).sum::<f64>() / n);
    let s = [0, 1].map(|q| (draws.iter().map(|d| (d[q] - m[q]).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    let r = draws.iter().map(|d| (d[0] - m[0]) * (d[1] - m[1])).sum::<f64>() / ((n - 1.0) * s[0] * s[1]);
    (m, s, r)
}

/// A correlated Gaussian is its own Laplace approximation: the mode is the mean, the precision
/// the inverse covariance (central differences are exact on a quadratic), and the draws have the
/// Gaussian's moments.
#[test]
fn a_gaussian_is_its_own_laplace_approximation() {
    let objective =
        FnObjective::new(2, |x: &[f64], g: &mut [f64]| analytic::correlated_gaussian_logp(MU, SD, RHO, x, g));
    let laplace = Laplace::at_mode(&objective, &[0.0, 0.0], &LbfgsOptions::default()).unwrap();
    assert!(laplace.positive_definite);
    for (m, mu) in laplace.mode().iter().zip(MU) {
        assert!((m - mu).abs() < 1e-5, "mode {:?}", laplace.mode());
    }
    // the inverse of [[s0², ρ s0 s1], [ρ s0 s1, s1²]]
    let det = (1.0 - RHO * RHO) * SD[0] * SD[0] * SD[1] * SD[1];
    let want = [SD[1] * SD[1] / det, -RHO * SD[0] * SD[1] / det, -RHO * SD[0] * SD[1] / det, SD[0] * SD[0] / det];
    for (p, w) in laplace.precision.iter().zip(want) {
        assert!((p / w - 1.0).abs() < 1e-6, "precision {:?}, want {want:?}", laplace.precision);
    }
    let draws = laplace.draws(20_000, 3, 1);
    assert_eq!(draws, laplace.draws(20_000, 3, 1), "the seed gives the draws");
    assert_ne!(draws, laplace.draws(20_000, 3, 2));
    let (m, s, r) = moments(&draws);
    for q in 0..2 {
        assert!((m[q] - MU[q]).abs() < 5.0 * SD[q] / 20_000f64.sqrt(), "mean {q}: {}", m[q]);
        assert!((s[q] / SD[q] - 1.0).abs() < 0.03, "sd {q}: {}", s[q]);
    }
    assert!((r - RHO).abs() < 0.01, "correlation {r}");
}

/// −(x − 1)²/2 does not depend on y (as a parameter the observations do not inform): −H =
/// diag(1, 0) is not positive definite, so the draws take x's variance 1 from the diagonal and
/// the unit fallback for y, around the y of the start, independently.
#[test]
fn a_flat_direction_falls_back_to_the_diagonal() {
    let objective = FnObjective::new(2, |x: &[f64], g: &mut [f64]| {
        g[0] = -(x[0] - 1.0);
        g[1] = 0.0;
        -0.5 * (x[0] - 1.0).powi(2)
    });
    let laplace = Laplace::at_mode(&objective, &[-2.0, 1.5], &LbfgsOptions::default()).unwrap();
    assert!(!laplace.positive_definite);
    assert_eq!(laplace.mode()[1], 1.5);
    assert!((laplace.mode()[0] - 1.0).abs() < 1e-6, "{:?}", laplace.mode());
    assert!((laplace.precision[0] - 1.0).abs() < 1e-6, "{:?}", laplace.precision);
    assert_eq!(laplace.precision[1..], [0.0; 3]);
    let (m, s, r) = moments(&laplace.draws(20_000, 1, 0));
    assert!((m[0] - 1.0).abs() < 0.04 && (m[1] - 1.5).abs() < 0.04, "{m:?}");
    assert!((s[0] - 1.0).abs() < 0.03 && (s[1] - 1.0).abs() < 0.03, "{s:?}");
    assert!(r.abs() < 0.03, "correlation {r}");
}
