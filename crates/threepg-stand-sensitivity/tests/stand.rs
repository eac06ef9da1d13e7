//! The 3-PG side of the sensitivity analysis on the built-in example (no reference data
//! needed): several objectives from the same runs equal single runs bit for bit; the values do
//! not depend on the chunk size or the thread count; DGSM's derivatives are threepg-diff's
//! reverse-mode gradients; non-finite points are counted; flat factors get their reasons.

use threepg_batch::Kernel;
use threepg_core::{Inputs, RunOptions, Var};
use threepg_diff::{LogLikelihood, Mode, NanCells, Objective as Target, Observation, Reduce, Wrt};
use threepg_problem::{Bulk, ParameterSpace};
use threepg_sensitivity::{dgsm, morris, BootstrapOptions, Matrix};
use threepg_stand_sensitivity::{flat, likelihood_terms, EvalOptions, Named, StandProblem};
use threepg_testkit::fixtures;

const FACTORS: &str = "param_name,default,min,max
alphaCx,0.05,0.03,0.07
pFS20,0.15,0.1,0.3
aWS,0.14,0.1,0.2
cVPD,5,2,8
gammaF1,0.027,0.015,0.035
err_dbh,1,0.5,2
err_biom_stem,3,1,6
";

/// A log-likelihood of the example's own December outputs, perturbed, for dbh and biom_stem.
fn likelihood(inputs: &Inputs<f64>) -> LogLikelihood {
    let mut out = threepg_core::FullOutput::new();
    threepg_core::run(inputs, &RunOptions::default(), &mut out);
    let mut k = 0.0;
    let observations = fixtures::yearly_observations(inputs, 0, &[Var::dbh, Var::biom_stem], &mut |m, v| {
        k += 1.0;
        out.get(m, 0, v).unwrap() * (1.0 + 0.03 * (k * 0.7f64).sin())
    })
    .into_iter()
    .map(|(date, species, variable, value)| Observation { date, species, variable, value })
    .collect();
    LogLikelihood { observations, sigmas: vec![(Var::dbh, 1.0), (Var::biom_stem, 3.0)] }
}

fn objectives(inputs: &Inputs<f64>) -> Vec<Named> {
    let last = inputs.n_months() - 1;
    let mut named = likelihood_terms(&likelihood(inputs));
    named.push(Named {
        name: "biom_stem@last".into(),
        target: Target::Output { species: 0, variable: Var::biom_stem, month: last },
    });
    let months: Vec<usize> = (12..=last).step_by(12).collect();
    named.push(Named {
        name: "mean:npp".into(),
        target: Target::Outputs { species: 0, variable: Var::npp, months, reduce: Reduce::Mean },
    });
    named
}

fn problem(kernel: Kernel) -> (Inputs<f64>, StandProblem) {
    let inputs = fixtures::example();
    let space = ParameterSpace::from_csv(FACTORS, "factors.csv").unwrap();
    let p = StandProblem::new(&inputs, &objectives(&inputs), &space, RunOptions::default(), kernel).unwrap();
    (inputs, p)
}

fn morris_design(p: &StandProblem, trajectories: usize) -> Matrix {
    morris::sample(p.problem(), &morris::MorrisOptions { trajectories, levels: 8, seed: 7, ..Default::default() })
        .unwrap()
}

/// The target `t` at the point `x` as one plain `f64` run computes it.
fn single_run(inputs: &Inputs<f64>, wrt: &[Wrt], t: &Target, x: &[f64]) -> f64 {
    let (mut i, mut t) = (inputs.clone(), t.clone());
    for (w, &v) in wrt.iter().zip(x) {
        // a sigma the target does not carry does not affect it
        let _ = threepg_diff::set(&mut i, &mut t, w, v);
    }
    threepg_diff::evaluate_with(&i, &RunOptions::default(), &t, &t.sigmas().1, NanCells::Propagate)
}

#[test]
fn several_objectives_from_the_same_runs_equal_single_runs_bitwise() {
    let (inputs, p) = problem(Kernel::Libm);
    assert_eq!(p.objective_names(), ["loglik", "loglik:dbh", "loglik:biom_stem", "biom_stem@last", "mean:npp"]);
    let x = morris_design(&p, 3);
    let e = p.evaluate(&x, &EvalOptions::default()).unwrap();
    assert_eq!((e.values.rows(), e.values.cols()), (x.rows(), 5));
    assert_eq!(e.nonfinite, [0; 5]);
    let targets: Vec<Target> = objectives(&inputs).into_iter().map(|n| n.target).collect();
    for i in 0..x.rows() {
        for (o, t) in targets.iter().enumerate() {
            let single = single_run(&inputs, p.wrt(), t, x.row(i));
            assert_eq!(e.values.get(i, o).to_bits(), single.to_bits(), "row {i}, objective {o}");
        }
        // the terms add up to the total (summed in another order)
        let (total, terms) = (e.values.get(i, 0), e.values.get(i, 1) + e.values.get(i, 2));
        assert!((total - terms).abs() <= 1e-12 * total.abs(), "{total} vs {terms}");
        assert!(e.values.get(i, 3) > 10.0 && e.values.get(i, 4) > 0.0, "{:?}", e.values.row(i));
    }
}

#[test]
fn the_mean_over_months_is_the_mean_of_the_outputs() {
    let (inputs, p) = problem(Kernel::Libm);
    let x = Matrix::from_rows(&[ParameterSpace::from_csv(FACTORS, "f").unwrap().defaults()]).unwrap();
    let e = p.evaluate(&x, &EvalOptions::default()).unwrap();
    let last = inputs.n_months() - 1;
    let months: Vec<usize> = (12..=last).step_by(12).collect();
    let npp: Vec<f64> = months
        .iter()
        .map(|&m| single_run(&inputs, p.wrt(), &Target::Output { species: 0, variable: Var::npp, month: m }, x.row(0)))
        .collect();
    let mean = npp.iter().sum::<f64>() / npp.len() as f64;
    assert!((e.values.get(0, 4) - mean).abs() <= 1e-14 * mean, "{} vs {mean}", e.values.get(0, 4));
    assert!(npp.iter().any(|&v| (v - mean).abs() > 1e-3 * mean), "the months differ, so the mean is a real mean");
}

#[test]
fn morris_is_independent_of_thread_count_chunk_size_and_kernel_lanes() {
    for kernel in [Kernel::Libm, Kernel::Vector] {
        let (_, p) = problem(kernel);
        let x = morris_design(&p, 12);
        let run = |threads, chunk| {
            let y =
                p.evaluate(&x, &EvalOptions { bulk: Bulk { threads }, chunk, ..Default::default() }).unwrap().values;
            let r =
                morris::analyze(p.problem(), &x, &y, &BootstrapOptions { num_resamples: 100, ..Default::default() })
                    .unwrap();
            (y, r)
        };
        let (y1, r1) = run(1, 5);
        for (threads, chunk) in [(2, 0), (3, 17), (1, 1)] {
            let (y, r) = run(threads, chunk);
            let bits = |m: &Matrix| m.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&y), bits(&y1), "{kernel:?}: values with {threads} threads, chunks of {chunk}");
            assert_eq!(r, r1, "{kernel:?}: Morris measures with {threads} threads, chunks of {chunk}");
        }
        // alphaCx matters to the stem biomass; cVPD (3-PGmix light model only) does not
        let mu_star = &r1.objectives[3].stats.mu_star;
        assert!(mu_star[0] > 1.0 && mu_star[3] == 0.0, "{mu_star:?}");
    }
}

#[test]
fn fast_math_is_exact_where_the_kernels_agree_with_the_c_library() {
    let (_, exact) = problem(Kernel::Libm);
    let (_, fast) = problem(Kernel::Vector);
    let x = morris_design(&exact, 4);
    let (a, b) =
        (exact.evaluate(&x, &EvalOptions::default()).unwrap(), fast.evaluate(&x, &EvalOptions::default()).unwrap());
    // bit for bit where the vector kernels compute the C library's bits, else within 1e-12
    let exact_bits = threepg_batch::kernels::agrees_with_libm();
    for (u, v) in a.values.as_slice().iter().zip(b.values.as_slice()) {
        let ok = if exact_bits { u.to_bits() == v.to_bits() } else { (u - v).abs() <= 1e-12 * u.abs().max(1.0) };
        assert!(ok, "{u} vs {v}");
    }
}

#[test]
fn dgsm_derivatives_are_the_reverse_mode_gradients_of_threepg_diff() {
    let (inputs, p) = problem(Kernel::Libm);
    let x = dgsm::sample(p.problem(), &dgsm::DgsmOptions { n: 6, seed: 3, ..Default::default() }).unwrap();
    let g = p.gradients(&x, &EvalOptions { bulk: Bulk { threads: 2 }, ..Default::default() }).unwrap();
    let targets: Vec<Target> = objectives(&inputs).into_iter().map(|n| n.target).collect();
    for i in 0..x.rows() {
        for (o, t) in targets.iter().enumerate() {
            let (mut at, mut target) = (inputs.clone(), t.clone());
            let mut wrt = Vec::new();
            let mut columns = Vec::new();
            for (j, (w, &v)) in p.wrt().iter().zip(x.row(i)).enumerate() {
                if threepg_diff::set(&mut at, &mut target, w, v).is_ok() {
                    wrt.push(w.clone());
                    columns.push(j);
                }
            }
            let r = threepg_diff::gradient_nan(
                &at,
                &RunOptions::default(),
                &wrt,
                &target,
                Mode::Reverse,
                NanCells::Propagate,
            )
            .unwrap();
            assert_eq!(g.values.get(i, o).to_bits(), r.value.to_bits());
            for j in 0..x.cols() {
                let expected = columns.iter().position(|&c| c == j).map_or(0.0, |k| r.gradient[k]);
                assert_eq!(
                    g.gradients[o].get(i, j).to_bits(),
                    expected.to_bits(),
                    "point {i}, objective {o}, factor {j}"
                );
            }
        }
    }
    // the stem biomass does not depend on the error sigmas; the likelihood does
    assert_eq!(g.gradients[3].get(0, 5), 0.0);
    assert!(g.gradients[0].get(0, 5) != 0.0 && g.gradients[1].get(0, 5) != 0.0 && g.gradients[2].get(0, 5) == 0.0);
    let r = dgsm::analyze(p.problem(), &x, &g.values, &g.gradients, &BootstrapOptions::default()).unwrap();
    assert_eq!(r.objectives[3].flat, [3, 5, 6], "cVPD and both sigmas are flat for biom_stem");
}

#[test]
fn flat_factors_have_their_reasons() {
    let (inputs, p) = problem(Kernel::Libm);
    let targets: Vec<Target> = objectives(&inputs).into_iter().map(|n| n.target).collect();
    let why = |j: usize, o: usize| flat::reason(&p.wrt()[j], &inputs, &targets[o]);
    assert!(why(3, 3).starts_with("not read by the model under the chosen settings (light_model=1"), "{}", why(3, 3));
    assert_eq!(why(5, 3), "the objective contains no observations of dbh");
    assert!(why(0, 3).starts_with("read by the model"), "{}", why(0, 3));
}

#[test]
fn non_finite_points_are_counted_and_morris_drops_their_trajectories() {
    let inputs = fixtures::example();
    // a sigma of 0 at the bottom of its range gives an infinite log-likelihood
    let space =
        ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.05,0.03,0.07\nerr_dbh,1,0,2\n", "f").unwrap();
    let ll = likelihood_terms(&likelihood(&inputs)).remove(0);
    let p = StandProblem::new(&inputs, &[ll], &space, RunOptions::default(), Kernel::Libm).unwrap();
    let x = morris::sample(
        p.problem(),
        &morris::MorrisOptions { trajectories: 40, levels: 4, seed: 1, ..Default::default() },
    )
    .unwrap();
    let e = p.evaluate(&x, &EvalOptions::default()).unwrap();
    let zero_sigma = (0..x.rows()).filter(|&i| x.get(i, 1) == 0.0).count();
    assert!(zero_sigma > 0 && zero_sigma < x.rows());
    assert_eq!(e.nonfinite, [zero_sigma]);
    let touched = (0..40).filter(|t| (0..3).any(|s| x.get(t * 3 + s, 1) == 0.0)).count();
    let r = morris::analyze(p.problem(), &x, &e.values, &BootstrapOptions::default()).unwrap();
    assert_eq!((r.objectives[0].trajectories_dropped, r.objectives[0].trajectories_used), (touched, 40 - touched));
}

#[test]
fn trajectories_with_a_zero_error_sigma_are_not_run_and_the_analysis_is_the_same() {
    // the sigmas' ranges start at 0: the likelihood is -inf there whatever the model gives
    let factors =
        "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\npFS20,0.15,0.1,0.3\nerr_dbh,1,0,2\nerr_biom_stem,3,0,6\n";
    let inputs = fixtures::example();
    let space = ParameterSpace::from_csv(factors, "factors.csv").unwrap();
    let ll = likelihood(&inputs);
    let named = [Named { name: "loglik".into(), target: Target::LogLikelihood(ll.clone()) }];
    let p = StandProblem::new(&inputs, &named, &space, RunOptions::default(), Kernel::Libm).unwrap();
    let x = morris::sample(
        p.problem(),
        &morris::MorrisOptions { trajectories: 20, levels: 8, seed: 3, ..Default::default() },
    )
    .unwrap();
    let all = p.evaluate(&x, &EvalOptions::default()).unwrap();
    let some = p.evaluate(&x, &EvalOptions { blocks: Some(x.cols() + 1), ..Default::default() }).unwrap();
    assert_eq!(all.not_run, 0);
    assert!(some.not_run > 0 && some.not_run % (x.cols() + 1) == 0, "{}", some.not_run);
    // every zero sigma is non-finite, and is never run in either evaluation
    for i in 0..x.rows() {
        let zero = x.get(i, 2) == 0.0 || x.get(i, 3) == 0.0;
        assert_eq!(p.objective().known_nonfinite(x.row(i)), [zero]);
        if zero {
            assert!(all.values.get(i, 0).is_nan());
        } else {
            assert_eq!(
                all.values.get(i, 0).to_bits(),
                single_run(&inputs, p.wrt(), &named[0].target, x.row(i)).to_bits()
            );
        }
    }
    let boot = BootstrapOptions { num_resamples: 50, seed: 1, ..Default::default() };
    let (a, b) = (
        morris::analyze(p.problem(), &x, &all.values, &boot).unwrap(),
        morris::analyze(p.problem(), &x, &some.values, &boot).unwrap(),
    );
    assert!(a.objectives[0].trajectories_dropped > 0 && a.objectives[0].trajectories_dropped < 18);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}
