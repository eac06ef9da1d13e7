//! The objectives evaluated on SIMD lanes of many runs (threepg-batch's `Lanes`) against the
//! same runs one by one in `f64`: every per-lane decision (a masked cell, a NaN cell) must be
//! the lane's own. Lanes with the C-library kernel compute bit for bit what `f64` computes, so
//! the comparison is bitwise. Built-in example only: no reference data needed.

use threepg_batch::{pack::pack, Lanes, Libm, Pack};
use threepg_core::{Inputs, RunOptions, Var};
use threepg_diff::{evaluate, evaluate_with, LogLikelihood, NanCells, Objective, Observation};
use threepg_testkit::fixtures;

type L8 = Lanes<8, Libm>;

/// A log-likelihood of yearly observations of `vars` of every species (the example's own f64
/// output, scaled by 1.03 so that the residuals are not zero).
fn likelihood(inputs: &Inputs<f64>, vars: &[Var]) -> Objective {
    let mut out = threepg_core::FullOutput::new();
    threepg_core::run(inputs, &RunOptions::default(), &mut out);
    let mut observations = Vec::new();
    for s in 0..inputs.species.len() {
        let mut at = |m: usize, v: Var| out.get(m, s, v).unwrap_or(10.0) * 1.03;
        for (date, species, variable, value) in fixtures::yearly_observations(inputs, s, vars, &mut at) {
            observations.push(Observation { date, species, variable, value });
        }
    }
    let sigmas = vars.iter().enumerate().map(|(i, &v)| (v, 1.0 + i as f64)).collect();
    Objective::LogLikelihood(LogLikelihood { observations, sigmas })
}

/// The objective of each run alone (f64) and of all eight on lanes, bitwise.
fn assert_lanes_match_single_runs(runs: &[Inputs<f64>], objective: &Objective) -> Vec<f64> {
    assert_lanes_match_single_runs_with(runs, objective, NanCells::Skip)
}

fn assert_lanes_match_single_runs_with(runs: &[Inputs<f64>], objective: &Objective, nan: NanCells) -> Vec<f64> {
    let opts = RunOptions::default();
    let (_, sigmas) = objective.sigmas();
    let single: Vec<f64> = runs.iter().map(|r| evaluate_with(r, &opts, objective, &sigmas, nan)).collect();
    let packed: Inputs<L8> = pack(runs, 0, &mut Default::default()).unwrap();
    let lane_sigmas: Vec<L8> = sigmas.iter().map(|&s| L8::gather(|_| s)).collect();
    let lanes = evaluate_with(&packed, &opts, objective, &lane_sigmas, nan);
    for (i, s) in single.iter().enumerate() {
        assert_eq!(lanes.lane(i).to_bits(), s.to_bits(), "lane {i}: {} on lanes, {s} alone", lanes.lane(i));
    }
    single
}

#[test]
fn loglikelihood_on_lanes_where_lanes_differ_in_masking() {
    // a second cohort planted in 2005 (masked before, in every lane); the first cohort thinned to
    // zero trees at 40 years in lanes 1, 4, 6 (masked from then on in those lanes only)
    let base = fixtures::with_late_cohort(5);
    let stems = [900.0, 0.0, 800.0, 700.0, 0.0, 950.0, 0.0, 600.0];
    let runs: Vec<Inputs<f64>> = stems.iter().map(|&n| fixtures::thinned_to(base.clone(), n)).collect();
    let objective = likelihood(&base, &[Var::dbh, Var::biom_stem, Var::stems_n]);
    let single = assert_lanes_match_single_runs(&runs, &objective);
    assert!(single.iter().all(|v| v.is_finite()), "{single:?}");
    // the masked lanes lost the first cohort's later observations: their sums differ
    assert_ne!(single[1], single[0]);
    assert_eq!(single[1].to_bits(), single[4].to_bits(), "the same masking and the same state before it");
}

#[test]
fn loglikelihood_on_lanes_where_lanes_differ_in_nan() {
    // NaN from a month on in lanes 0 (the lane a first-lane test would look at; the vapour
    // pressure deficit of month 150) and 5 (the stem fraction removed by the first thinning,
    // month 120), and from month 1 in lane 3 (a NaN parameter)
    let base = fixtures::example();
    let mut runs = vec![base.clone(); 8];
    std::sync::Arc::make_mut(&mut runs[0].climate).vpd_day[150] = f64::NAN;
    runs[5].species[0].thinning[0].stem = f64::NAN;
    runs[3].species[0].parameters.pFS20 = f64::NAN;
    for (i, r) in runs.iter_mut().enumerate() {
        r.species[0].fertility = 0.4 + 0.05 * i as f64;
    }
    let objective = likelihood(&base, &[Var::dbh, Var::height, Var::biom_foliage]);
    let single = assert_lanes_match_single_runs(&runs, &objective);
    assert!(single.iter().all(|v| v.is_finite()), "NaN cells are skipped: {single:?}");
    assert_eq!(single[3], 0.0, "every December cell of the NaN-parameter run is NaN: nothing counted");
    assert!(single[0] > single[1] && single[5] > single[1], "fewer (negative) terms where NaN: {single:?}");
    // NaN cells propagating: exactly the NaN lanes are NaN, the others keep their value
    let strict = assert_lanes_match_single_runs_with(&runs, &objective, NanCells::Propagate);
    for (i, (a, b)) in single.iter().zip(&strict).enumerate() {
        if [0, 3, 5].contains(&i) {
            assert!(b.is_nan(), "lane {i}: {b}");
        } else {
            assert_eq!(a.to_bits(), b.to_bits(), "lane {i}");
        }
    }
    assert_eq!(
        evaluate(&runs[1], &RunOptions::default(), &objective, &objective.sigmas().1).to_bits(),
        single[1].to_bits()
    );
}

#[test]
fn output_objective_on_lanes_where_lanes_differ_in_masking() {
    let base = fixtures::example();
    let stems = [900.0, 0.0, 800.0, 700.0, 0.0, 950.0, 0.0, 600.0];
    let runs: Vec<Inputs<f64>> = stems.iter().map(|&n| fixtures::thinned_to(base.clone(), n)).collect();
    let last = base.n_months() - 1;
    let objective = Objective::Output { species: 0, variable: Var::biom_stem, month: last };
    let single = assert_lanes_match_single_runs(&runs, &objective);
    assert!(single[1].is_nan() && single[0].is_finite(), "a masked cell is NaN: {single:?}");
}
