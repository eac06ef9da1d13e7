//! Calibration of the built-in stand against synthetic observations made by the model itself at
//! known parameter values: the estimate recovers them, the RMSE there is 0, the joint problem of
//! two stands is the sum of the two, and DEzs resumed from its checkpoint gives the draws of an
//! uninterrupted run.

use threepg_batch::Kernel;
use threepg_calibration::adam::AdamOptions;
use threepg_calibration::lbfgs::LbfgsOptions;
use threepg_calibration::nuts::NutsOptions;
use threepg_calibration::optimise::{Method, Stopping};
use threepg_core::{FullOutput, Inputs, Observation, RunOptions, Var};
use threepg_problem::{Bulk, Objective, ParameterSpace};
use threepg_stand_calibration::sample::{self, Checkpoint, Dezs, DezsRun, Init};
use threepg_stand_calibration::{
    estimate, simulated, CalibrationProblem, Error, EstimateOptions, FirstStart, Kind, SigmaSharing, Stand,
};
use threepg_testkit::fixtures;

const PRIORS: &str = "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\ncVPD,5,2,8\nerr_biom_stem,3,1,10\n";

fn space(text: &str) -> ParameterSpace {
    ParameterSpace::from_csv(text, "priors.csv").unwrap()
}

/// Stem biomass every December of `inputs` run with alphaCx = `alpha` (the truth).
fn observed(inputs: &Inputs<f64>, alpha: f64) -> Vec<Observation> {
    let one = space("param_name,default,min,max\nalphaCx,0.05,0.03,0.07\n");
    let stand = stand(
        "truth",
        inputs.clone(),
        vec![Observation { date: inputs.date(0), species: 0, variable: Var::biom_stem, value: 1.0 }],
    );
    let p = CalibrationProblem::new(
        vec![stand],
        one,
        &[("biom_stem".into(), 1.0)],
        SigmaSharing::Shared,
        RunOptions::default(),
        Kernel::Libm,
    )
    .unwrap();
    let (at, _) = p.likelihood().parts()[0].objective.at(&[alpha]).unwrap();
    let mut out = FullOutput::new();
    threepg_core::run(&at, &RunOptions::default(), &mut out);
    fixtures::yearly_observations(inputs, 0, &[Var::biom_stem], &mut |m, v| out.get(m, 0, v).unwrap())
        .into_iter()
        .map(|(date, species, variable, value)| Observation { date, species, variable, value })
        .collect()
}

fn stand(label: &str, inputs: Inputs<f64>, observations: Vec<Observation>) -> Stand {
    Stand { label: label.into(), inputs, observations }
}

fn problem(priors: &str, stands: Vec<Stand>, sharing: SigmaSharing) -> Result<CalibrationProblem, Error> {
    CalibrationProblem::new(stands, space(priors), &[], sharing, RunOptions::default(), Kernel::Libm)
}

fn lbfgs(kind: Kind, starts: usize) -> EstimateOptions {
    let stopping =
        Stopping { max_iterations: 200, max_evaluations: 0, gradient_norm: 1e-8, relative_change: 0.0, window: 1 };
    EstimateOptions {
        kind,
        method: Method::Lbfgs(LbfgsOptions { stopping, ..Default::default() }),
        first: FirstStart::Centre,
        starts,
        seed: 3,
        bulk: Bulk::default(),
    }
}

#[test]
fn the_estimate_recovers_the_parameter_that_made_the_observations() {
    let inputs = fixtures::example();
    let obs = observed(&inputs, 0.061);
    let p = problem(PRIORS, vec![stand("example", inputs, obs)], SigmaSharing::Shared).unwrap();
    assert_eq!(p.names(), ["alphaCx", "cVPD", "err_biom_stem"]);
    let e = estimate(&p, &lbfgs(Kind::Mle, 2)).unwrap();
    assert!((e.x[0] - 0.061).abs() < 1e-6, "alphaCx {}", e.x[0]);
    // the model reproduces its own output there: the RMSE is (nearly) 0, and far from it at the centre
    let rmse = p.rmse(&e.x).unwrap();
    assert_eq!(rmse.len(), 1);
    assert_eq!((rmse[0].0.as_str(), rmse[0].2), ("biom_stem", p.stands()[0].observations.len()));
    assert!(rmse[0].1 < 1e-4, "{rmse:?}");
    let at_centre = p.rmse(&p.space().centre()).unwrap();
    assert!(at_centre[0].1 > 1.0, "{at_centre:?}");
    // the maximum likelihood sigma goes to the bottom of its range (the fit is exact)
    assert!((e.x[2] - 1.0).abs() < 1e-6, "sigma {}", e.x[2]);
    // cVPD is not read under light_model 1: not identified, its gradient exactly 0
    assert_eq!(e.not_identified, ["cVPD"]);
    assert_eq!(e.gradient[1], 0.0);
    assert_eq!(e.per_start(&p).count(), 2);
    assert!(e.loglik >= p.likelihood().value(&[0.05, 5.0, 1.0]).unwrap());
    // Adam reaches the same alphaCx
    let adam = EstimateOptions {
        method: Method::Adam(AdamOptions {
            learning_rate: 0.05,
            stopping: Stopping {
                max_iterations: 3000,
                max_evaluations: 0,
                gradient_norm: 1e-6,
                relative_change: 0.0,
                window: 1,
            },
            ..Default::default()
        }),
        ..lbfgs(Kind::Map, 1)
    };
    let a = estimate(&p, &adam).unwrap();
    assert!((a.x[0] - 0.061).abs() < 1e-4, "adam alphaCx {}", a.x[0]);
}

#[test]
fn two_stands_sum_their_likelihoods_with_shared_or_own_sigmas() {
    let (a, b) = (fixtures::example(), fixtures::thinned_to(fixtures::example(), 800.0));
    let (oa, ob) = (observed(&a, 0.06), observed(&b, 0.06));
    let alone = |inputs: &Inputs<f64>, obs: &[Observation]| {
        problem(PRIORS, vec![stand("x", inputs.clone(), obs.to_vec())], SigmaSharing::Shared).unwrap()
    };
    let (pa, pb) = (alone(&a, &oa), alone(&b, &ob));
    let stands = || vec![stand("A", a.clone(), oa.clone()), stand("B", b.clone(), ob.clone())];
    let shared = problem(PRIORS, stands(), SigmaSharing::Shared).unwrap();
    let x = [0.055, 4.0, 2.5];
    let sum = pa.likelihood().value(&x).unwrap() + pb.likelihood().value(&x).unwrap();
    assert_eq!(shared.likelihood().value(&x).unwrap(), sum);
    let own = problem(PRIORS, stands(), SigmaSharing::PerStand).unwrap();
    assert_eq!(own.names(), ["alphaCx", "cVPD", "err_biom_stem@A", "err_biom_stem@B"]);
    let (xa, xb) = ([0.055, 4.0, 2.5], [0.055, 4.0, 6.0]);
    let sum = pa.likelihood().value(&xa).unwrap() + pb.likelihood().value(&xb).unwrap();
    assert_eq!(own.likelihood().value(&[0.055, 4.0, 2.5, 6.0]).unwrap(), sum);
    // the RMSE is per stand, labelled
    let names: Vec<String> = own.rmse(&[0.06, 4.0, 2.5, 6.0]).unwrap().into_iter().map(|r| r.0).collect();
    assert_eq!(names, ["A: biom_stem", "B: biom_stem"]);
    assert_eq!(own.observed_variables()[0].1[0].0, format!("A: {} Picea abies", oa[0].date));
}

#[test]
fn bad_problems_name_what_is_wrong() {
    let inputs = fixtures::example();
    let obs = observed(&inputs, 0.06);
    let one = || vec![stand("s", inputs.clone(), obs.clone())];
    let e = problem("param_name,default,min,max\nalphaCx,0.05,,\n", one(), SigmaSharing::Shared).err().unwrap();
    assert!(matches!(e, Error::NothingToCalibrate), "{e}");
    let e = problem(
        "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\nerr_biom_stem,1,0,3\n",
        one(),
        SigmaSharing::Shared,
    )
    .err()
    .unwrap();
    assert_eq!(
        e.to_string(),
        "priors.csv, row 3, column \"min\": the error sigma `err_biom_stem` has range [0, 3], which reaches 0 or below \
         (the likelihood is not finite there)"
    );
    let twice = vec![stand("s", inputs.clone(), obs.clone()), stand("s", inputs.clone(), obs.clone())];
    let e = problem(PRIORS, twice, SigmaSharing::PerStand).err().unwrap();
    assert_eq!(e.to_string(), "two stands are labelled `s`; give them distinct names");
    let e =
        problem("param_name,default,min,max\nnoSuchThing,1,0,2\nerr_biom_stem,3,1,10\n", one(), SigmaSharing::Shared)
            .err()
            .unwrap();
    assert!(matches!(e, Error::Stand(_)) && e.to_string().contains("noSuchThing"), "{e}");
    // without a sigma for biom_stem the likelihood has no terms left
    let e = problem("param_name,default,min,max\nalphaCx,0.05,0.03,0.07\n", one(), SigmaSharing::Shared).err();
    assert!(matches!(e, Some(Error::Sigma(_))), "{:?}", e.map(|e| e.to_string()));
    // a default start outside the open range
    let p = problem(
        "param_name,default,min,max\nalphaCx,0.07,0.03,0.07\nerr_biom_stem,3,1,10\n",
        one(),
        SigmaSharing::Shared,
    )
    .unwrap();
    let e = estimate(&p, &EstimateOptions { first: FirstStart::Defaults, ..lbfgs(Kind::Map, 1) }).err().unwrap();
    assert_eq!(e.to_string(), "the default of `alphaCx` (0.07) is not inside its range (0.03, 0.07)");
}

#[test]
fn observations_outside_the_simulated_months_are_an_error_or_left_out() {
    let inputs = fixtures::example();
    let mut obs = observed(&inputs, 0.06);
    let n = obs.len();
    obs.push(Observation { date: inputs.date(inputs.n_months() - 1).plus(1), ..obs[0] });
    let last = inputs.date(inputs.n_months() - 1);
    let e = simulated(obs.clone(), &inputs, false).err().unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "the observation of biom_stem at {} lies outside the simulated months {} to {last}",
            last.plus(1),
            inputs.date(0)
        )
    );
    let kept = simulated(obs, &inputs, true).unwrap();
    assert_eq!((kept.observations.len(), kept.left_out), (n, 1));
    assert_eq!(simulated(Vec::new(), &inputs, true).err().unwrap().to_string(), "no observations");
}

#[test]
fn dezs_resumed_from_its_checkpoint_gives_the_draws_of_one_run() {
    let inputs = fixtures::example();
    let obs = observed(&inputs, 0.06);
    let p = problem(PRIORS, vec![stand("s", inputs, obs)], SigmaSharing::Shared).unwrap();
    let dir = std::env::temp_dir().join(format!("threepg-stand-calibration-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    let _ = std::fs::remove_file(&path);
    let run = |iterations: u64, checkpoint: Option<Checkpoint>| DezsRun {
        chains: 3,
        iterations,
        burnin: Some(10),
        thin: 1,
        init: Init::Prior,
        seed: 5,
        checkpoint,
    };
    let bulk = Bulk::default();
    let (whole, rate) = Dezs::new(&p, &run(40, None), &bulk).unwrap().run(|_| {}).unwrap().unwrap();
    let saved = Some(Checkpoint { path: path.clone(), every: 7 });
    // stopped within the burn-in: no draws yet, the state written
    let first = Dezs::new(&p, &run(8, saved.clone()), &bulk).unwrap();
    assert_eq!(first.resumed_at(), None);
    assert!(first.run(|_| {}).unwrap().is_none());
    let again = Dezs::new(&p, &run(25, saved.clone()), &bulk).unwrap();
    assert_eq!(again.resumed_at(), Some(8));
    assert!(again.run(|_| {}).unwrap().is_some());
    let last = Dezs::new(&p, &run(40, saved), &bulk).unwrap();
    assert_eq!(last.resumed_at(), Some(25));
    let (resumed, rate2) = last.run(|_| {}).unwrap().unwrap();
    assert_eq!(resumed.draws, whole.draws);
    assert_eq!(rate, rate2);
    assert_eq!(whole.draws.draws(), 30);
    // the draws are in the model's coordinates, inside the ranges
    for c in &whole.draws.chains {
        for x in c.values.chunks(3) {
            assert!(p.space().contains(x), "{x:?}");
        }
    }
    let e = Dezs::new(&p, &DezsRun { burnin: Some(40), ..run(40, None) }, &bulk).err().unwrap();
    assert_eq!(e.to_string(), "a burn-in of 40 leaves none of the 40 generations");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// alphaCx and the stem biomass sigma, against observations simulated with alphaCx = 0.06.
fn alpha_problem() -> CalibrationProblem {
    let inputs = fixtures::example();
    let obs = observed(&inputs, 0.06);
    let priors = "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\nerr_biom_stem,3,1,10\n";
    problem(priors, vec![stand("s", inputs, obs)], SigmaSharing::Shared).unwrap()
}

/// alphaCx of every draw, and their mean.
fn alpha_draws(d: &threepg_calibration::Draws) -> (Vec<f64>, f64) {
    let alpha: Vec<f64> = d.chains.iter().flat_map(|c| c.values.chunks(2).map(|x| x[0])).collect();
    let mean = alpha.iter().sum::<f64>() / alpha.len() as f64;
    (alpha, mean)
}

#[test]
fn nuts_draws_lie_in_the_ranges_and_centre_on_the_truth() {
    let p = alpha_problem();
    let options = NutsOptions { chains: 2, tune: 100, draws: 100, seed: 1, ..NutsOptions::default() };
    let run = sample::nuts(&p, &options, Init::Prior, &Bulk::default(), &|_| {}).unwrap();
    let d = &run.sampled.draws;
    assert_eq!((d.chains.len(), d.draws(), d.names.clone()), (2, 100, p.names()));
    let (alpha, mean) = alpha_draws(d);
    assert!((mean - 0.06).abs() < 1e-3, "posterior mean of alphaCx {mean}");
    assert!(alpha.iter().all(|a| (0.03..=0.07).contains(a)));
    let best = sample::best_draw(d);
    assert!((best[0] - 0.06).abs() < 1e-3, "{best:?}");
}

/// `Init::Laplace`: the chains start at draws of the Laplace approximation at the posterior's
/// mode, so every DEzs chain and archive point starts next to the truth the observations were
/// simulated with (the prior draws spread over the whole range); the same seed gives the same
/// starts, and NUTS from them finds the same posterior.
#[test]
fn laplace_starts_lie_at_the_posterior_mode() {
    let p = alpha_problem();
    let run = |init| DezsRun { chains: 3, iterations: 4, burnin: Some(2), thin: 1, init, seed: 2, checkpoint: None };
    let alphas = |init| {
        let dezs = Dezs::new(&p, &run(init), &Bulk::default()).unwrap();
        dezs.state().points().iter().map(|z| p.space().from_unbounded(z)[0]).collect::<Vec<f64>>()
    };
    let (laplace, prior) = (alphas(Init::Laplace), alphas(Init::Prior));
    assert!(laplace.iter().all(|a| (a - 0.06).abs() < 2e-3), "{laplace:?}");
    assert!(prior.iter().any(|a| (a - 0.06).abs() > 2e-3), "{prior:?}");
    assert_eq!(laplace, alphas(Init::Laplace));
    let options = NutsOptions { chains: 2, tune: 100, draws: 100, seed: 1, ..NutsOptions::default() };
    let d = sample::nuts(&p, &options, Init::Laplace, &Bulk::default(), &|_| {}).unwrap().sampled.draws;
    let (_, mean) = alpha_draws(&d);
    assert!((mean - 0.06).abs() < 1e-3, "posterior mean of alphaCx {mean}");
}
