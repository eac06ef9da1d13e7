//! The objectives as users write them and the log-likelihood with the factor table's sigmas
//! (what the command line and the R package both parse), and a method run from design to result
//! with its notes, on the built-in example.

use threepg_batch::Kernel;
use threepg_core::{RunOptions, Var};
use threepg_diff::{Objective as Target, Observation, Reduce};
use threepg_problem::likelihood::likelihood;
use threepg_problem::ParameterSpace;
use threepg_sensitivity::{morris, BootstrapOptions};
use threepg_stand_sensitivity::{
    parse_objective, parse_objectives, AnalysisOptions, EvalOptions, ResultTable, StandProblem,
};
use threepg_testkit::fixtures;

fn observations(inputs: &threepg_core::Inputs<f64>) -> Vec<Observation> {
    fixtures::yearly_observations(inputs, 0, &[Var::dbh, Var::biom_stem], &mut |m, _| 10.0 + m as f64)
        .into_iter()
        .map(|(date, species, variable, value)| Observation { date, species, variable, value })
        .collect()
}

#[test]
fn outputs_means_and_sums_name_their_months() {
    let inputs = fixtures::example();
    let row = |t: &str| inputs.output_row(t).unwrap();
    let one = parse_objective("biom_stem@2010-06", &inputs, None).unwrap();
    assert_eq!(one[0].name, "biom_stem@2010-06");
    assert_eq!(one[0].target, Target::Output { species: 0, variable: Var::biom_stem, month: row("2010-06") });
    let same = parse_objective("variable:biom_stem:Picea abies@2010-06", &inputs, None).unwrap();
    assert_eq!(same[0].target, one[0].target);
    let mean = parse_objective("mean:lai@2001-01..2001-12/4", &inputs, None).unwrap();
    let months = vec![row("2001-01"), row("2001-05"), row("2001-09")];
    assert_eq!(mean[0].target, Target::Outputs { species: 0, variable: Var::lai, months, reduce: Reduce::Mean });
    let sum = parse_objective("sum:npp@2001-06,2002-06", &inputs, None).unwrap();
    let months = vec![row("2001-06"), row("2002-06")];
    assert_eq!(sum[0].target, Target::Outputs { species: 0, variable: Var::npp, months, reduce: Reduce::Sum });
}

#[test]
fn bad_objectives_say_what_is_wrong() {
    let inputs = fixtures::example();
    let err = |s: &str| parse_objective(s, &inputs, None).unwrap_err();
    assert!(err("biom_stam@last").starts_with("`biom_stam@last`: unknown output variable `biom_stam`"));
    assert!(err("biom_stem").contains("expected NAME[:SPECIES]@WHEN"));
    assert!(err("biom_stem:Fagus@last").contains("unknown species `Fagus`"));
    assert!(err("mean:lai@2002-01..2001-01").contains("2002-01 is after 2001-01"));
    assert!(err("mean:lai@2001-01..2001-12/0").contains("step `0` is not a positive whole number"));
    assert!(err("dbh@2099-01").contains("not a simulated month"));
    assert_eq!(err("loglik"), "`loglik`: a log-likelihood needs observations");
    let twice = parse_objectives(&["dbh@last", "dbh@last"], &inputs, None).unwrap_err();
    assert_eq!(twice, "`dbh@last` is asked for twice");
}

#[test]
fn the_likelihood_takes_given_sigmas_before_the_tables_and_names_what_it_leaves_out() {
    let inputs = fixtures::example();
    let space =
        ParameterSpace::from_csv("param_name,default,min,max\nerr_dbh,2,1,3\nerr_lai,0.5,,\n", "f.csv").unwrap();
    // biom_stem has a sigma only from the argument; dbh from both (the argument wins)
    let (ll, unused) = likelihood(observations(&inputs), &[("dbh".into(), 0.7)], &space).unwrap();
    assert_eq!(ll.sigmas, vec![(Var::dbh, 0.7), (Var::lai, 0.5)]);
    assert_eq!(unused, vec!["biom_stem"]);
    let (ll, unused) = likelihood(observations(&inputs), &[("biom_stem".into(), 3.0)], &space).unwrap();
    assert_eq!(ll.sigmas, vec![(Var::biom_stem, 3.0), (Var::dbh, 2.0), (Var::lai, 0.5)]);
    assert!(unused.is_empty());
    let bad = likelihood(observations(&inputs), &[("dbh".into(), -1.0)], &space).unwrap_err();
    assert!(bad.contains("dbh = -1 is not a positive number"), "{bad}");
    // `loglik:each` gives the total and one term per observed variable, which add up
    let named = parse_objectives(&["loglik:each"], &inputs, Some(&ll)).unwrap();
    let names: Vec<&str> = named.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["loglik", "loglik:biom_stem", "loglik:dbh"]);
}

#[test]
fn morris_from_design_to_table_notes_the_flat_factor() {
    let inputs = fixtures::example();
    let space = ParameterSpace::from_csv(
        "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\npFS20,0.15,0.1,0.3\ncVPD,5,2,8\n",
        "f.csv",
    )
    .unwrap();
    let named = parse_objectives(&["biom_stem@last"], &inputs, None).unwrap();
    let stand = StandProblem::new(&inputs, &named, &space, RunOptions::default(), Kernel::Libm).unwrap();
    let design = morris::MorrisOptions { levels: 6, jump: None, trajectories: 8, pool: None, seed: 4 };
    let bootstrap = BootstrapOptions { num_resamples: 50, conf_level: 0.95, seed: 4 };
    let options = AnalysisOptions { eval: EvalOptions::default(), bootstrap, strict: false };
    let a = threepg_stand_sensitivity::morris(&stand, &design, &options).unwrap();
    // the same numbers as the methods crate gives on the same design and values
    let y = stand.evaluate(&a.design, &EvalOptions::default()).unwrap().values;
    let direct = morris::analyze(stand.problem(), &a.design, &y, &bootstrap).unwrap();
    for j in 0..3 {
        assert_eq!(a.result.row(0, j), direct.row(0, j));
    }
    assert_eq!(a.design.rows(), 8 * 4);
    assert!(a.result.row(0, 0)[1] > 1.0, "alphaCx moves stem biomass");
    assert_eq!(a.result.row(0, 2)[1], 0.0, "cVPD is not read under light_model 1");
    assert_eq!(a.notes.len(), 1, "{:?}", a.notes);
    assert!(a.notes[0].starts_with("biom_stem@last: 1 factor with no effect at any point sampled:\n  cVPD: "));
    assert!(a.warnings.is_empty());
    assert_eq!(morris::MorrisResult::COLUMNS, ["mu", "mu_star", "sigma", "mu_star_conf"]);
}
