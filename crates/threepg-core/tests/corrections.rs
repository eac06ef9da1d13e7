//! The opt-in corrections (`RunOptions::corrections`, `docs/r3pg-differences.md`): each one on
//! a case built to trigger its behaviour, against r3PG's behaviour on the same case; then the
//! effect of each on the 22 reference cases (the table of the docs, printed by
//! `effect_on_reference_cases`).

use threepg_core::size_distribution::gamma;
use threepg_core::*;
use threepg_testkit::fixtures::two_cohorts;
use threepg_testkit::shared;

fn example() -> Inputs<f64> {
    threepg_core::example::inputs()
}

fn run_with(inputs: &Inputs<f64>, corrections: Corrections) -> FullOutput {
    let mut out = FullOutput::new();
    run(inputs, &RunOptions { corrections, ..RunOptions::default() }, &mut out);
    out
}

fn r3pg(inputs: &Inputs<f64>) -> FullOutput {
    run_with(inputs, Corrections::NONE)
}

fn rows(out: &FullOutput) -> std::ops::Range<usize> {
    1..out.n_months()
}

/// D1: with the correction the two identical cohorts of a 3-PGpjs stand absorb the same light
/// in every month, December included (r3PG: the second reads the next month, 0 in December).
#[test]
fn d1_every_species_reads_the_current_month() {
    let inputs = two_cohorts(Settings::default());
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D1));
    for m in rows(&new) {
        let (a0, a1) = (new.get(m, 0, Var::apar).unwrap(), new.get(m, 1, Var::apar).unwrap());
        assert_eq!(a0.to_bits(), a1.to_bits(), "month {m}");
        assert!(a1 > 0.0);
        assert_eq!(new.get(m, 0, Var::biom_stem), new.get(m, 1, Var::biom_stem));
    }
    let december = rows(&old).find(|&m| old.dates[m].month == 12).unwrap();
    assert_eq!(old.get(december, 1, Var::apar), Some(0.0));
    // the first cohort's light is r3PG's in month 1 (same state, its own month)
    assert_eq!(old.get(1, 0, Var::apar), new.get(1, 0, Var::apar));
}

/// D3: with LAImaxIntcptn = 0 two cohorts intercept, together, MaxIntcptn of the rain, as one
/// cohort does (r3PG: twice as much).
#[test]
fn d3_interception_weighted_by_lai_share() {
    let mut one = example();
    one.species[0].parameters.LAImaxIntcptn = 0.0;
    one.species[0].thinning.clear();
    let mut two = two_cohorts(Settings::default());
    for sp in &mut two.species {
        sp.parameters.LAImaxIntcptn = 0.0;
    }
    let total = |o: &FullOutput, m: usize| (0..o.n_species).map(|s| o.get(m, s, Var::prcp_interc).unwrap()).sum();
    let (one_old, two_old, two_new) = (r3pg(&one), r3pg(&two), run_with(&two, Corrections::D3));
    let max = one.species[0].parameters.MaxIntcptn;
    for m in [1, 5, 17] {
        let prcp = two_new.get(m, 0, Var::prcp).unwrap();
        let t: f64 = total(&two_new, m);
        assert!((t - max * prcp).abs() <= 1e-12 * t, "month {m}: {t} vs {}", max * prcp);
        assert!((total(&two_old, m) - 2.0 * max * prcp).abs() <= 1e-12 * t);
    }
    // one leafy cohort: the share is 1, so nothing changes
    assert_eq!(total(&one_old, 5), total(&run_with(&one, Corrections::D3), 5));
}

/// D4: a cohort planted after the start, with stress mortality at every age, in a stand with
/// an established one: before it is planted r3PG's 0/0 (and its NaN partitioning at negative
/// ages) makes the empty cohort NaN and, through ΣLAI, the production of the established one
/// too; with the correction the empty cohort rests and both stay finite.
#[test]
fn d4_a_cohort_without_trees_rests() {
    let mut inputs = two_cohorts(Settings::default());
    inputs.species[1].planted = YearMonth::new(2005, 1);
    inputs.species[1].parameters.tgammaN = 0.0;
    let planted = (inputs.species[1].planted.index() - inputs.site.from.index()) as usize;
    // (the age modifier at the planting month's negative age is NaN: D16 keeps it out)
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D4.union(Corrections::D16)));
    let d4 = run_with(&inputs, Corrections::D4);
    assert!((1..planted).all(|m| d4.get(m, 0, Var::gpp).unwrap().is_finite()));
    assert!(d4.get(planted + 1, 0, Var::gpp).unwrap().is_nan());
    assert!(old.get(3, 0, Var::gpp).unwrap().is_nan());
    assert!(old.get(3, 0, Var::biom_foliage_debt).unwrap().is_nan());
    // (from 2017 the new cohort outgrows it and self-thinning removes it)
    for m in 1..planted + 120 {
        for v in [Var::gpp, Var::biom_stem, Var::biom_foliage_debt, Var::lai, Var::stems_n, Var::dbh, Var::asw] {
            assert!(new.get(m, 0, v).is_some_and(f64::is_finite), "{v:?} month {m}: {:?}", new.get(m, 0, v));
        }
    }
    for m in rows(&new) {
        assert!(new.get(m, 1, Var::biom_stem).into_iter().all(f64::is_finite), "month {m}");
    }
    // the established cohort grows on; the new one from its tabled stocks, losing trees at gammaN1
    let last = new.n_months() - 1;
    let later = planted + 60;
    // r3PG: NaN production is no growth, the established cohort stops (after its first month)
    let (stem_old, stem_new) =
        (old.get(planted - 1, 0, Var::biom_stem).unwrap(), new.get(planted - 1, 0, Var::biom_stem).unwrap());
    assert!(
        stem_old < 1.001 * inputs.species[0].biom_stem && stem_new > inputs.species[0].biom_stem + 5.0,
        "{stem_old} {stem_new}"
    );
    assert!(new.get(later, 0, Var::biom_stem).unwrap() > old.get(later, 0, Var::biom_stem).unwrap());
    assert!(new.get(planted - 1, 1, Var::stems_n).is_none());
    let (n0, n1) = (inputs.species[1].stems_n, new.get(planted + 1, 1, Var::stems_n).unwrap());
    assert!(n1 < n0 && n1 > 0.99 * n0, "{n1}");
    assert!(new.get(last, 1, Var::biom_stem).unwrap() > inputs.species[1].biom_stem);
}

/// D7: with kF = 3 r3PG's frost modifier is negative in winter and an evergreen gets a foliage
/// debt; corrected, it is 0 (no production) and the debt never appears.
#[test]
fn d7_frost_modifier_floored_at_zero() {
    let mut inputs = example();
    inputs.species[0].parameters.kF = 3.0;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D7));
    let jan = rows(&new).find(|&m| new.dates[m].month == 1).unwrap();
    assert!(old.get(jan, 0, Var::f_frost).unwrap() < 0.0);
    assert_eq!(new.get(jan, 0, Var::f_frost), Some(0.0));
    assert_eq!(new.get(jan, 0, Var::gpp), Some(0.0));
    assert!(rows(&old).any(|m| old.get(m, 0, Var::biom_foliage_debt).unwrap() > 0.0));
    assert!(rows(&new).all(|m| new.get(m, 0, Var::biom_foliage_debt) == Some(0.0)));
    // where frost is mild the modifier is r3PG's
    let may = rows(&new).find(|&m| new.dates[m].month == 5).unwrap();
    let days = 31.0;
    let frost = new.get(may, 0, Var::frost_days).unwrap();
    assert_eq!(new.get(may, 0, Var::f_frost), Some(1.0 - 3.0 * (frost / days)));
}

/// D8: the example (stress mortality every month, two thinnings): corrected, the written volume
/// is that of the month's final trees, and volume_cum sums the signed changes, so it is the
/// standing volume plus all that was thinned or died.
#[test]
fn d8_volume_after_mortality_and_signed_change() {
    let inputs = example();
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D8));
    let p = &inputs.species[0].parameters;
    // the allometric volume (aV > 0) of the written dbh, height and stems
    let allometric = |o: &FullOutput, m: usize| {
        let (d, h, n) =
            (o.get(m, 0, Var::dbh).unwrap(), o.get(m, 0, Var::height).unwrap(), o.get(m, 0, Var::stems_n).unwrap());
        p.aV * d.powf(p.nVB) * h.powf(p.nVH) * (d * d * h).powf(p.nVBH) * n
    };
    let mut stale = 0;
    for m in rows(&new) {
        let v = new.get(m, 0, Var::volume).unwrap();
        assert!((v - allometric(&new, m)).abs() <= 1e-12 * v, "month {m}");
        let old_v = old.get(m, 0, Var::volume).unwrap();
        if (old_v - allometric(&old, m)).abs() > 1e-9 * old_v {
            stale += 1;
        }
        let (cum, cum_before) = (new.get(m, 0, Var::volume_cum).unwrap(), new.get(m - 1, 0, Var::volume_cum).unwrap());
        let change = new.get(m, 0, Var::volume_change).unwrap();
        assert!((cum - cum_before - change).abs() <= 1e-9 * cum, "month {m}");
    }
    assert!(stale > 300, "r3PG's volume is before mortality in {stale} months");
    // r3PG never has a negative change; here leafless growth stops and dormant months, thinnings
    // and deaths move the volume only through the bookkeeping
    let last = new.n_months() - 1;
    let cum = new.get(last, 0, Var::volume_cum).unwrap();
    let standing = new.get(last, 0, Var::volume).unwrap();
    assert!(cum > standing + 100.0, "{cum} vs {standing}: the thinned and dead volume is counted");
    assert!(rows(&old).all(|m| old.get(m, 0, Var::volume_change).unwrap() >= 0.0));
}

/// D10: with aH = 0 every height is 0 and r3PG's relative height is 0/0 = NaN, which makes a
/// crown width with a relative-height exponent NaN; corrected, the relative height is 1.
#[test]
fn d10_relative_height_one_when_the_mean_height_is_zero() {
    let mut inputs = example();
    inputs.species[0].parameters.aH = 0.0;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D10));
    assert!(inputs.species[0].parameters.nKrh != 0.0);
    assert!(old.get(2, 0, Var::height_rel).unwrap().is_nan());
    assert!(old.get(2, 0, Var::crown_width).unwrap().is_nan());
    for m in rows(&new) {
        assert_eq!(new.get(m, 0, Var::height_rel), Some(1.0));
        assert!(new.get(m, 0, Var::crown_width).unwrap() > 0.0);
        // nothing else depends on it here (pow(NaN, 0) = pow(1, 0))
        assert_eq!(new.get(m, 0, Var::dbh), old.get(m, 0, Var::dbh));
    }
}

/// D11: a southern deciduous species leafless from May to December (leaffall 5, leafgrow 12):
/// its leaves come out in January. r3PG compares January with "month 0", not December, and
/// misses the leaf-out: no light in January.
#[test]
fn d11_leaf_out_in_january_after_a_leafless_december() {
    let mut inputs = example();
    inputs.species[0].parameters.leaffall = 5.0;
    inputs.species[0].parameters.leafgrow = 12.0;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D11));
    let januaries: Vec<usize> = rows(&new).filter(|&m| new.dates[m].month == 1).collect();
    assert!(januaries.len() >= 20);
    for &m in &januaries[1..] {
        assert_eq!(old.get(m, 0, Var::apar), Some(0.0), "month {m}");
        assert!(new.get(m, 0, Var::apar).unwrap() > 0.0, "month {m}");
        assert!(new.get(m, 0, Var::gpp).unwrap() > 0.0);
        // December is leafless in both
        assert_eq!(new.get(m - 1, 0, Var::lai), Some(0.0));
    }
}

/// D12: 3-PGmix light in the first month of a run started in May, at 51.76 °N: the state is
/// the same, so λh differs only by the low-sun term `0.00097 · 1.08259^zenith`, which r3PG's
/// June zenith (φ + δ ≈ 75°) has and the noon zenith (φ − δ ≈ 28.5° < 30°) has not.
#[test]
fn d12_noon_zenith_angle_in_the_mix_light() {
    let mut inputs = example();
    inputs.site.from = YearMonth::new(2000, 5);
    inputs.settings.light_model = SubModel::Mix;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D12));
    assert_eq!(new.dates[1].month, 6);
    let z_old = solar::solar_zenith_angle(inputs.site.latitude, Corrections::NONE)[5];
    let z_new = solar::solar_zenith_angle(inputs.site.latitude, Corrections::D12)[5];
    assert!(z_old > 70.0 && z_new < 30.0, "{z_old} {z_new}");
    let (lh_old, lh_new) = (old.get(1, 0, Var::lambda_h).unwrap(), new.get(1, 0, Var::lambda_h).unwrap());
    let sun = 0.00097 * 1.08259f64.powf(z_old);
    assert!((lh_old - lh_new - sun).abs() < 1e-12, "{lh_old} − {lh_new} vs {sun}");
    assert!(new.get(1, 0, Var::apar).unwrap() < old.get(1, 0, Var::apar).unwrap());
}

/// D13: with the bias correction the written coefficient of variation of dbh is that of the
/// written Weibull distribution with the exact Γ (r3PG's Stirling series is 5e−4 off), and the
/// basal area is that of the written dbh with the exact π.
#[test]
fn d13_exact_constants_and_gamma() {
    let mut inputs = example();
    inputs.settings.correct_bias = true;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D13));
    let cv = |o: &FullOutput, m: usize| {
        let (scale, shape, loc) = (
            o.get(m, 0, Var::Dweibullscale).unwrap(),
            o.get(m, 0, Var::Dweibullshape).unwrap(),
            o.get(m, 0, Var::Dweibulllocation).unwrap(),
        );
        let g1 = gamma(1.0 + 1.0 / shape);
        (scale * scale * (gamma(1.0 + 2.0 / shape) - g1 * g1)).sqrt() / (loc + scale * g1)
    };
    let mut off = 0;
    for m in rows(&new) {
        let written = new.get(m, 0, Var::CVdbhDistribution).unwrap();
        assert!((written - cv(&new, m)).abs() <= 1e-12 * written, "month {m}: {written} vs {}", cv(&new, m));
        let r3 = old.get(m, 0, Var::CVdbhDistribution).unwrap();
        if (r3 - cv(&old, m)).abs() > 1e-6 * r3 {
            off += 1;
        }
    }
    assert_eq!(off, new.n_months() - 1, "r3PG's CV is not the exact one in every month");
    // without the bias correction, basal area = π D² N / 4 / 10⁴ exactly
    let plain = run_with(&example(), Corrections::D13);
    for m in rows(&plain) {
        let (d, n) = (plain.get(m, 0, Var::dbh).unwrap(), plain.get(m, 0, Var::stems_n).unwrap());
        let ba = d * d / 4.0 * std::f64::consts::PI * n / 10000.0;
        assert_eq!(plain.get(m, 0, Var::basal_area), Some(ba), "month {m}");
    }
}

/// D15: two thinnings at the same age: corrected, both in the month the age is reached (the
/// stand goes to the second target at once); r3PG applies the second a month later.
#[test]
fn d15_every_due_thinning_in_its_month() {
    let mut inputs = example();
    let first = inputs.species[0].thinning[0];
    inputs.species[0].thinning.insert(1, Thinning { stems_n: 700.0, ..first });
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D15));
    let age = |m: usize| {
        let (from, planted) = (inputs.site.from, inputs.species[0].planted);
        (12 * (from.year - planted.year) as i64 + from.month as i64 - planted.month as i64 + m as i64) as f64 / 12.0
    };
    let m = rows(&new).find(|&m| age(m) >= first.age).unwrap();
    // the targets less a month's stress mortality (0.5 %/year)
    let near = |o: &FullOutput, m: usize, target: f64| {
        let n = o.get(m, 0, Var::stems_n).unwrap();
        n < target && n > 0.999 * target
    };
    assert!(near(&old, m, 900.0) && near(&old, m + 1, 700.0));
    assert!(near(&new, m, 700.0) && near(&new, m + 1, 700.0));
    assert!(new.get(m - 1, 0, Var::stems_n).unwrap() > 900.0);
}

/// D16: a cohort planted in June in a mixture (no stress mortality and nAge = 0, so that r3PG's
/// run has no NaN): corrected, its stocks and trees at the end of the planting month are the
/// tabled ones; r3PG has already taken litterfall and root turnover from them.
#[test]
fn d16_new_cohort_enters_with_its_tabled_stocks() {
    let mut inputs = two_cohorts(Settings::default());
    let sp = &mut inputs.species[1];
    sp.planted = YearMonth::new(2003, 6);
    sp.parameters.nAge = 0.0;
    sp.parameters.gammaN0 = 0.0;
    sp.parameters.gammaN1 = 0.0;
    sp.parameters.gammaF1 = 0.01;
    sp.parameters.gammaR = 0.02;
    let sp = inputs.species[1].clone();
    let m = (sp.planted.index() - inputs.site.from.index()) as usize;
    let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::D16));
    assert!(new.get(m - 1, 1, Var::stems_n).is_none());
    for (v, x) in [(Var::biom_stem, sp.biom_stem), (Var::biom_foliage, sp.biom_foliage), (Var::biom_root, sp.biom_root)]
    {
        assert_eq!(new.get(m, 1, v), Some(x), "{v:?}");
    }
    assert_eq!(new.get(m, 1, Var::stems_n), Some(sp.stems_n));
    assert!(old.get(m, 1, Var::biom_foliage).unwrap() < sp.biom_foliage);
    assert!(old.get(m, 1, Var::biom_root).unwrap() < sp.biom_root);
    assert_eq!(new.get(m, 1, Var::biom_loss_foliage), Some(0.0));
    assert!(old.get(m, 1, Var::biom_loss_foliage).unwrap() > 0.0);
    // no light in that month in both; from the next month on it grows
    assert_eq!(old.get(m, 1, Var::apar), Some(0.0));
    assert_eq!(new.get(m, 1, Var::apar), Some(0.0));
    assert!(new.get(m + 1, 1, Var::apar).unwrap() > 0.0);
    assert!(new.get(m + 1, 1, Var::biom_stem).unwrap() > sp.biom_stem);
    // the other cohort's month is r3PG's
    assert_eq!(new.get(m, 0, Var::biom_stem), old.get(m, 0, Var::biom_stem));
}

/// Every correction at once runs the reference cases to finite stocks where r3PG's are finite.
#[test]
fn all_corrections_together() {
    let Some(shared) = shared::dir() else { return };
    for case in shared::cases(&shared) {
        let inputs = shared::resolved_inputs(&case);
        let (old, new) = (r3pg(&inputs), run_with(&inputs, Corrections::ALL));
        for m in 0..old.n_months() {
            for s in 0..old.n_species {
                for v in [Var::biom_stem, Var::biom_foliage, Var::biom_root, Var::stems_n, Var::asw] {
                    if let Some(x) = old.get(m, s, v).filter(|x| x.is_finite()) {
                        let y = new.get(m, s, v);
                        assert!(y.is_some_and(f64::is_finite), "{}: {v:?} {x} → {y:?}", case.display());
                    }
                }
            }
        }
    }
}

/// What each correction changes in the 22 reference cases, as the table of
/// `docs/r3pg-differences.md` (`cargo test --release -p threepg-core --test corrections effect
/// -- --nocapture` prints it): per output group, the largest change of a variable of a species
/// in some month relative to that variable's largest magnitude in the r3PG run,
/// `max_m |c_m − r_m| / max_m |r_m|`, over the cells where both are finite; the largest relative
/// change `|c − r| / max(|c|, |r|)` of the stem biomass in the last month; and the number of
/// cases in which any value changes.
///
/// Checks that no correction makes a value finite in one run only (on these cases), and which
/// corrections the cases trigger: their triggers (kF > 1, LAImaxIntcptn ≤ 0 in a mixture or a
/// leafless stand, an empty cohort with gammaN > 0, aH = 0 with a relative-height exponent,
/// leafgrow or leaffall in December with a southern season, thinnings due together with trees
/// to remove) are in none of them.
#[test]
fn effect_on_reference_cases() {
    let Some(shared) = shared::dir() else { return };
    let cases: Vec<Inputs<f64>> = shared::cases(&shared).iter().map(|c| shared::resolved_inputs(c)).collect();
    assert!(cases.len() >= 22);
    let groups = catalogue::GROUPS;
    let defaults: Vec<FullOutput> = cases.iter().map(r3pg).collect();
    let untriggered =
        [Corrections::D3, Corrections::D4, Corrections::D7, Corrections::D10, Corrections::D11, Corrections::D15];
    println!("| correction | {} | biom_stem at the end | cases changed |", groups.join(" | "));
    println!("|---|{}---|---|", "---|".repeat(groups.len()));
    let singles = Corrections::ALL.numbers().map(|n| Corrections::of(n).unwrap());
    for corr in singles.chain([Corrections::ALL]) {
        let mut worst = vec![0.0f64; groups.len()];
        let (mut end, mut changed) = (0.0f64, 0);
        for (inputs, old) in cases.iter().zip(&defaults) {
            let new = run_with(inputs, corr);
            let finite = |x: Option<f64>| x.filter(|x| x.is_finite());
            let mut case_changed = false;
            for s in 0..old.n_species {
                for &v in Var::ALL {
                    let g = groups.iter().position(|&g| g == v.info().group).unwrap();
                    let (mut scale, mut diff) = (0.0f64, 0.0f64);
                    for m in 0..old.n_months() {
                        let (a, b) = (old.get(m, s, v), new.get(m, s, v));
                        match (finite(a), finite(b)) {
                            (Some(a), Some(b)) => {
                                scale = scale.max(a.abs());
                                diff = diff.max((a - b).abs());
                            }
                            (None, None) => {}
                            _ => panic!("{corr}: {v:?} of species {s} in month {m}: {a:?} → {b:?}"),
                        }
                    }
                    case_changed |= diff > 0.0;
                    if diff > 0.0 {
                        worst[g] = worst[g].max(if scale > 0.0 { diff / scale } else { f64::INFINITY });
                    }
                }
                let last = old.n_months() - 1;
                if let (Some(a), Some(b)) = (old.get(last, s, Var::biom_stem), new.get(last, s, Var::biom_stem)) {
                    end = end.max((a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE));
                }
            }
            changed += case_changed as usize;
        }
        let show = |w: f64| if w == 0.0 { "0".to_string() } else { format!("{w:.1e}") };
        let cells: Vec<String> = worst.iter().map(|&w| show(w)).collect();
        let name = if corr == Corrections::ALL { "all".to_string() } else { corr.to_string() };
        println!("| {name} | {} | {} | {changed} |", cells.join(" | "), show(end));
        assert_eq!(changed == 0, untriggered.contains(&corr), "{corr} changes {changed} cases");
    }
}
