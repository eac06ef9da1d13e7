//! DGSM: analytic ν of Ishigami and of a linear function, the bound on total Sobol indices,
//! flat factors, non-finite points, bad arguments.

use std::f64::consts::PI;
use threepg_sensitivity::dgsm::{analyze, sample, DgsmOptions, DgsmSampling};
use threepg_sensitivity::{testfns, BootstrapOptions, Error, Factor, Matrix, Problem};

fn gradients(x: &Matrix, g: impl Fn(&[f64]) -> Vec<f64>) -> Matrix {
    Matrix::from_rows(&x.iter_rows().map(g).collect::<Vec<_>>()).unwrap()
}

#[test]
fn ishigami_nu_matches_the_analytic_values() {
    let problem = Problem::new((1..=3).map(|i| Factor::new(format!("x{i}"), -PI, PI)).collect()).unwrap();
    let exact = testfns::ishigami_nu(7.0, 0.1);
    let (_, st) = testfns::ishigami_indices(7.0, 0.1);
    for sampling in [DgsmSampling::Sobol, DgsmSampling::Uniform] {
        let x = sample(&problem, &DgsmOptions { n: 1 << 14, sampling, seed: 3 }).unwrap();
        let y = x.evaluate(1, |x| vec![testfns::ishigami(x, 7.0, 0.1)]).unwrap();
        let g = gradients(&x, |x| testfns::ishigami_gradient(x, 7.0, 0.1).to_vec());
        let d = &analyze(&problem, &x, &y, &[g], &BootstrapOptions::default()).unwrap().objectives[0];
        for i in 0..3 {
            let error = (d.nu[i] - exact[i]).abs();
            assert!(error <= d.nu_conf[i], "{sampling:?} nu[{i}] = {} vs {} (CI {})", d.nu[i], exact[i], d.nu_conf[i]);
            // Quasi-random points integrate these smooth functions far better than random ones.
            let close = if sampling == DgsmSampling::Sobol { 1e-4 } else { 0.03 };
            assert!(error <= close * exact[i], "{sampling:?} nu[{i}] = {} vs {}", d.nu[i], exact[i]);
            assert!((d.nu_scaled[i] - 4.0 * d.nu[i]).abs() < 1e-12 * d.nu[i], "(2π)²/π² = 4");
            // The bound holds for the true total indices.
            assert!(d.st_upper[i] >= st[i], "{sampling:?} ST_upper[{i}] = {} < ST = {}", d.st_upper[i], st[i]);
        }
        assert!(d.flat.is_empty());
        assert_eq!((d.points_used, d.points_dropped), (1 << 14, 0));
    }
}

#[test]
fn linear_function_gives_exact_nu_and_the_twelve_over_pi_squared_bound() {
    // f = Σ c_i x_i: ν_i = c_i^2 at every point; ST_i = c_i^2 w_i^2 / 12 / V, and the bound is
    // c_i^2 w_i^2 / π^2 / Var(f): ST_upper / ST → 12 / π^2. x3 does not enter: flat.
    let problem =
        Problem::new(vec![Factor::new("a", 0.0, 2.0), Factor::new("b", -1.0, 4.0), Factor::new("c", 5.0, 6.0)])
            .unwrap();
    let c = [3.0, -0.5, 0.0];
    let x = sample(&problem, &DgsmOptions { n: 4096, ..Default::default() }).unwrap();
    let y = x.evaluate(1, |x| vec![x.iter().zip(&c).map(|(x, c)| x * c).sum()]).unwrap();
    let g = gradients(&x, |_| c.to_vec());
    let d = &analyze(&problem, &x, &y, &[g], &BootstrapOptions::default()).unwrap().objectives[0];
    let w: Vec<f64> = problem.factors().iter().map(Factor::width).collect();
    let v: f64 = (0..3).map(|i| c[i] * c[i] * w[i] * w[i] / 12.0).sum();
    for i in 0..3 {
        assert!((d.nu[i] - c[i] * c[i]).abs() <= 1e-12 * c[i] * c[i], "nu[{i}] = {}", d.nu[i]);
        assert_eq!(d.nu_conf[i], 0.0);
        assert!((d.nu_scaled[i] - c[i] * c[i] * w[i] * w[i] / (PI * PI)).abs() < 1e-12);
        let st = c[i] * c[i] * w[i] * w[i] / 12.0 / v;
        if st > 0.0 {
            assert!(
                (d.st_upper[i] / st - 12.0 / (PI * PI)).abs() < 0.01,
                "ST_upper[{i}] / ST = {}",
                d.st_upper[i] / st
            );
        }
    }
    assert!((d.variance - v).abs() < 0.01 * v);
    assert_eq!(d.flat, vec![2]);
    assert_eq!(d.st_upper[2], 0.0);
}

#[test]
fn non_finite_points_are_dropped_and_shapes_are_checked() {
    let problem = Problem::new(vec![Factor::new("a", 0.0, 1.0), Factor::new("b", 0.0, 1.0)]).unwrap();
    let x = sample(&problem, &DgsmOptions { n: 100, sampling: DgsmSampling::Uniform, seed: 1 }).unwrap();
    let mut y = x.evaluate(1, |x| vec![x[0] * x[0] + x[1]]).unwrap().column(0);
    let mut g: Vec<Vec<f64>> = x.iter_rows().map(|x| vec![2.0 * x[0], 1.0]).collect();
    y[4] = f64::NAN;
    g[7][0] = f64::INFINITY;
    let b = BootstrapOptions::default();
    let gm = Matrix::from_rows(&g).unwrap();
    let d =
        &analyze(&problem, &x, &Matrix::from_column(y.clone()), std::slice::from_ref(&gm), &b).unwrap().objectives[0];
    assert_eq!((d.points_used, d.points_dropped), (98, 2));
    assert!(d.nu.iter().all(|v| v.is_finite()));
    assert_eq!(d.nu[1], 1.0);
    let ym = Matrix::from_column(y);
    assert!(matches!(analyze(&problem, &x, &ym, &[], &b), Err(Error::ShapeMismatch { expected: 1, found: 0, .. })));
    assert!(matches!(analyze(&problem, &x, &ym, &[Matrix::zeros(100, 3)], &b), Err(Error::ShapeMismatch { .. })));
    assert!(matches!(
        sample(&problem, &DgsmOptions { n: 1, ..Default::default() }),
        Err(Error::TooSmall { value: 1, .. })
    ));
    // Points are in the box.
    assert!(x.iter_rows().all(|r| r.iter().all(|&v| (0.0..1.0).contains(&v))));
}
