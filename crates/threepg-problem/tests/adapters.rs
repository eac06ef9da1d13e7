//! The argmin and nuts-rs adapters, with tiny real runs: L-BFGS on Rosenbrock and a few
//! iterations on a 3-PG log-likelihood; NUTS draws of a Gaussian with the right mean.
//! (`cargo test -p threepg-problem --features argmin,nuts`.)

#[cfg(feature = "argmin")]
mod argmin_adapter {
    use argmin::core::{CostFunction, Executor, Gradient, State};
    use argmin::solver::linesearch::MoreThuenteLineSearch;
    use argmin::solver::quasinewton::LBFGS;
    use threepg_core::{RunOptions, Var};
    use threepg_diff::{LogLikelihood, Objective as Target, Observation};
    use threepg_problem::adapters::argmin::ArgminProblem;
    use threepg_problem::{FnObjective, ParameterSpace, StandObjective};
    use threepg_testkit::{analytic, fixtures};

    #[test]
    fn cost_then_gradient_costs_one_evaluation() {
        let p = ArgminProblem::minimize(FnObjective::new(2, analytic::rosenbrock));
        let x = vec![-1.2, 1.0];
        let c = p.cost(&x).unwrap();
        let g = p.gradient(&x).unwrap();
        assert_eq!(p.evaluations(), 1);
        let mut want = [0.0; 2];
        assert_eq!(c, analytic::rosenbrock(&x, &mut want));
        assert_eq!(g, want);
        p.cost(&vec![0.0, 0.0]).unwrap();
        assert_eq!(p.evaluations(), 2);
        // maximising: the negatives
        let q = ArgminProblem::maximize(FnObjective::new(2, analytic::rosenbrock));
        assert_eq!(q.cost(&x).unwrap(), -c);
        assert_eq!(q.gradient(&x).unwrap(), want.map(|d| -d));
        // a non-finite value is an infinite cost (rejected step), its gradient an error
        let nan = ArgminProblem::minimize(FnObjective::new(1, |_: &[f64], g: &mut [f64]| {
            g[0] = 0.0;
            f64::NAN
        }));
        assert_eq!(nan.cost(&vec![1.0]).unwrap(), f64::INFINITY);
        assert!(nan.gradient(&vec![1.0]).is_err());
    }

    #[test]
    fn lbfgs_converges_on_rosenbrock() {
        let problem = ArgminProblem::minimize(FnObjective::new(2, analytic::rosenbrock));
        let solver = LBFGS::new(MoreThuenteLineSearch::new(), 7);
        let res = Executor::new(problem, solver).configure(|s| s.param(vec![-1.2, 1.0]).max_iters(200)).run().unwrap();
        let best = res.state().get_best_param().unwrap().clone();
        assert!((best[0] - 1.0).abs() < 1e-6 && (best[1] - 1.0).abs() < 1e-6, "{best:?}");
        assert!(res.state().get_best_cost() < 1e-12);
    }

    /// Maximum likelihood of alphaCx on the example with observations simulated at alphaCx =
    /// 0.05: a few L-BFGS iterations on the logit coordinates move from 0.07 to the truth.
    #[test]
    fn lbfgs_moves_a_3pg_likelihood_towards_the_truth() {
        let inputs = fixtures::example();
        let mut truth = inputs.clone();
        truth.species[0].parameters.alphaCx = 0.05;
        let mut out = threepg_core::FullOutput::new();
        threepg_core::run(&truth, &RunOptions::default(), &mut out);
        let mut at = |m: usize, v: Var| out.get(m, 0, v).unwrap();
        let observations = fixtures::yearly_observations(&inputs, 0, &[Var::dbh, Var::biom_stem], &mut at)
            .into_iter()
            .map(|(date, species, variable, value)| Observation { date, species, variable, value })
            .collect();
        let target =
            Target::LogLikelihood(LogLikelihood { observations, sigmas: vec![(Var::dbh, 1.0), (Var::biom_stem, 5.0)] });
        let space = ParameterSpace::from_csv("param_name,default,min,max\nalphaCx,0.07,0.02,0.09\n", "s.csv").unwrap();
        let stand = StandObjective::new(&inputs, &target, &space).unwrap();
        let posterior = threepg_problem::Posterior::new(&space, stand);
        let problem = ArgminProblem::maximize(posterior);
        let z0 = space.to_unbounded(&space.defaults());
        let start = problem.cost(&z0).unwrap();
        let solver = LBFGS::new(MoreThuenteLineSearch::new(), 5);
        let res = Executor::new(problem, solver).configure(|s| s.param(z0).max_iters(6)).run().unwrap();
        let z = res.state().get_best_param().unwrap();
        let x = space.from_unbounded(z)[0];
        assert!(res.state().get_best_cost() < start, "no progress");
        assert!((x - 0.05).abs() < 2e-3, "alphaCx {x}");
        // argmin asked for a cost and a gradient at (nearly) every point: one sweep each
        let evaluations = res.problem().problem.as_ref().unwrap().evaluations() as u64;
        let counts = &res.problem().counts;
        let count = |key: &str| counts.get(key).copied().unwrap_or(0);
        let (costs, gradients) = (count("cost_count"), count("gradient_count"));
        assert!(costs + gradients > 0, "argmin's counts: {counts:?}");
        assert!(
            evaluations <= costs.max(gradients) + 1 && evaluations < costs + gradients,
            "{evaluations} sweeps for {costs} costs and {gradients} gradients"
        );
    }
}

#[cfg(feature = "nuts")]
mod nuts_adapter {
    use nuts_rs::{sample_sequentially, CpuMath, DiagNutsSettings};
    use threepg_problem::adapters::nuts::NutsDensity;
    use threepg_problem::{seed, Factor, FnObjective, ParameterSpace, Posterior};
    use threepg_testkit::analytic;

    fn draws<F: nuts_rs::CpuLogpFunc>(density: F, start: &[f64], tune: u64, n: u64) -> Vec<Vec<f64>> {
        let settings = DiagNutsSettings { num_tune: tune, num_draws: n, ..Default::default() };
        let mut rng = seed::stream(2026, 0);
        let it = sample_sequentially(CpuMath::new(density), settings, start, tune + n, 0, &mut rng).unwrap();
        it.skip(tune as usize).map(|d| d.unwrap().0.to_vec()).collect()
    }

    fn mean(d: &[Vec<f64>], i: usize) -> f64 {
        d.iter().map(|x| x[i]).sum::<f64>() / d.len() as f64
    }

    #[test]
    fn nuts_draws_a_gaussian() {
        let (mu, sd) = ([1.0, -2.0], [0.5, 2.0]);
        let density = NutsDensity::new(FnObjective::new(2, move |x: &[f64], g: &mut [f64]| {
            analytic::gaussian_logp(&mu, &sd, x, g)
        }));
        let d = draws(density, &[0.0, 0.0], 300, 600);
        assert_eq!(d.len(), 600);
        for i in 0..2 {
            let m = mean(&d, i);
            let v = d.iter().map(|x| (x[i] - m).powi(2)).sum::<f64>() / d.len() as f64;
            assert!((m - mu[i]).abs() < 0.25 * sd[i], "mean {i}: {m}");
            assert!((v.sqrt() / sd[i] - 1.0).abs() < 0.25, "sd {i}: {}", v.sqrt());
        }
    }

    /// A posterior on unbounded coordinates with a bounded factor: the draws, mapped back, stay
    /// in the box, with the mean of a uniform prior (a flat likelihood).
    #[test]
    fn nuts_draws_a_bounded_uniform_through_the_transform() {
        let space = ParameterSpace::new(vec![Factor::uniform("a", 2.0, 1.0, 3.0)]).unwrap();
        let flat = FnObjective::new(1, |_: &[f64], g: &mut [f64]| {
            g[0] = 0.0;
            0.0
        });
        let post = Posterior::new(&space, flat);
        // not at z = 0, where the flat posterior has a zero gradient (nuts-rs rejects such a start)
        let d = draws(NutsDensity::new(post), &[0.3], 300, 600);
        let x: Vec<Vec<f64>> = d.iter().map(|z| space.from_unbounded(z)).collect();
        assert!(x.iter().all(|x| (1.0..=3.0).contains(&x[0])));
        let m = mean(&x, 0);
        assert!((m - 2.0).abs() < 0.15, "mean {m}");
    }
}
