//! Single precision (`Precision::Single`, float32 lanes): its error against the `f64` model on
//! every reference case, measured and bounded (docs/single-precision.md prints it), and its determinism
//! over lane widths, positions, batch sizes and thread counts.

use threepg_batch::*;
use threepg_core::{FullOutput, Inputs, RunOptions, Var};
use threepg_testkit::rng::unit;
use threepg_testkit::{fixtures, precision, shared};

fn single(lanes: LaneWidth, threads: usize, task_runs: usize) -> BatchOptions<'static> {
    BatchOptions { precision: Precision::Single, lanes, threads, task_runs, ..BatchOptions::default() }
}

/// Every stand in float32 against its `f64` run: the largest relative error of the main outputs
/// over every month, printed per stand and bounded by 1e-4; no value NA in one precision and not
/// the other; and float32 really is float32 (Solling's error is above 1e-9).
#[test]
fn single_precision_error_against_double_on_every_reference_case() {
    let mut worst_all = 0.0f64;
    let mut solling = None;
    for (name, base) in shared::examples_and_cases() {
        let mut want = FullOutput::new();
        threepg_core::run(&base, &RunOptions::default(), &mut want);
        let got = run_full(1, &|_| base.clone(), &single(LaneWidth::Auto, 1, 64)).unwrap().remove(0);
        assert_eq!(got.n_months(), want.n_months(), "{name}");
        let e = precision::error(|m, s, v| got.get(m, s, v), &want);
        eprintln!("float32 lanes {name}: {} (NA differs in {} values)", e.line(), e.masks_differ);
        assert_eq!(e.masks_differ, 0, "{name}: NA in one precision and not the other");
        if name == "solling_vignette_s1" {
            solling = Some(e.largest());
        }
        worst_all = worst_all.max(e.largest());
    }
    eprintln!("float32 lanes: largest relative error {worst_all:.2e}");
    assert!(worst_all.is_finite() && worst_all < 1e-4, "{worst_all}");
    if let Some(e) = solling {
        assert!(e > 1e-9, "Solling in float32 is within {e:e} of double: not computed in float32?");
    }
}

/// `base` with a few parameters multiplied by factors in [0.95, 1.05]; every third run at another
/// latitude.
fn perturbed(base: &Inputs<f64>, run: usize) -> Inputs<f64> {
    let mut x = base.clone();
    for (s, sp) in x.species.iter_mut().enumerate() {
        for (k, name) in ["alphaCx", "pFS20", "gammaF1", "MaxCond"].iter().enumerate() {
            *sp.parameters.get_mut(name).unwrap() *= 0.95 + 0.1 * unit((run * 131 + s * 17 + k) as u64);
        }
    }
    if run % 3 == 1 {
        x.site.latitude += 2.0 * unit(run as u64 * 13 + 1) - 1.0;
    }
    x
}

/// A run's float32 values do not depend on its lane, the lane width (1 or 16 runs per pass),
/// the batch size or the thread count: bit for bit the same everywhere.
#[test]
fn single_precision_is_the_same_bits_at_every_width_position_and_thread_count() {
    let mut bases = vec![fixtures::example(), fixtures::with_late_cohort(3)];
    if let Some(shared) = shared::dir() {
        let case = shared.join("reference/solling_vignette_s1");
        bases.push(shared::resolved_inputs(&case));
    }
    for base in bases {
        let n = 21;
        let runs = |i: usize| perturbed(&base, i);
        let want = run_full(n, &runs, &single(LaneWidth::Scalar, 1, 1)).unwrap();
        for (lanes, threads, task) in [(LaneWidth::X8, 1, 8), (LaneWidth::X16, 2, 16), (LaneWidth::Auto, 2, 64)] {
            let got = run_full(n, &runs, &single(lanes, threads, task)).unwrap();
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                for m in 0..w.n_months() {
                    for &v in Var::ALL {
                        let (a, b) = (g.get(m, 0, v), w.get(m, 0, v));
                        let same = a.map(|x| x.to_bits()) == b.map(|x| x.to_bits())
                            || a.is_some_and(f64::is_nan) && b.is_some_and(f64::is_nan);
                        assert!(same, "run {i}, {lanes:?}: {} in row {m}: {a:?} vs {b:?}", v.name());
                    }
                }
            }
        }
        // a run shifted to another position of a reduced batch keeps its bits
        let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
        let shifted = |i: usize| runs(i + 5);
        let a = run_reduced(n - 5, &shifted, &cells, &single(LaneWidth::Auto, 1, 64)).unwrap();
        let b = run_reduced(n, &runs, &cells, &single(LaneWidth::Auto, 2, 16)).unwrap();
        for i in 0..n - 5 {
            assert_eq!(a.get(i, 0).map(f64::to_bits), b.get(i + 5, 0).map(f64::to_bits), "run {}", i + 5);
        }
    }
}
