//! Sobol: the Saltelli design's layout, analytic indices of Ishigami and Sobol-G within the
//! bootstrap intervals, non-finite outputs, warnings, bad arguments, thread-count independence.

use std::f64::consts::PI;
use threepg_sensitivity::sobol::{analyze, sample, SobolOptions, Warning};
use threepg_sensitivity::{testfns, BootstrapOptions, Error, Factor, Matrix, Problem};

/// Bitwise equality of results that hold NaN (the lower triangle of `s2`): their `Debug` forms
/// print every number in its shortest round-trip form.
fn same<T: std::fmt::Debug>(a: &T, b: &T) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn ishigami_problem() -> Problem {
    Problem::new((1..=3).map(|i| Factor::new(format!("x{i}"), -PI, PI)).collect()).unwrap()
}

const SOBOL_G_A: [f64; 8] = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0, 99.0, 99.0];

fn sobol_g_problem() -> Problem {
    Problem::new((1..=8).map(|i| Factor::new(format!("x{i}"), 0.0, 1.0)).collect()).unwrap()
}

/// Asserts that `estimate` is within its confidence half-width `conf` (and `close`) of `exact`.
fn assert_within(what: &str, estimate: f64, conf: f64, exact: f64, close: f64) {
    let error = (estimate - exact).abs();
    assert!(
        error <= conf,
        "{what}: estimate {estimate:.5}, exact {exact:.5}, error {error:.2e} > CI half-width {conf:.2e}"
    );
    assert!(error <= close, "{what}: estimate {estimate:.5}, exact {exact:.5}, error {error:.2e} > {close}");
}

#[test]
fn design_has_salibs_layout_in_the_box() {
    let problem =
        Problem::new(vec![Factor::new("a", -1.0, 1.0), Factor::new("b", 10.0, 20.0), Factor::new("c", 0.0, 1e-3)])
            .unwrap();
    let k = 3;
    for second_order in [true, false] {
        let d = sample(&problem, &SobolOptions { n: 64, second_order, seed: 1, ..Default::default() }).unwrap();
        let step = if second_order { 2 * k + 2 } else { k + 2 };
        assert_eq!((d.x.rows(), d.x.cols()), (64 * step, k));
        assert!(d.warnings.is_empty());
        for p in 0..64 {
            let (a, b) = (d.x.row(p * step), d.x.row(p * step + step - 1));
            for i in 0..k {
                let ab = d.x.row(p * step + 1 + i);
                for j in 0..k {
                    assert_eq!(ab[j], if i == j { b[j] } else { a[j] });
                    if second_order {
                        assert_eq!(d.x.row(p * step + 1 + k + i)[j], if i == j { a[j] } else { b[j] });
                    }
                }
            }
        }
        for (j, f) in problem.factors().iter().enumerate() {
            let column = d.x.column(j);
            assert!(column.iter().all(|&v| v >= f.min && v < f.max));
            // 64 points of a (0, m, s)-net in 1-D: one A value in each 1/64 of the range.
            let mut seen = [false; 64];
            for p in 0..64 {
                seen[((d.x.get(p * step, j) - f.min) / f.width() * 64.0) as usize] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
    }
}

#[test]
fn sample_size_not_a_power_of_two_is_a_warning() {
    let problem = ishigami_problem();
    let d = sample(&problem, &SobolOptions { n: 1000, second_order: false, ..Default::default() }).unwrap();
    assert_eq!(d.warnings, vec![Warning::NotPowerOfTwo { n: 1000 }]);
    let y = d.x.evaluate(1, |x| vec![testfns::ishigami(x, 7.0, 0.1)]).unwrap();
    let result = analyze(&problem, &d.x, &y, false, &BootstrapOptions::default()).unwrap();
    assert_eq!(result.warnings, vec![Warning::NotPowerOfTwo { n: 1000 }]);
}

#[test]
fn ishigami_indices_match_the_analytic_values() {
    // N = 2^13 base points, first, total and second order, 1000 bootstrap resamples.
    let problem = ishigami_problem();
    let d =
        sample(&problem, &SobolOptions { n: 1 << 13, second_order: true, seed: 2024, ..Default::default() }).unwrap();
    let y = d.x.evaluate(1, |x| vec![testfns::ishigami(x, 7.0, 0.1)]).unwrap();
    let s =
        &analyze(&problem, &d.x, &y, true, &BootstrapOptions { seed: 1, ..Default::default() }).unwrap().objectives[0];
    let (s1, st) = testfns::ishigami_indices(7.0, 0.1);
    for i in 0..3 {
        assert_within(&format!("S1[{i}]"), s.s1[i], s.s1_conf[i], s1[i], 0.02);
        assert_within(&format!("ST[{i}]"), s.st[i], s.st_conf[i], st[i], 0.02);
    }
    // The only interaction is x1-x3: S13 = ST3.
    let s2 = s.s2.as_ref().unwrap();
    let c2 = s.s2_conf.as_ref().unwrap();
    for (i, j, exact) in [(0, 1, 0.0), (0, 2, st[2]), (1, 2, 0.0)] {
        assert_within(&format!("S2[{i},{j}]"), s2.get(i, j), c2.get(i, j), exact, 0.05);
    }
    assert!(s2.get(1, 0).is_nan() && s2.get(0, 0).is_nan());
    assert_eq!((s.base_rows_used, s.base_rows_dropped, s.nonfinite_outputs), (1 << 13, 0, 0));
}

#[test]
fn sobol_g_indices_match_the_analytic_values() {
    let problem = sobol_g_problem();
    let d =
        sample(&problem, &SobolOptions { n: 1 << 12, second_order: false, seed: 77, ..Default::default() }).unwrap();
    let y = d.x.evaluate(1, |x| vec![testfns::sobol_g(x, &SOBOL_G_A)]).unwrap();
    let s =
        &analyze(&problem, &d.x, &y, false, &BootstrapOptions { seed: 3, ..Default::default() }).unwrap().objectives[0];
    let (s1, st) = testfns::sobol_g_indices(&SOBOL_G_A);
    assert!(s.s2.is_none());
    for i in 0..8 {
        assert_within(&format!("S1[{i}]"), s.s1[i], s.s1_conf[i], s1[i], 0.02);
        assert_within(&format!("ST[{i}]"), s.st[i], s.st_conf[i], st[i], 0.02);
    }
}

#[test]
fn unscrambled_design_also_estimates_the_indices() {
    let problem = sobol_g_problem();
    let d = sample(&problem, &SobolOptions { n: 1 << 12, second_order: false, scramble: false, seed: 0 }).unwrap();
    assert_eq!(d.x.row(0), &[0.0; 8]);
    let y = d.x.evaluate(1, |x| vec![testfns::sobol_g(x, &SOBOL_G_A)]).unwrap();
    let s = &analyze(&problem, &d.x, &y, false, &BootstrapOptions::default()).unwrap().objectives[0];
    let (s1, st) = testfns::sobol_g_indices(&SOBOL_G_A);
    for i in 0..8 {
        assert!((s.s1[i] - s1[i]).abs() < 0.03 && (s.st[i] - st[i]).abs() < 0.03, "{i}: {s:?}");
    }
}

#[test]
fn non_finite_outputs_drop_their_base_rows() {
    let problem = ishigami_problem();
    let d = sample(&problem, &SobolOptions { n: 256, second_order: false, seed: 5, ..Default::default() }).unwrap();
    let mut y: Vec<f64> = d.x.iter_rows().map(|x| testfns::ishigami(x, 7.0, 0.1)).collect();
    let step = 5;
    y[3] = f64::NAN; // base row 0
    y[step * 10] = f64::INFINITY; // base row 10
    y[step * 10 + 1] = f64::NAN; // base row 10 again
    let with_gaps =
        analyze(&problem, &d.x, &Matrix::from_column(y.clone()), false, &BootstrapOptions::default()).unwrap();
    let s = &with_gaps.objectives[0];
    assert_eq!((s.nonfinite_outputs, s.base_rows_dropped, s.base_rows_used), (3, 2, 254));
    assert!(s.s1.iter().chain(&s.st).all(|v| v.is_finite()));
    // The same as analysing the design without those base rows.
    let keep: Vec<usize> = (0..256).filter(|&p| p != 0 && p != 10).collect();
    let rows: Vec<&[f64]> =
        keep.iter().flat_map(|&p| (0..step).map(move |r| p * step + r)).map(|i| d.x.row(i)).collect();
    let values: Vec<f64> = keep.iter().flat_map(|&p| (0..step).map(move |r| p * step + r)).map(|i| y[i]).collect();
    let reduced = analyze(
        &problem,
        &Matrix::from_rows(&rows).unwrap(),
        &Matrix::from_column(values),
        false,
        &BootstrapOptions::default(),
    )
    .unwrap();
    assert_eq!(reduced.objectives[0].s1, s.s1);
    assert_eq!(reduced.objectives[0].st, s.st);
}

#[test]
fn several_objectives_at_once_equal_one_at_a_time() {
    let problem = ishigami_problem();
    let d = sample(&problem, &SobolOptions { n: 128, seed: 6, ..Default::default() }).unwrap();
    let both = d.x.evaluate(2, |x| vec![testfns::ishigami(x, 7.0, 0.1), x[0] + x[1] * x[2]]).unwrap();
    let b = BootstrapOptions::default();
    let together = analyze(&problem, &d.x, &both, true, &b).unwrap();
    for o in 0..2 {
        let alone = analyze(&problem, &d.x, &Matrix::from_column(both.column(o)), true, &b).unwrap();
        assert!(same(&alone.objectives[0], &together.objectives[o]), "objective {o}");
    }
    // A constant objective has zero indices (SALib's convention for constant outputs).
    let constant = Matrix::from_column(vec![3.0; d.x.rows()]);
    let c = &analyze(&problem, &d.x, &constant, true, &b).unwrap().objectives[0];
    assert!(c.s1.iter().chain(&c.st).chain(&c.s1_conf).all(|&v| v == 0.0));
}

#[test]
fn bad_arguments_are_errors() {
    let problem = ishigami_problem();
    assert!(matches!(
        sample(&problem, &SobolOptions { n: 1, ..Default::default() }),
        Err(Error::TooSmall { value: 1, .. })
    ));
    let d = sample(&problem, &SobolOptions { n: 8, second_order: false, ..Default::default() }).unwrap();
    let b = BootstrapOptions::default();
    let y = Matrix::zeros(d.x.rows(), 1);
    // Read as a second-order design, the 40 rows are 5 blocks of 2k + 2 = 8, but not A, AB_i, BA_i, B.
    assert!(matches!(analyze(&problem, &d.x, &y, true, &b), Err(Error::NotASaltelliBlock { .. })));
    assert!(matches!(analyze(&problem, &d.x, &Matrix::zeros(7, 1), false, &b), Err(Error::ShapeMismatch { .. })));
    let rows: Vec<&[f64]> = d.x.iter_rows().take(39).collect();
    let short = Matrix::from_rows(&rows).unwrap();
    assert!(matches!(
        analyze(&problem, &short, &Matrix::zeros(39, 1), false, &b),
        Err(Error::ShapeMismatch { found: 39, .. })
    ));
    assert!(matches!(
        analyze(&problem, &d.x, &y, false, &BootstrapOptions { conf_level: 0.0, ..b }),
        Err(Error::InvalidConfLevel(_))
    ));
    let nan = Matrix::from_column(vec![f64::NAN; d.x.rows()]);
    assert!(matches!(analyze(&problem, &d.x, &nan, false, &b), Err(Error::TooFewValid { valid: 0, .. })));
    let many = Problem::new((0..600).map(|i| Factor::new(format!("x{i}"), 0.0, 1.0)).collect()).unwrap();
    assert!(sample(&many, &SobolOptions { n: 2, ..Default::default() }).is_ok());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let problem = sobol_g_problem();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            let d = sample(&problem, &SobolOptions { n: 256, seed: 11, ..Default::default() }).unwrap();
            let y = d.x.evaluate(1, |x| vec![testfns::sobol_g(x, &SOBOL_G_A)]).unwrap();
            analyze(&problem, &d.x, &y, true, &BootstrapOptions::default()).unwrap()
        })
    };
    assert!(same(&run(1), &run(4)));
}
