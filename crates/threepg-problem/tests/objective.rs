//! The objective interface on plain functions (Rosenbrock, a Gaussian) and on 3-PG (the
//! built-in example): values, gradients against finite differences, bulk evaluation bitwise
//! equal to single evaluations whatever the bulk and the thread count, recoverable failures
//! with NaN gradients, and factor names checked with a "did you mean".

use threepg_core::{Inputs, RunOptions, Var};
use threepg_diff::{LogLikelihood, Objective as Target, Observation};
use threepg_problem::*;
use threepg_testkit::{analytic, fixtures, rng::rng};

fn rosenbrock() -> FnObjective<impl Fn(&[f64], &mut [f64]) -> f64 + Sync> {
    FnObjective::new(3, analytic::rosenbrock)
}

fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= rel * x.abs().max(y.abs()).max(1e-8), "{what}[{i}]: {x} vs {y}");
    }
}

/// Points `n × dim` with coordinates uniform in the box of `space` (seeded).
fn points(space: &ParameterSpace, n: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::RngExt;
    let mut r = rng(seed, 0);
    (0..n).map(|_| space.from_unit(&(0..space.dim()).map(|_| r.random::<f64>()).collect::<Vec<_>>())).collect()
}

#[test]
fn plain_function_values_gradients_and_bulk() {
    let f = rosenbrock();
    let mut g = [0.0; 3];
    assert_eq!(f.value_and_gradient(&[1.0, 1.0, 1.0], &mut g).unwrap(), 0.0);
    assert_eq!(g, [0.0; 3]);
    let x = [-1.2, 1.0, 0.8];
    let v = f.value_and_gradient(&x, &mut g).unwrap();
    assert_eq!(v, f.value(&x).unwrap());
    let fd = analytic::finite_differences(&mut |p| f.value(p).unwrap(), &x, 1e-6);
    assert_close(&g, &fd, 1e-7, "rosenbrock gradient");
    let pts: Vec<Vec<f64>> = (0..37).map(|i| vec![0.1 * i as f64, 1.0, -0.5]).collect();
    let bulk = f.values(&pts, &Bulk { threads: 2 });
    for (p, b) in pts.iter().zip(&bulk) {
        assert_eq!(b.as_ref().unwrap().to_bits(), f.value(p).unwrap().to_bits());
    }
    assert_eq!(f.value(&[1.0]), Err(EvalError::Dimension { expected: 3, got: 1 }));
    // a NaN value: recoverable, NaN gradient
    let e = f.value_and_gradient(&[f64::NAN, 1.0, 1.0], &mut g).unwrap_err();
    assert!(e.is_recoverable(), "{e}");
    assert!(g.iter().all(|d| d.is_nan()), "{g:?}");
    assert!(!EvalError::Dimension { expected: 3, got: 1 }.is_recoverable());
}

#[test]
fn posterior_gradient_on_unbounded_coordinates() {
    let space = ParameterSpace::new(vec![
        Factor { prior: Prior::TruncatedNormal { mean: 0.5, sd: 1.0 }, ..Factor::uniform("a", 0.0, -1.0, 2.0) },
        Factor::uniform("b", 3.0, 0.0, 10.0),
    ])
    .unwrap();
    let likelihood =
        FnObjective::new(2, |x: &[f64], g: &mut [f64]| analytic::gaussian_logp(&[0.2, 4.0], &[0.5, 2.0], x, g));
    let post = Posterior::new(&space, likelihood);
    let z = [0.3, -0.7];
    let mut g = [0.0; 2];
    let v = post.value_and_gradient(&z, &mut g).unwrap();
    let x = space.from_unbounded(&z);
    let mut lg = [0.0; 2];
    let want =
        analytic::gaussian_logp(&[0.2, 4.0], &[0.5, 2.0], &x, &mut lg) + space.log_prior(&x) + space.log_jacobian(&z);
    assert!((v - want).abs() < 1e-12, "{v} vs {want}");
    let fd = analytic::finite_differences(&mut |p| post.value(p).unwrap(), &z, 1e-6);
    assert_close(&g, &fd, 1e-7, "posterior gradient");
    let bulk = post.values(&[z.to_vec(), vec![0.0, 0.0]], &Bulk::default());
    assert_eq!(bulk[0].as_ref().unwrap().to_bits(), v.to_bits());
}

/// A log-likelihood of yearly dbh, height and stem biomass observations (the example's own
/// output at other parameters), with standard deviations as factors.
fn likelihood_target(inputs: &Inputs<f64>) -> Target {
    let mut truth = inputs.clone();
    truth.species[0].parameters.alphaCx = 0.05;
    let mut out = threepg_core::FullOutput::new();
    threepg_core::run(&truth, &RunOptions::default(), &mut out);
    let vars = [Var::dbh, Var::height, Var::biom_stem];
    let mut at = |m: usize, v: Var| out.get(m, 0, v).unwrap();
    let observations = fixtures::yearly_observations(inputs, 0, &vars, &mut at)
        .into_iter()
        .map(|(date, species, variable, value)| Observation { date, species, variable, value })
        .collect();
    Target::LogLikelihood(LogLikelihood {
        observations,
        sigmas: vec![(Var::dbh, 3.0), (Var::height, 3.0), (Var::biom_stem, 5.0)],
    })
}

const SPACE: &str = "param_name,default,min,max
alphaCx,0.06,0.02,0.09
pFS20,0.14,0.05,0.8
initial:biom_stem,80,40,120
site:asw_max,160,100,200
err_dbh,3,0.5,15
leafgrow,0,,
";

fn stand() -> (ParameterSpace, StandObjective, Inputs<f64>, Target) {
    let inputs = fixtures::example();
    let target = likelihood_target(&inputs);
    let space = ParameterSpace::from_csv(SPACE, "space.csv").unwrap();
    let f = StandObjective::new(&inputs, &target, &space).unwrap();
    (space, f, inputs, target)
}

#[test]
fn stand_value_is_the_models_and_gradient_matches_finite_differences() {
    let (space, f, inputs, target) = stand();
    let x = space.defaults();
    // the value is the f64 model's at the point, bit for bit
    let mut i = inputs.clone();
    let mut t = target.clone();
    i.species[0].parameters.alphaCx = 0.06;
    i.species[0].parameters.pFS20 = 0.14;
    t.set_sigma(Var::dbh, 3.0);
    let want = threepg_diff::value(&i, &RunOptions::default(), &t);
    assert_eq!(f.value(&x).unwrap().to_bits(), want.to_bits());
    let mut g = vec![0.0; space.dim()];
    let v = f.value_and_gradient(&x, &mut g).unwrap();
    assert_eq!(v.to_bits(), want.to_bits());
    let fd = analytic::finite_differences(&mut |p| f.value(p).unwrap(), &x, 1e-5);
    assert_close(&g, &fd, 1e-5, "log-likelihood gradient");
    // every factor but asw_max moves this likelihood (on the example the vapour-pressure modifier
    // stays below the soil-water one, so asw_max does not reach growth: the finite differences
    // agree that its derivative is 0)
    let moving: Vec<f64> =
        g.iter().enumerate().filter(|(i, _)| space.factors()[*i].name != "site:asw_max").map(|(_, d)| *d).collect();
    assert!(moving.iter().all(|d| *d != 0.0), "{g:?}");
    assert_eq!(fd[3].abs() < 1e-9, g[3] == 0.0, "{g:?} {fd:?}");
}

#[test]
fn stand_bulk_is_bitwise_single_whatever_the_bulk_and_threads() {
    let (space, f, _, _) = stand();
    let pts = points(&space, 21, 7);
    let single: Vec<u64> = pts.iter().map(|p| f.value(p).unwrap().to_bits()).collect();
    for threads in [1, 2] {
        let bulk: Vec<u64> = f.values(&pts, &Bulk { threads }).into_iter().map(|r| r.unwrap().to_bits()).collect();
        assert_eq!(bulk, single, "{threads} threads");
    }
    // another bulk: a point's value does not depend on its neighbours or place
    let rev: Vec<Vec<f64>> = pts[3..16].iter().rev().cloned().collect();
    let bulk: Vec<u64> = f.values(&rev, &Bulk::default()).into_iter().map(|r| r.unwrap().to_bits()).collect();
    let want: Vec<u64> = single[3..16].iter().rev().copied().collect();
    assert_eq!(bulk, want);
}

#[test]
fn stand_failures_are_per_point_and_recoverable_with_nan_gradients() {
    let inputs = fixtures::example();
    let last = inputs.n_months() - 1;
    // a Weibull output is NaN without the bias correction (issue 10 item 15)
    let target = Target::Output { species: 0, variable: Var::Dweibullscale, month: last };
    let space = ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.06,0.02,0.09\n", "s.csv").unwrap();
    let f = StandObjective::new(&inputs, &target, &space).unwrap();
    let mut g = [0.0];
    let e = f.value_and_gradient(&[0.06], &mut g).unwrap_err();
    assert!(matches!(e, EvalError::NonFinite { value } if value.is_nan()) && e.is_recoverable(), "{e}");
    assert!(g[0].is_nan());
    // a non-finite stand in one point of a bulk: that point fails, the others are unaffected
    let (space, f, _, _) = stand();
    let mut pts = points(&space, 10, 3);
    pts[4][1] = f64::NAN; // pFS20: every cell NaN from the first month
    let bulk = f.values(&pts, &Bulk::default());
    for (i, (p, b)) in pts.iter().zip(&bulk).enumerate() {
        match b {
            Ok(v) => assert_eq!(v.to_bits(), f.value(p).unwrap().to_bits(), "point {i}"),
            Err(e) => assert!(i == 4 && e.is_recoverable(), "point {i}: {e}"),
        }
    }
    assert!(bulk[4].is_err());
    assert_eq!(f.values(&[vec![1.0]], &Bulk::default())[0], Err(EvalError::Dimension { expected: 5, got: 1 }));
}

#[test]
fn unknown_factor_names_say_where_and_suggest() {
    let inputs = fixtures::example();
    let target = likelihood_target(&inputs);
    let msg = |table: &str| {
        let space = ParameterSpace::from_csv(table, "p.csv").unwrap();
        StandObjective::new(&inputs, &target, &space).unwrap_err().to_string()
    };
    let h = "param_name,default,min,max\nalphaCx,0.06,0.02,0.09\n";
    assert_eq!(
        msg(&format!("{h}alphaCX,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `alphaCX` (did you mean `alphaCx`?)"
    );
    assert_eq!(
        msg(&format!("{h}pFS_20,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `pFS_20` (did you mean `pFS20`?)"
    );
    assert_eq!(
        msg(&format!("{h}err_dhb,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `err_dhb` (did you mean `err_dbh`?)"
    );
    assert_eq!(
        msg(&format!("{h}site:asw_j,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `site:asw_j` (did you mean `site:asw_i`?)"
    );
    assert_eq!(
        msg(&format!("{h}nothing_like_it,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `nothing_like_it`"
    );
    assert_eq!(
        msg(&format!("{h}alphaCY:0,1,0,2\n")),
        "p.csv, row 3, column \"param_name\": unknown factor `alphaCY:0` (did you mean `alphaCx:0`?)"
    );
    assert_eq!(msg(&format!("{h}err_lai,1,0,2\n")), "p.csv, row 3, column \"param_name\": unknown factor `err_lai`");
    let species = &inputs.species[0].name;
    let space =
        ParameterSpace::from_csv(&format!("param_name,default,min,max\nalphaCx:{species},0.06,0.02,0.09\n"), "p.csv")
            .unwrap();
    assert_eq!(
        StandObjective::new(&inputs, &target, &space).unwrap().wrt(),
        [threepg_diff::Wrt::parameter("alphaCx", 0)]
    );
    let space =
        ParameterSpace::from_csv("param_name,default,min,max\nalphaCx:Fagus,0.06,0.02,0.09\n", "p.csv").unwrap();
    match StandObjective::new(&inputs, &target, &space).unwrap_err() {
        SpaceError::UnknownName { at, reason, suggestion, .. } => {
            assert!(at.row == 2 && reason.contains("unknown species `Fagus`") && suggestion.is_none(), "{reason}")
        }
        e => panic!("{e}"),
    }
}

#[test]
fn fixed_values_are_applied() {
    let inputs = fixtures::example();
    let target = Target::Output { species: 0, variable: Var::biom_stem, month: inputs.n_months() - 1 };
    let free = ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.06,0.02,0.09\n", "a.csv").unwrap();
    let fixed =
        ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.06,0.02,0.09\npFS20,0.3,,\n", "b.csv").unwrap();
    let a = StandObjective::new(&inputs, &target, &free).unwrap().value(&[0.06]).unwrap();
    let b = StandObjective::new(&inputs, &target, &fixed).unwrap().value(&[0.06]).unwrap();
    let mut i = inputs.clone();
    i.species[0].parameters.alphaCx = 0.06;
    i.species[0].parameters.pFS20 = 0.3;
    assert_eq!(b.to_bits(), threepg_diff::value(&i, &RunOptions::default(), &target).to_bits());
    assert_ne!(a, b);
}

#[test]
fn stand_posterior_gradient() {
    let (space, f, _, _) = stand();
    let post = Posterior::new(&space, f);
    let z = space.to_unbounded(&space.defaults());
    let mut g = vec![0.0; space.dim()];
    post.value_and_gradient(&z, &mut g).unwrap();
    let fd = analytic::finite_differences(&mut |p| post.value(p).unwrap(), &z, 1e-5);
    assert_close(&g, &fd, 1e-5, "posterior gradient");
}

#[test]
fn seeded_streams_are_reproducible_and_distinct() {
    use rand::RngExt;
    let draw = |seed, s| -> Vec<u64> {
        let mut r = seed::stream(seed, s);
        (0..4).map(|_| r.random()).collect()
    };
    assert_eq!(draw(0, 0), draw(0, 0));
    assert_ne!(draw(0, 0), draw(0, 1));
    assert_ne!(draw(0, 0), draw(1, 0));
}
