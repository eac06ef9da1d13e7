//! Property tests on every reference case and on randomly perturbed parameter sets: stocks are
//! never negative, stems never increase except when a cohort is planted, masked cohorts stay
//! masked until planted, the soil-water balance closes, runs are deterministic, and what an
//! observer declares it reads changes none of the values it reads.

use threepg_testkit::shared;

use threepg_core::*;
use threepg_testkit::shared::*;

/// A small deterministic generator (xorshift64*), so that failures can be replayed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Parameters that are safe to scale by ±20 % without leaving their valid domain.
const PERTURBED: &[&str] =
    &["alphaCx", "pFS20", "aWS", "nWS", "k", "gammaF1", "MaxCond", "SLA1", "wSx1000", "Y", "pRn", "fN0"];

fn check(name: &str, inputs: &Inputs<f64>) {
    let mut out = FullOutput::new();
    run(inputs, &RunOptions::default(), &mut out);
    let n_sp = inputs.species.len();
    for s in 0..n_sp {
        let planted = inputs.species[s].planted.index() - inputs.site.from.index();
        for m in 0..out.n_months() {
            let Some(stems) = out.get(m, s, Var::stems_n) else {
                // masked: not planted yet, or no trees left
                assert!(
                    (m as i64) < planted || m == 0 || out.get(m - 1, s, Var::stems_n).into_iter().all(|n| n >= 0.0),
                    "{name}: species {s} masked in month {m}"
                );
                continue;
            };
            assert!((m as i64) >= planted, "{name}: species {s} unmasked in month {m} before planting");
            for v in [Var::biom_stem, Var::biom_root, Var::biom_foliage, Var::biom_foliage_debt, Var::stems_n, Var::asw]
            {
                let x = out.get(m, s, v).unwrap();
                assert!(x >= 0.0, "{name}: {} = {x} < 0 for species {s} in month {m}", v.name());
            }
            if m > 0 && (m as i64) != planted {
                if let Some(before) = out.get(m - 1, s, Var::stems_n) {
                    assert!(stems <= before, "{name}: stems increased in month {m} ({before} -> {stems})");
                }
            }
        }
    }
    // water balance: ASW(m) = ASW(m−1) + prcp − ET − runoff + supplemental irrigation
    for m in 1..out.n_months() {
        let g = |mm, v| out.get(mm, 0, v).unwrap_or(f64::NAN);
        if g(m, Var::asw).is_nan() {
            continue;
        }
        let refill =
            if g(m, Var::irrig_supl) != g(m - 1, Var::irrig_supl) || m == 1 { g(m, Var::irrig_supl) } else { 0.0 };
        let lhs = g(m - 1, Var::asw) + g(m, Var::prcp) - g(m, Var::evapo_transp) - g(m, Var::prcp_runoff);
        let rhs = g(m, Var::asw);
        if (lhs - rhs).abs() > 1e-9 * (1.0 + rhs.abs()) {
            assert!(
                (lhs + refill - rhs).abs() < 1e-9 * (1.0 + rhs.abs()),
                "{name}: water balance off in month {m}: {lhs} vs {rhs}"
            );
        }
    }
}

#[test]
fn invariants_hold_on_reference_cases_and_perturbations() {
    let Some(shared) = shared::dir() else { return };
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for case in cases(&shared) {
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let inputs = resolved_inputs(&case);
        check(&name, &inputs);
        for k in 0..3 {
            let mut p = inputs.clone();
            for sp in &mut p.species {
                for par in PERTURBED {
                    let v = sp.parameters.get_mut(par).unwrap();
                    *v *= 0.8 + 0.4 * rng.next();
                }
            }
            check(&format!("{name} perturbation {k}"), &p);
        }
    }
}

#[test]
fn runs_are_deterministic_and_independent_of_earlier_runs() {
    let inputs = threepg_core::example::inputs();
    let mut a = FullOutput::new();
    let mut b = FullOutput::new();
    run(&inputs, &RunOptions::default(), &mut a);
    run(&inputs, &RunOptions { first_call: true, ..RunOptions::default() }, &mut FullOutput::new());
    run(&inputs, &RunOptions::default(), &mut b);
    for m in 0..a.n_months() {
        for &v in Var::ALL {
            let (x, y) = (a.get(m, 0, v), b.get(m, 0, v));
            assert!(x == y || (x.unwrap().is_nan() && y.unwrap().is_nan()), "{} month {m}", v.name());
        }
    }
}

#[test]
fn built_in_example_grows_a_plausible_spruce_stand() {
    let inputs = threepg_core::example::inputs();
    let mut out = FullOutput::new();
    run(&inputs, &RunOptions::default(), &mut out);
    let last = out.n_months() - 1;
    let ws0 = out.get(0, 0, Var::biom_stem).unwrap();
    let ws = out.get(last, 0, Var::biom_stem).unwrap();
    let n = out.get(last, 0, Var::stems_n).unwrap();
    let h = out.get(last, 0, Var::height).unwrap();
    assert!(ws > ws0, "stem biomass should grow: {ws0} -> {ws}");
    assert!(n <= 650.0 + 1e-9, "thinned to 650 trees/ha at age 50: {n}");
    assert!((10.0..45.0).contains(&h), "height {h}");
}

/// Compares, every month, the outputs read all at once with those read one by one.
struct BothWays(usize);
impl Observer<f64> for BothWays {
    fn month(&mut self, view: &MonthView<'_, f64>) {
        for s in 0..view.n_species() {
            let all = view.values(s);
            for &v in Var::ALL {
                let one = view.value(s, v);
                assert_eq!(all[v as usize].to_bits(), one.to_bits(), "{} of species {s} at {}", v.name(), view.date);
                self.0 += 1;
            }
        }
    }
}

#[test]
fn all_outputs_at_once_are_the_outputs_one_by_one() {
    // the built-in example, and every reference case (mixtures, bias correction, d13C, thinnings)
    let mut inputs = vec![example::inputs()];
    if let Some(shared) = shared::dir() {
        inputs.extend(cases(&shared).iter().map(|c| resolved_inputs(c)));
    }
    for i in &inputs {
        let mut both = BothWays(0);
        run(i, &RunOptions::default(), &mut both);
        assert_eq!(both.0, i.n_months() * i.species.len() * Var::ALL.len());
    }
}

/// The output-only quantities a run may skip when its observer does not read them
/// ([`Observer::reads`]).
const OUTPUT_ONLY: [Var; 9] = [
    Var::volume,
    Var::volume_mai,
    Var::volume_change,
    Var::volume_cum,
    Var::epsilon_gpp,
    Var::epsilon_npp,
    Var::epsilon_biom_stem,
    Var::wue,
    Var::wue_transp,
];

/// Keeps every variable but declares that it reads only `reads`.
struct Declares {
    reads: Vec<Var>,
    out: FullOutput,
}
impl Observer<f64> for Declares {
    fn reads(&self, var: Var) -> bool {
        self.reads.contains(&var)
    }
    fn month(&mut self, view: &MonthView<'_, f64>) {
        self.out.month(view);
    }
}

/// On every stand, with and without the corrections (D8 restates the volume after mortality):
/// an observer declaring it reads a few variables gets, for those and for every variable that
/// is not output-only, the bits of a run that computes everything.
#[test]
fn an_observer_reading_a_few_variables_gets_the_bits_of_the_full_run() {
    let declared: [&[Var]; 7] = [
        &[],
        &[Var::biom_stem],
        &[Var::volume],
        &[Var::volume_cum, Var::wue],
        &[Var::epsilon_npp],
        &[Var::epsilon_gpp, Var::epsilon_biom_stem, Var::volume_change],
        &[Var::wue_transp, Var::volume_mai],
    ];
    let mut checked = 0usize;
    for (name, inputs) in examples_and_cases() {
        for corrections in [Corrections::NONE, Corrections::ALL] {
            let options = RunOptions { corrections, ..RunOptions::default() };
            let mut full = FullOutput::new();
            run(&inputs, &options, &mut full);
            for reads in declared {
                let mut some = Declares { reads: reads.to_vec(), out: FullOutput::new() };
                run(&inputs, &options, &mut some);
                assert_eq!(some.out.n_months(), full.n_months());
                for m in 0..full.n_months() {
                    for s in 0..inputs.species.len() {
                        for &v in Var::ALL {
                            if OUTPUT_ONLY.contains(&v) && !reads.contains(&v) {
                                continue;
                            }
                            let (a, b) = (some.out.get(m, s, v), full.get(m, s, v));
                            assert_eq!(
                                a.map(f64::to_bits),
                                b.map(f64::to_bits),
                                "{name}, corrections {corrections:?}, reading {reads:?}: {} of species {s} in row {m}: {a:?} vs {b:?}",
                                v.name()
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 1_000_000, "{checked} values compared");
}
