//! Pins the r3PG behaviours that look wrong but that threepg reproduces by default
//! (`docs/r3pg-differences.md` lists them; each test here names its entry).

use threepg_core::*;
use threepg_testkit::fixtures::two_cohorts;

fn example() -> Inputs<f64> {
    threepg_core::example::inputs()
}

fn full(inputs: &Inputs<f64>) -> FullOutput {
    let mut out = FullOutput::new();
    run(inputs, &RunOptions::default(), &mut out);
    out
}

/// D1: with 3-PGpjs light, species 2 absorbs the next month's radiation with the next month's
/// day count, and none in December.
#[test]
fn d1_pjs_light_of_later_species_reads_the_next_month() {
    let out = full(&two_cohorts(Settings::default()));
    // in month 1 both cohorts are still identical: only the radiation and day count differ
    let rad = |m: usize| out.get(m, 0, Var::solar_rad).unwrap() * constants::days_in_month(out.dates[m].month as usize);
    let (a0, a1) = (out.get(1, 0, Var::apar).unwrap(), out.get(1, 1, Var::apar).unwrap());
    assert!((a1 - a0 / rad(1) * rad(2)).abs() <= 1e-12 * a1, "{a1} vs {}", a0 / rad(1) * rad(2));
    let mut decembers = 0;
    for m in 1..out.n_months() {
        if out.dates[m].month == 12 && out.get(m, 1, Var::apar).is_some() {
            assert_eq!(out.get(m, 1, Var::apar), Some(0.0));
            assert!(out.get(m, 0, Var::apar).into_iter().all(|a| a > 0.0));
            decembers += 1;
        }
    }
    assert!(decembers >= 3, "{decembers}");
}

/// D2: soil evaporation (3-PGmix transpiration) uses the first species' Qa and Qb.
#[test]
fn d2_soil_evaporation_uses_first_species_net_radiation() {
    let mix = Settings { light_model: SubModel::Mix, transp_model: SubModel::Mix, ..Settings::default() };
    let base = two_cohorts(mix);
    let soil = |inputs: &Inputs<f64>| full(inputs).get(6, 0, Var::evapotra_soil).unwrap();
    let mut second = base.clone();
    second.species[1].parameters.Qa = -10.0;
    let mut first = base.clone();
    first.species[0].parameters.Qa = -10.0;
    // changing the second species' Qa changes its transpiration, and through the water
    // balance later months; but not this month's soil term beyond that feedback
    let month1 = |inputs: &Inputs<f64>| full(inputs).get(1, 0, Var::evapotra_soil).unwrap();
    assert_eq!(month1(&base), month1(&second));
    assert_ne!(month1(&base), month1(&first));
    assert!(soil(&base).is_finite());
}

/// D3: with LAImaxIntcptn ≤ 0 every species intercepts MaxIntcptn of the rain, whatever its LAI:
/// two cohorts intercept twice as much as one.
#[test]
fn d3_interception_is_counted_once_per_species() {
    let mut one = example();
    one.species[0].parameters.LAImaxIntcptn = 0.0;
    let mut two = two_cohorts(Settings::default());
    two.species[0].parameters.LAImaxIntcptn = 0.0;
    two.species[1].parameters.LAImaxIntcptn = 0.0;
    let (a, b) = (full(&one), full(&two));
    let total = |o: &FullOutput, n: usize| (0..n).map(|s| o.get(5, s, Var::prcp_interc).unwrap()).sum::<f64>();
    assert!((total(&b, 2) - 2.0 * total(&a, 1)).abs() < 1e-12);
}

/// D4: stress mortality divides by the stem number, so a cohort without trees and with
/// gammaN > 0 gets NaN stocks (0/0); here a cohort planted after the start.
#[test]
fn d4_stress_mortality_of_an_empty_cohort_is_nan() {
    let mut inputs = example();
    inputs.species[0].planted = YearMonth::new(2005, 1); // after the start: no trees until then
    inputs.species[0].parameters.tgammaN = 0.0; // gammaN = gammaN1 > 0 at every age
    let out = full(&inputs);
    // the cohort is masked before planting; its hidden state is NaN and stays so (r3PG)
    assert!(out.get(3, 0, Var::biom_stem).is_none());
    let mut raw = Vec::new();
    struct Raw<'a>(&'a mut Vec<f64>);
    impl Observer<f64> for Raw<'_> {
        fn month(&mut self, v: &MonthView<'_, f64>) {
            self.0.push(v.value(0, Var::biom_foliage));
        }
    }
    run(&inputs, &RunOptions::default(), &mut Raw(&mut raw));
    assert!(raw[3].is_nan());
}

/// D5: the first call of r3PG in a process makes an extra size correction in month 2
/// (a static flag); `RunOptions::first_call` reproduces it and the default matches every later
/// call. It changes nothing for a single 3-PGpjs cohort without bias correction (checked here);
/// the reference test compares the bias-corrected and 3-PGmix cases with r3PG's
/// `output_first_call.csv`.
#[test]
fn d5_first_call_changes_nothing_without_bias_or_mixture() {
    let inputs = example();
    let run_with = |first_call| {
        let mut out = FullOutput::new();
        run(&inputs, &RunOptions { first_call, ..RunOptions::default() }, &mut out);
        (1..out.n_months()).map(|m| out.get(m, 0, Var::dbh).unwrap()).collect::<Vec<_>>()
    };
    assert_eq!(run_with(false), run_with(true));
}

/// D6: without the bias correction r3PG leaves the Weibull outputs undefined (garbage);
/// threepg writes NaN there.
#[test]
fn d6_weibull_outputs_are_undefined_without_bias_correction() {
    let out = full(&example());
    for v in [Var::Dweibullscale, Var::CVdbhDistribution, Var::wsweibulllocation] {
        assert!(out.get(3, 0, v).unwrap().is_nan());
    }
    assert_eq!(out.get(3, 0, Var::DrelBiaspFS), Some(0.0));
}

/// D7: the frost modifier has no floor: kF > 1 makes it negative, and negative NPP becomes
/// foliage debt even for an evergreen.
#[test]
fn d7_frost_modifier_can_be_negative() {
    let mut inputs = example();
    inputs.species[0].parameters.kF = 3.0;
    let out = full(&inputs);
    let jan = (1..out.n_months()).find(|&m| out.dates[m].month == 1).unwrap();
    assert!(out.get(jan, 0, Var::f_frost).unwrap() < 0.0);
    assert!((1..out.n_months()).any(|m| out.get(m, 0, Var::biom_foliage_debt).unwrap() > 0.0));
}

/// D8: volume_change is clamped at 0, so losses from mortality never show, and volume_cum
/// ignores removals; volume_mai is Inf at age 0.
#[test]
fn d8_volume_bookkeeping() {
    let out = full(&example());
    assert!((1..out.n_months()).all(|m| out.get(m, 0, Var::volume_change).unwrap() >= 0.0));
    let mut young = example();
    young.species[0].planted = young.site.from;
    assert_eq!(full(&young).get(0, 0, Var::volume_mai), Some(f64::INFINITY));
}

/// D9: fNn = 0 switches the nutrition modifier off and also overwrites fN0 with 1; soil class 0
/// sets SWconst = 999, so f_sw is close to, but not exactly, 1.
#[test]
fn d9_switch_values() {
    let mut inputs = example();
    inputs.site.soil_class = 0;
    inputs.site.asw_i = 50.0;
    inputs.species[0].parameters.SWpower = 1.0;
    let out = full(&inputs);
    let f_sw = out.get(1, 0, Var::f_sw).unwrap();
    assert!(f_sw < 1.0 && f_sw > 0.999, "{f_sw}");
    inputs.species[0].parameters.fNn = 0.0;
    inputs.species[0].parameters.fN0 = 0.2;
    assert_eq!(full(&inputs).get(1, 0, Var::f_nutr), Some(1.0));
}

/// D10: with the default aH = 0 heights are 0 and the relative height is 0/0 = NaN; the
/// allometry still works because pow(NaN, 0) = 1.
#[test]
fn d10_relative_height_nan_with_default_height_parameters() {
    let mut inputs = example();
    inputs.species[0].parameters.aH = 0.0;
    let out = full(&inputs);
    assert!(out.get(2, 0, Var::height_rel).unwrap().is_nan());
    assert!(out.get(2, 0, Var::dbh).unwrap().is_finite());
}
