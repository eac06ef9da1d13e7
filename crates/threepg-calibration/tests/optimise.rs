//! Adam and L-BFGS on functions with known optima, from one start and from many.

use threepg_calibration::adam::{self, AdamOptions};
use threepg_calibration::lbfgs::{self, LbfgsOptions};
use threepg_calibration::optimise::{self, Method, Stop, Stopping};
use threepg_calibration::CalibrationError;
use threepg_problem::{Bulk, FnObjective};
use threepg_testkit::analytic;

/// −Rosenbrock, to maximise: the optimum is 0 at (1, 1).
fn neg_rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
    let f = analytic::rosenbrock(x, g);
    g.iter_mut().for_each(|d| *d = -*d);
    -f
}

#[test]
fn lbfgs_finds_the_rosenbrock_optimum() {
    let objective = FnObjective::new(2, neg_rosenbrock);
    let o = lbfgs::maximize(&objective, &[-1.2, 1.0], &LbfgsOptions::default()).unwrap();
    assert!((o.x[0] - 1.0).abs() < 1e-6 && (o.x[1] - 1.0).abs() < 1e-6, "{:?}", o.x);
    assert!(o.value > -1e-12, "{}", o.value);
    assert!(matches!(o.stop, Stop::GradientNorm | Stop::RelativeChange), "{}", o.stop);
    assert!(o.iterations > 10 && o.iterations < 200, "{} iterations", o.iterations);
    assert!(o.evaluations >= o.iterations, "{} evaluations", o.evaluations);
}

/// A quartic bowl, −(x − 1)⁴ − (y + 0.5)⁴: its Hessian vanishes at the optimum, so L-BFGS
/// approaches it only linearly. With the gradient test off, it stops when the iterations of the
/// window (20) no longer raise the best value by more than 1e-10: near the optimum, with the
/// trace of the best value per iteration.
#[test]
fn lbfgs_stops_by_the_relative_change_over_its_window() {
    let objective = FnObjective::new(2, |x: &[f64], g: &mut [f64]| {
        let (a, b) = (x[0] - 1.0, x[1] + 0.5);
        g[0] = -4.0 * a.powi(3);
        g[1] = -4.0 * b.powi(3);
        -a.powi(4) - b.powi(4)
    });
    let stopping = Stopping { max_iterations: 1000, gradient_norm: 0.0, relative_change: 1e-10, ..Stopping::default() };
    let options = |stopping| LbfgsOptions { stopping, ..LbfgsOptions::default() };
    let o = lbfgs::maximize(&objective, &[-1.0, 1.0], &options(stopping)).unwrap();
    assert_eq!(o.stop, Stop::RelativeChange);
    assert!((o.x[0] - 1.0).abs() < 1e-2 && (o.x[1] + 0.5).abs() < 1e-2, "{:?}", o.x);
    assert_eq!(o.trace.len(), o.iterations + 1);
    assert!(o.trace.windows(2).all(|w| w[1] >= w[0]), "the best value never falls");
    assert_eq!(o.trace[0], -16.0 - 1.5f64.powi(4), "the value at the start");
    assert_eq!(*o.trace.last().unwrap(), o.value);
    // the window's iterations gained at most the tolerance, those one iteration before more
    let (n, w) = (o.trace.len(), stopping.window);
    assert_eq!(w, 20);
    assert!(o.trace[n - 1] - o.trace[n - 1 - w] <= 1e-10);
    assert!(o.trace[n - 2] - o.trace[n - 2 - w] > 1e-10);
    // a window of one step stops sooner
    let one = lbfgs::maximize(&objective, &[-1.0, 1.0], &options(Stopping { window: 1, ..stopping })).unwrap();
    assert_eq!(one.stop, Stop::RelativeChange);
    assert!(one.iterations < o.iterations, "{} and {}", one.iterations, o.iterations);
    let e = lbfgs::maximize(&objective, &[-1.0, 1.0], &options(Stopping { window: 0, ..stopping })).unwrap_err();
    assert!(e.to_string().contains("window"), "{e}");
}

#[test]
fn adam_climbs_a_gaussian_to_its_mode() {
    let (mu, sd) = ([1.5, -0.5, 3.0], [0.5, 1.0, 2.0]);
    let objective = FnObjective::new(3, move |x: &[f64], g: &mut [f64]| analytic::gaussian_logp(&mu, &sd, x, g));
    let options = AdamOptions {
        learning_rate: 0.05,
        stopping: Stopping { max_iterations: 5000, gradient_norm: 1e-8, ..Stopping::default() },
        ..AdamOptions::default()
    };
    let o = adam::maximize(&objective, &[0.0; 3], &options).unwrap();
    for (i, (x, mu)) in o.x.iter().zip(mu).enumerate() {
        assert!((x - mu).abs() < 1e-6, "coordinate {i}: {x}");
    }
    assert_eq!(o.stop, Stop::GradientNorm);
    assert_eq!(o.trace.len(), o.iterations + 1);
    // the objective rises overall (Adam is not monotone step by step, but it ends at the top)
    assert!(o.trace.last().unwrap() > &o.trace[0]);
    // the default learning rate (1e-3) moves each coordinate by about 1e-3 per step
    let slow =
        AdamOptions { stopping: Stopping { max_iterations: 100, ..Stopping::default() }, ..AdamOptions::default() };
    let o = adam::maximize(&objective, &[0.0; 3], &slow).unwrap();
    assert_eq!((o.stop, o.iterations, o.evaluations), (Stop::Iterations, 100, 101));
    assert!((o.x[0] - 0.1).abs() < 0.01, "{}", o.x[0]);
}

#[test]
fn adam_stops_by_budget_and_by_relative_change() {
    let objective = FnObjective::new(1, |x: &[f64], g: &mut [f64]| analytic::gaussian_logp(&[2.0], &[1.0], x, g));
    let budget = AdamOptions {
        learning_rate: 0.1,
        stopping: Stopping {
            max_iterations: 10_000,
            max_evaluations: 25,
            gradient_norm: 0.0,
            relative_change: 0.0,
            ..Stopping::default()
        },
        ..AdamOptions::default()
    };
    let o = adam::maximize(&objective, &[0.0], &budget).unwrap();
    assert_eq!((o.stop, o.evaluations), (Stop::Evaluations, 25));
    let change = AdamOptions {
        learning_rate: 0.1,
        stopping: Stopping {
            max_iterations: 10_000,
            relative_change: 1e-10,
            gradient_norm: 0.0,
            ..Stopping::default()
        },
        ..AdamOptions::default()
    };
    let o = adam::maximize(&objective, &[0.0], &change).unwrap();
    assert_eq!(o.stop, Stop::RelativeChange);
    assert!((o.x[0] - 2.0).abs() < 1e-3, "{}", o.x[0]);
}

/// A step into the region where the objective is not finite is undone: Adam ends at the edge,
/// never beyond it.
#[test]
fn adam_never_accepts_a_non_finite_point() {
    let objective = FnObjective::new(1, |x: &[f64], g: &mut [f64]| {
        g[0] = -2.0 * (x[0] - 2.0);
        if x[0] < 1.5 {
            -(x[0] - 2.0).powi(2)
        } else {
            f64::NAN
        }
    });
    let options = AdamOptions {
        learning_rate: 0.1,
        stopping: Stopping { max_iterations: 300, ..Stopping::default() },
        ..AdamOptions::default()
    };
    let o = adam::maximize(&objective, &[0.0], &options).unwrap();
    assert!(o.x[0] < 1.5 && o.x[0] > 1.4, "{}", o.x[0]);
    assert!(o.trace.iter().all(|v| v.is_finite()));
}

/// Two modes, the higher at 3: the best of many starts finds it; each start's result is the
/// same whatever the number of threads.
#[test]
fn multistart_keeps_every_start_and_names_the_best() {
    let objective = FnObjective::new(1, |x: &[f64], g: &mut [f64]| {
        let (mut ga, mut gb) = ([0.0], [0.0]);
        let a = 0.3f64.ln() + analytic::gaussian_logp(&[-2.0], &[0.7], x, &mut ga);
        let b = 0.7f64.ln() + analytic::gaussian_logp(&[3.0], &[0.7], x, &mut gb);
        let m = a.max(b);
        let (wa, wb) = ((a - m).exp(), (b - m).exp());
        g[0] = (wa * ga[0] + wb * gb[0]) / (wa + wb);
        m + (wa + wb).ln()
    });
    let starts: Vec<Vec<f64>> = (0..8).map(|i| vec![-5.0 + 1.3 * i as f64]).collect();
    let method = Method::Lbfgs(LbfgsOptions::default());
    let one = optimise::maximize(&objective, &starts, &method, &Bulk { threads: 1 });
    let two = optimise::maximize(&objective, &starts, &method, &Bulk { threads: 2 });
    assert_eq!(one.runs.len(), 8);
    for (a, b) in one.runs.iter().zip(&two.runs) {
        assert_eq!(a.as_ref().unwrap(), b.as_ref().unwrap());
    }
    let (i, best) = one.best().unwrap();
    assert!((best.x[0] - 3.0).abs() < 1e-5, "best {:?} from start {i}", best.x);
    assert!(
        one.runs.iter().any(|r| (r.as_ref().unwrap().x[0] + 2.0).abs() < 1e-4),
        "some start ends at the other mode"
    );
    assert_eq!(one.evaluations(), one.runs.iter().map(|r| r.as_ref().unwrap().evaluations).sum::<usize>());
    let adam = Method::Adam(AdamOptions { learning_rate: 0.05, ..AdamOptions::default() });
    let r = optimise::maximize(&objective, &starts, &adam, &Bulk::default());
    assert!((r.best().unwrap().1.x[0] - 3.0).abs() < 1e-3);
}

#[test]
fn bad_starts_and_options_are_errors() {
    let objective = FnObjective::new(1, |_: &[f64], g: &mut [f64]| {
        g[0] = 0.0;
        f64::NEG_INFINITY
    });
    let e = adam::maximize(&objective, &[0.0], &AdamOptions::default()).unwrap_err();
    assert!(matches!(e, CalibrationError::Start { .. }), "{e}");
    let e = lbfgs::maximize(&objective, &[0.0], &LbfgsOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("at the start (lbfgs)"), "{e}");
    let fine = FnObjective::new(1, |x: &[f64], g: &mut [f64]| analytic::gaussian_logp(&[0.0], &[1.0], x, g));
    let bad = AdamOptions { learning_rate: -1.0, ..AdamOptions::default() };
    assert!(adam::maximize(&fine, &[1.0], &bad).unwrap_err().to_string().contains("learning rate"));
    let bad = LbfgsOptions { memory: 0, ..LbfgsOptions::default() };
    assert!(lbfgs::maximize(&fine, &[1.0], &bad).unwrap_err().to_string().contains("memory"));
    let e = adam::maximize(&fine, &[1.0, 2.0], &AdamOptions::default()).unwrap_err();
    assert!(e.to_string().contains("2 coordinates"), "{e}");
}
