//! Gradients of the model checked against central finite differences (Richardson-extrapolated),
//! forward against reverse mode, and the primal of dual/tape runs against the f64 run, on r3PG
//! reference cases (their `resolved/` inputs; data at `THREEPG_SHARED`, default `../shared`
//! beside the workspace; without it every test prints a SKIPPED line and passes).
//!
//! Tolerances: forward vs reverse `1e-10` relative; gradient vs finite differences `1e-6`
//! relative, with an absolute floor at the finite differences' rounding noise
//! (`1e-9 · (|f| + 1) / max(|x|, 1e-3)`); entries under that floor are counted separately.
//! Every point excluded from the finite-difference check is listed in its test with the reason.
//!
//! Heavy: run in release (`cargo test -p threepg-diff --release`).

use threepg_testkit::fixtures::two_cohorts;
use threepg_testkit::shared;

use std::path::PathBuf;
use threepg_core::{run, Inputs, MonthView, Observer, Real, RunOptions, Var as Out, PARAMETERS};
use threepg_diff::*;

fn case(name: &str) -> Option<(PathBuf, Inputs<f64>)> {
    let shared = shared::dir()?;
    let dir = shared.join("reference").join(name);
    let inputs = shared::resolved_inputs(&dir);
    Some((shared, inputs))
}

fn solling_likelihood(shared: &std::path::Path, inputs: &Inputs<f64>) -> LogLikelihood {
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let observations = threepg_io::read_observations(&shared.join("data/solling/observ_solling.csv"), &names).unwrap();
    LogLikelihood { observations, sigmas: shared::solling_sigmas(shared) }
}

/// The f64 objective with `wrt` set to `x`.
fn f_at(inputs: &Inputs<f64>, opt: &RunOptions, objective: &Objective, wrt: &Wrt, x: f64) -> f64 {
    let mut i = inputs.clone();
    let mut o = objective.clone();
    set(&mut i, &mut o, wrt, x).unwrap();
    value(&i, opt, &o)
}

/// Checks forward = reverse (1e-10), primal = f64 (bitwise) and gradient = finite differences
/// (1e-6) for every entry of `wrt` not in `skip` (which lists (entry, reason)). Returns the
/// reverse gradient.
fn check(label: &str, inputs: &Inputs<f64>, objective: &Objective, wrt: &[Wrt], skip: &[(Wrt, &str)]) -> Vec<f64> {
    check_with(label, &RunOptions::default(), inputs, objective, wrt, skip)
}

/// [`check`] with run options `opt` (corrections of r3PG's behaviours, ...).
fn check_with(
    label: &str,
    opt: &RunOptions,
    inputs: &Inputs<f64>,
    objective: &Objective,
    wrt: &[Wrt],
    skip: &[(Wrt, &str)],
) -> Vec<f64> {
    let opt = *opt;
    let f0 = value(inputs, &opt, objective);
    assert!(f0.is_finite(), "{label}: objective {f0}");
    let fwd = gradient_with(inputs, &opt, wrt, objective, Mode::Forward).unwrap();
    let rev = gradient_with(inputs, &opt, wrt, objective, Mode::Reverse).unwrap();
    assert_eq!(fwd.value.to_bits(), f0.to_bits(), "{label}: forward-mode primal differs from the f64 run");
    assert_eq!(rev.value.to_bits(), f0.to_bits(), "{label}: reverse-mode primal differs from the f64 run");
    println!(
        "\n{label}: f = {f0:.12e}; tape {} nodes ({:.2} MB); {} forward runs",
        rev.tape_nodes,
        rev.tape_bytes as f64 / 1e6,
        fwd.runs
    );
    println!(
        "  {:<34} {:>13} {:>22} {:>22} {:>10} {:>10}",
        "wrt", "x", "reverse", "fin. diff.", "|f-r|rel", "|g-fd|rel"
    );
    let mut failures = Vec::new();
    let (mut n_rel, mut n_floor, mut n_nonzero) = (0, 0, 0);
    for (k, w) in wrt.iter().enumerate() {
        let (gf, gr) = (fwd.gradient[k], rev.gradient[k]);
        let x = get(inputs, objective, w).unwrap();
        let scale = x.abs().max(1e-3);
        let fr_floor = 1e-15 * (f0.abs() + 1.0) / scale;
        let fr = (gf - gr).abs() / gf.abs().max(gr.abs()).max(1e-300);
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN gradient must fail
        if !((gf - gr).abs() <= 1e-10 * gf.abs().max(gr.abs()) + fr_floor) {
            failures.push(format!("{w}: forward {gf:e} vs reverse {gr:e}"));
        }
        if let Some((_, why)) = skip.iter().find(|(s, _)| s == w) {
            println!("  {:<34} {x:>13.6e} {gr:>22.14e} {:>22} {fr:>10.1e}   skipped: {why}", w.to_string(), "-");
            continue;
        }
        // Richardson-extrapolated central differences at a few step sizes; the first that
        // agrees is reported. Several steps because the model has tiny genuine jumps (the
        // iteration count of the self-thinning Newton, of order tol^2) and accumulated
        // rounding that spoil a single small step.
        let d =
            |h: f64| (f_at(inputs, &opt, objective, w, x + h) - f_at(inputs, &opt, objective, w, x - h)) / (2.0 * h);
        let steps = [1e-5, 1e-4, 1e-3, 1e-6].map(|s| s * x.abs().max(1e-2));
        let mut fd = f64::NAN;
        let mut h_used = f64::NAN;
        let mut tried = Vec::new();
        for &h in &steps {
            let (d1, d2) = (d(h), d(h / 2.0));
            let r = (4.0 * d2 - d1) / 3.0;
            tried.push(format!("h {h:.0e}: {r:e}"));
            if fd.is_nan() || (gr - r).abs() < (gr - fd).abs() {
                fd = r;
                h_used = h;
            }
            if (gr - r).abs() <= 1e-6 * gr.abs().max(r.abs()) {
                break;
            }
        }
        let floor = 1e-9 * (f0.abs() + 1.0) / scale;
        let err = (gr - fd).abs();
        let rel = err / gr.abs().max(fd.abs()).max(1e-300);
        if gr != 0.0 || fd != 0.0 {
            n_nonzero += 1;
        }
        let ok = if err <= 1e-6 * gr.abs().max(fd.abs()) {
            n_rel += 1;
            true
        } else if err <= floor {
            n_floor += 1;
            true
        } else {
            false
        };
        println!(
            "  {:<34} {x:>13.6e} {gr:>22.14e} {fd:>22.14e} {fr:>10.1e} {rel:>10.1e}  h {h_used:.0e}{}",
            w.to_string(),
            if ok { "" } else { "  FAIL" }
        );
        if !ok {
            failures.push(format!("{w}: gradient {gr:e} vs finite differences ({})", tried.join(", ")));
        }
    }
    println!("  {n_rel} entries agree with finite differences to 1e-6 relative, {n_floor} within the rounding floor; {n_nonzero} nonzero; {} skipped", skip.len());
    assert!(failures.is_empty(), "{label}:\n{}", failures.join("\n"));
    rev.gradient
}

fn params(names: &[&str], species: usize) -> Vec<Wrt> {
    names.iter().map(|n| Wrt::parameter(n, species)).collect()
}

/// Branches: 3-PGpjs light/transpiration/physiology, the 14-event thinning schedule (events
/// whose target is above the current stems are consumed without cutting, the others cut),
/// stress mortality every leafy month (gammaN > 0, `min(·, N)`), the water-balance clamps,
/// f_T's Tmin/Tmax masks, the Gaussian log-likelihood and its σ.
#[test]
fn solling_loglikelihood_vignette_parameters_and_sigmas() {
    let Some((shared, inputs)) = case("solling_vignette_s1") else { return };
    let ll = solling_likelihood(&shared, &inputs);
    let mut wrt = params(&shared::VIGNETTE_20, 0);
    wrt.extend(ll.sigmas.iter().map(|s| Wrt::sigma(s.0)));
    let g = check(
        "solling_vignette_s1, log-likelihood, 20 vignette parameters + 6 sigma",
        &inputs,
        &Objective::LogLikelihood(ll),
        &wrt,
        &[],
    );
    // the likelihood depends on all 26 (thinPower and mS only through... self-thinning never
    // triggers at Solling: they have zero gradient, like the flat directions of the model doc)
    assert!(g.iter().filter(|x| **x != 0.0).count() >= 20);
}

/// The same likelihood w.r.t. all 82 parameters: forward = reverse, and the parameters whose
/// value is a number checked against finite differences (the 22 NA parameters of the vignette
/// make outputs NaN or are unused; NaN x cannot be perturbed).
#[test]
fn solling_loglikelihood_all_82_parameters() {
    let Some((shared, inputs)) = case("solling_vignette_s1") else { return };
    let ll = solling_likelihood(&shared, &inputs);
    let wrt: Vec<Wrt> = PARAMETERS.iter().map(|p| Wrt::parameter(p.name, 0)).collect();
    let skip: Vec<(Wrt, &str)> = wrt
        .iter()
        .filter(|w| get(&inputs, &Objective::LogLikelihood(ll.clone()), w).unwrap().is_nan())
        .map(|w| (w.clone(), "value is NA (NaN) in param_solling"))
        .chain(
            ["leafgrow", "leaffall"]
                .iter()
                .map(|n| (Wrt::parameter(n, 0), "integer month (truncated): piecewise constant, zero derivative; FD at 0 crosses the evergreen/deciduous switch")),
        )
        .chain(std::iter::once((
            Wrt::parameter("kF", 0),
            "kink: at kF = 1 the month 1969-12 (31 frost days of 31) has f_frost = 1 - kF*31/31 = 0 exactly; \
             left/right derivatives 18.1237/18.1223 differ, the returned one is the left one (FD check of that: scratch runs in the report)",
        )))
        .collect();
    check(
        "solling_vignette_s1, log-likelihood, all 82 parameters",
        &inputs,
        &Objective::LogLikelihood(ll),
        &wrt,
        &skip,
    );
}

/// Climate inputs and initial state, reverse mode's strength: the likelihood w.r.t. climate
/// values of several months and every initial-state value (asw_i through the clamp to
/// [asw_min, asw_max], stems, stocks, fertility).
#[test]
fn solling_loglikelihood_climate_and_initial_state() {
    let Some((shared, inputs)) = case("solling_vignette_s1") else { return };
    let ll = solling_likelihood(&shared, &inputs);
    let mut wrt = Vec::new();
    for m in [1, 7, 100, 333] {
        for v in ["tmp_ave", "tmp_max", "prcp", "srad", "frost_days", "vpd_day", "co2"] {
            wrt.push(Wrt::climate(v, m));
        }
    }
    for n in ["fertility", "stems_n", "biom_stem", "biom_root", "biom_foliage"] {
        wrt.push(Wrt::initial(n, 0));
    }
    wrt.push(Wrt::site("asw_i"));
    wrt.push(Wrt::site("asw_max"));
    wrt.push(Wrt::site("latitude"));
    check(
        "solling_vignette_s1, log-likelihood, climate and initial state",
        &inputs,
        &Objective::LogLikelihood(ll),
        &wrt,
        &[],
    );
}

/// Deciduous transitions (leafgrow 5, leaffall 11): leaf fall moves foliage into the debt,
/// leaf-out rebuilds LAI from it, the debt repayment max(NPP − debt, 0), dormant-month
/// zeroing, and the extra size corrections they trigger.
#[test]
fn vba_broadleaf_pjs_deciduous_transitions() {
    let Some((_, inputs)) = case("vba_broadleaf_pjs") else { return };
    let wrt = params(
        &[
            "SLA0", "SLA1", "gammaF1", "gammaF0", "pFS2", "pFS20", "alphaCx", "aWS", "nWS", "k", "Y", "pRx", "pRn",
            "tSLA",
        ],
        0,
    );
    let mut wrt2 = wrt.clone();
    wrt2.push(Wrt::initial("biom_foliage", 0));
    wrt2.push(Wrt::initial("biom_stem", 0));
    let n = inputs.n_months();
    check(
        "vba_broadleaf_pjs, biom_stem at the end",
        &inputs,
        &Objective::Output { species: 0, variable: Out::biom_stem, month: n - 1 },
        &wrt2,
        &[],
    );
    // a leafy month in the last year (June = leafy), LAI rebuilt from the debt in May
    let june = (0..n).rev().find(|&r| inputs.date(r).month == 6).unwrap();
    check(
        "vba_broadleaf_pjs, lai in the last June",
        &inputs,
        &Objective::Output { species: 0, variable: Out::lai, month: june },
        &wrt2,
        &[],
    );
}

/// 3-PGmix (light 2, transp 2, phys 2) with two species in layers, thinning events of both
/// species, self-thinning of Fagus (mort_thinn > 0 in 18 months: the trigger and r3PG's 5-step
/// Newton iteration, differentiated as iterated), bias correction (correct_bias 1).
#[test]
fn vba_mixture_mix_layers_thinning_self_thinning() {
    let Some((_, inputs)) = case("vba_mixture_mix") else { return };
    let n = inputs.n_months();
    let mut wrt = params(
        &[
            "wSx1000",
            "thinPower",
            "mS",
            "mF",
            "mR",
            "k",
            "aH",
            "nHB",
            "nHC",
            "aK",
            "nKB",
            "aHL",
            "alphaCx",
            "CoeffCond",
            "Y",
            "aWS",
            "nWS",
        ],
        0,
    );
    wrt.extend(params(&["k", "aH", "aK", "alphaCx", "wSx1000"], 1));
    wrt.push(Wrt::Thinning { species: 1, event: 1, field: "stems_n".into() });
    wrt.push(Wrt::Thinning { species: 0, event: 0, field: "stem".into() });
    wrt.push(Wrt::SizeDist { name: "Dscale0".into(), species: 0 });
    wrt.push(Wrt::initial("stems_n", 0));
    // the self-thinned stems of Fagus after the first self-thinning episode (month 17-22)
    check(
        "vba_mixture_mix, Fagus stems_n in month 25",
        &inputs,
        &Objective::Output { species: 0, variable: Out::stems_n, month: 24 },
        &wrt,
        &[],
    );
    check(
        "vba_mixture_mix, Pinus biom_stem at the end",
        &inputs,
        &Objective::Output { species: 1, variable: Out::biom_stem, month: n - 1 },
        &wrt,
        &[],
    );
    // mort_thinn itself in a self-thinning month (Newton's result)
    check(
        "vba_mixture_mix, Fagus mort_thinn in month 18",
        &inputs,
        &Objective::Output { species: 0, variable: Out::mort_thinn, month: 17 },
        &wrt,
        &[],
    );
}

/// Weibull bias correction (correct_bias 1, 3-PGmix): every size-distribution coefficient that
/// acts, through dbh, height and basal area.
#[test]
fn vba_evergreen_mix_bias_correction() {
    let Some((_, inputs)) = case("vba_evergreen_mix") else { return };
    let n = inputs.n_months();
    let mut wrt: Vec<Wrt> = [
        "Dscale0",
        "DscaleB",
        "DscaleC",
        "Dshape0",
        "Dshaperh",
        "DshapeC",
        "Dlocation0",
        "DlocationB",
        "Dlocationrh",
        "DlocationC",
        "wsscale0",
        "wsscaleB",
        "wsscalet",
        "wsscaleC",
        "wsshape0",
        "wsshaperh",
        "wsshapeC",
        "wslocation0",
        "wslocationB",
        "wslocationt",
    ]
    .iter()
    .map(|s| Wrt::SizeDist { name: s.to_string(), species: 0 })
    .collect();
    wrt.extend(params(&["aH", "nHB", "nHC", "aWS", "nWS", "aK", "nKB"], 0));
    for v in [Out::dbh, Out::height, Out::basal_area] {
        check(
            &format!("vba_evergreen_mix, {} at the end", v.name()),
            &inputs,
            &Objective::Output { species: 0, variable: v, month: n - 1 },
            &wrt,
            &[],
        );
    }
}

/// δ13C (calculate_d13c 1): the isotope discrimination parameters and the drivers of
/// intercellular CO2 (co2, d13catm climate values).
#[test]
fn evergreen_pjs_d13c_isotopes() {
    let Some((_, inputs)) = case("evergreen_pjs_d13c") else { return };
    let mut wrt =
        params(&["RGcGw", "D13CTissueDif", "aFracDiffu", "bFracRubi", "alphaCx", "CoeffCond", "MaxCond", "BLcond"], 0);
    wrt.push(Wrt::climate("co2", 60));
    wrt.push(Wrt::climate("d13catm", 60));
    wrt.push(Wrt::climate("vpd_day", 60));
    for v in [Out::D13CTissue, Out::InterCi, Out::D13CNewPS] {
        check(
            &format!("evergreen_pjs_d13c, {} in month 61", v.name()),
            &inputs,
            &Objective::Output { species: 0, variable: v, month: 60 },
            &wrt,
            &[],
        );
    }
}

/// The gradients through the corrected forms, on the cases built to trigger each correction
/// (`threepg-core/tests/corrections.rs`), with that correction on; the objective is the stem
/// biomass (D8: the cumulative volume, D10: the crown width) in the last month, or after 10
/// years for the two-cohort stands: two nearly equal cohorts competing through their basal-area
/// shares drift apart exponentially (one is self-thinned away after about 15 years), and the
/// gradient then becomes ill-conditioned (entries near 1e99) in any mode and for any options.
#[test]
fn corrections_on_their_triggering_cases() {
    use threepg_core::{Corrections as C, SubModel, Thinning, YearMonth};
    let at = |variable, species, month| Objective::Output { species, variable, month };
    let example = threepg_core::example::inputs;
    let last = example().n_months() - 1;
    let growth = params(&["alphaCx", "pFS20", "aWS", "nWS", "kF", "MaxIntcptn", "gammaN1", "k", "SLA1"], 0);
    let opt = |c: C| RunOptions { corrections: c, ..RunOptions::default() };
    // D1, D3: two cohorts, 3-PGpjs light, LAImaxIntcptn 0
    let mut two = two_cohorts(threepg_core::Settings::default());
    for sp in &mut two.species {
        sp.parameters.LAImaxIntcptn = 0.0;
    }
    let mut wrt = growth.clone();
    wrt.extend(params(&["alphaCx", "MaxIntcptn"], 1));
    check_with("D1 D3, two cohorts", &opt(C::D1.union(C::D3)), &two, &at(Out::biom_stem, 1, 120), &wrt, &[]);
    // D4, D16: a cohort planted in 2005 with stress mortality at every age
    let mut planted = two_cohorts(threepg_core::Settings::default());
    planted.species[1].planted = YearMonth::new(2005, 1);
    planted.species[1].parameters.tgammaN = 0.0;
    let mut wrt = growth.clone();
    wrt.extend(params(&["gammaN1", "alphaCx"], 1));
    wrt.push(Wrt::initial("biom_stem", 1));
    let ten = 60 + 120;
    check_with("D4 D16, planted cohort", &opt(C::D4.union(C::D16)), &planted, &at(Out::biom_stem, 0, ten), &wrt, &[]);
    // D7: kF = 3, the floor active every winter
    let mut frost = example();
    frost.species[0].parameters.kF = 3.0;
    check_with("D7, kF = 3", &opt(C::D7), &frost, &at(Out::biom_stem, 0, last), &growth, &[]);
    // D8: volume after mortality, signed change (the example's two thinnings, gammaN > 0)
    let mut wrt = growth.clone();
    wrt.extend(params(&["aV", "nVB", "nVH"], 0));
    check_with("D8, volume_cum", &opt(C::D8), &example(), &at(Out::volume_cum, 0, last), &wrt, &[]);
    // D10: aH = 0, relative height 1 (crown width has nKrh ≠ 0)
    let mut flat = example();
    flat.species[0].parameters.aH = 0.0;
    let mut wrt = growth.clone();
    wrt.extend(params(&["aK", "nKB"], 0));
    check_with("D10, aH = 0", &opt(C::D10), &flat, &at(Out::crown_width, 0, last), &wrt, &[]);
    // D11: southern deciduous, leafless May to December
    let mut south = example();
    south.species[0].parameters.leaffall = 5.0;
    south.species[0].parameters.leafgrow = 12.0;
    check_with("D11, leaf-out in January", &opt(C::D11), &south, &at(Out::biom_stem, 0, last), &growth, &[]);
    // D12, D13: 3-PGmix light and bias correction (noon zenith, exact constants and Γ)
    let mut mix = example();
    mix.settings.light_model = SubModel::Mix;
    mix.settings.correct_bias = true;
    let mut wrt = growth.clone();
    wrt.push(Wrt::site("latitude"));
    check_with(
        "D12 D13, 3-PGmix light, bias",
        &opt(C::D12.union(C::D13)),
        &mix,
        &at(Out::biom_stem, 0, last),
        &wrt,
        &[],
    );
    // D15: two thinnings at one age, both in their month
    let mut thin = example();
    let first = thin.species[0].thinning[0];
    thin.species[0].thinning.insert(1, Thinning { stems_n: 700.0, ..first });
    let mut wrt = growth;
    wrt.push(Wrt::initial("biom_foliage", 0));
    check_with("D15, two thinnings at age 40", &opt(C::D15), &thin, &at(Out::biom_stem, 0, last), &wrt, &[]);
}

/// Every output of every month of every reference case: the primal of a dual run (with
/// tangents flowing) and of a taped run are bitwise the f64 run's.
#[test]
fn primal_of_dual_and_tape_runs_is_bitwise_f64_on_every_case() {
    let Some(shared) = shared::dir() else { return };
    struct Collect(Vec<u64>);
    impl<R: Real> Observer<R> for Collect {
        fn month(&mut self, view: &MonthView<'_, R>) {
            for s in 0..view.n_species() {
                self.0.push(threepg_core::Mask::any(view.masked(s)) as u64);
                self.0.extend(Out::ALL.iter().map(|&v| view.value(s, v).first().to_bits()));
            }
        }
    }
    let cases = shared::cases(&shared);
    assert!(cases.len() >= 22);
    for dir in &cases {
        let inputs = shared::resolved_inputs(dir);
        let opt = RunOptions::default();
        let mut a = Collect(vec![]);
        run(&inputs, &opt, &mut a);
        let mut d: Inputs<Dual<FORWARD_CHUNK>> = inputs.lift();
        d.species[0].parameters.alphaCx.d[0] = 1.0;
        d.species[0].stems_n.d[1] = 1.0;
        d.site.asw_i.d[2] = 1.0;
        let mut b = Collect(vec![]);
        run(&d, &opt, &mut b);
        Tape::start();
        let mut t: Inputs<TapeVar> = inputs.lift();
        t.species[0].parameters.alphaCx = TapeVar::input(t.species[0].parameters.alphaCx.v);
        t.species[0].stems_n = TapeVar::input(t.species[0].stems_n.v);
        let srad = &mut std::sync::Arc::make_mut(&mut t.climate).srad;
        srad[1] = TapeVar::input(srad[1].v);
        let mut c = Collect(vec![]);
        run(&t, &opt, &mut c);
        Tape::start();
        let name = dir.file_name().unwrap().to_string_lossy();
        assert!(a.0 == b.0, "{name}: dual primal differs from f64");
        assert!(a.0 == c.0, "{name}: tape primal differs from f64");
        println!("{name}: {} values bitwise equal", a.0.len());
    }
}

/// A Jacobian-vector product equals the gradient dotted with the direction.
#[test]
fn jvp_is_gradient_dot_direction() {
    let Some((_, inputs)) = case("vba_evergreen_pjs") else { return };
    let obj = Objective::Output { species: 0, variable: Out::volume, month: 100 };
    let wrt = vec![Wrt::parameter("alphaCx", 0), Wrt::parameter("Y", 0), Wrt::site("asw_i"), Wrt::climate("srad", 50)];
    let dir = [0.3, -1.0, 2.0, 0.5];
    let (v, dv) = jvp(&inputs, &RunOptions::default(), &wrt, &dir, &obj).unwrap();
    let (v2, g) = gradient(&inputs, &wrt, &obj, Mode::Reverse).unwrap();
    assert_eq!(v, v2);
    let dot: f64 = g.iter().zip(dir).map(|(a, b)| a * b).sum();
    assert!((dv - dot).abs() <= 1e-10 * dot.abs(), "{dv} vs {dot}");
}

#[test]
fn wrt_names_are_checked_and_parsed() {
    let inputs = threepg_core::example::inputs();
    let obj = Objective::Output { species: 0, variable: Out::biom_stem, month: 3 };
    assert!(gradient(&inputs, &[Wrt::parameter("alphaCX", 0)], &obj, Mode::Reverse)
        .unwrap_err()
        .contains("unknown parameter"));
    assert!(gradient(&inputs, &[Wrt::sigma(Out::dbh)], &obj, Mode::Forward)
        .unwrap_err()
        .contains("no standard deviation"));
    assert!(gradient(&inputs, &[Wrt::climate("srad", 100000)], &obj, Mode::Forward).is_err());
    let name = inputs.species[0].name.clone();
    assert_eq!(Wrt::parse(&format!("parameter:alphaCx:{name}"), &inputs).unwrap(), Wrt::parameter("alphaCx", 0));
    assert_eq!(Wrt::parse("climate:srad:5", &inputs).unwrap(), Wrt::climate("srad", 5));
    assert_eq!(Wrt::parse("sigma:dbh", &inputs).unwrap(), Wrt::sigma(Out::dbh));
    assert_eq!(Wrt::parse("pFS20", &inputs).unwrap(), Wrt::parameter("pFS20", 0));
    assert_eq!(Wrt::parse(&format!("pFS20:{name}"), &inputs).unwrap(), Wrt::parameter("pFS20", 0));
    assert!(Wrt::parse("pFS20:Fagus", &inputs).unwrap_err().contains("unknown species"));
    // duplicates: both entries get the full derivative
    let w = [Wrt::parameter("alphaCx", 0), Wrt::parameter("alphaCx", 0)];
    for mode in [Mode::Forward, Mode::Reverse] {
        let (_, g) = gradient(&inputs, &w, &obj, mode).unwrap();
        assert_eq!(g[0], g[1]);
        assert!(g[0] != 0.0);
    }
}

/// A NaN objective (here a Weibull output, undefined without the bias correction, as
/// `threepg gradient --example --wrt alphaCx --objective variable:Dweibullscale@last` asks)
/// has a NaN gradient in both modes and in a JVP, never 0.
#[test]
fn nan_objective_has_nan_gradient() {
    let inputs = threepg_core::example::inputs();
    let last = inputs.n_months() - 1;
    let obj = Objective::Output { species: 0, variable: Out::Dweibullscale, month: last };
    let wrt = [Wrt::parameter("alphaCx", 0), Wrt::initial("stems_n", 0)];
    for mode in [Mode::Forward, Mode::Reverse] {
        let (v, g) = gradient(&inputs, &wrt, &obj, mode).unwrap();
        assert!(v.is_nan(), "{mode:?}: {v}");
        assert!(g.iter().all(|d| d.is_nan()), "{mode:?}: {g:?}");
    }
    let (v, d) = jvp(&inputs, &RunOptions::default(), &wrt, &[1.0, 1.0], &obj).unwrap();
    assert!(v.is_nan() && d.is_nan(), "{v} {d}");
    // a finite objective of the same run keeps its finite gradient
    let obj = Objective::Output { species: 0, variable: Out::biom_stem, month: last };
    let (_, g) = gradient(&inputs, &wrt, &obj, Mode::Reverse).unwrap();
    assert!(g.iter().all(|d| d.is_finite() && *d != 0.0), "{g:?}");
}
