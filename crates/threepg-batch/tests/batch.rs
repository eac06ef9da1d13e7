//! The batch against the scalar path: the built-in example (no reference data needed) and every
//! reference case inside batches of perturbed runs, determinism over lane widths, positions,
//! batch sizes, thread counts and instruction-set variants, the parameter table, and the memory
//! of a million reduced runs.

use threepg_testkit::rng::unit;
use threepg_testkit::{fixtures, shared};

use std::sync::atomic::{AtomicUsize, Ordering};
use threepg_batch::*;
use threepg_core::{FullOutput, Inputs, RunOptions, Var};

/// `base` with a few parameters of every species multiplied by random factors in [0.97, 1.03].
fn perturbed(base: &Inputs<f64>, run: usize) -> Inputs<f64> {
    let mut x = base.clone();
    for (s, sp) in x.species.iter_mut().enumerate() {
        for (k, name) in ["alphaCx", "pFS20", "gammaF1", "wSx1000", "Topt", "MaxCond"].iter().enumerate() {
            let f = 0.97 + 0.06 * unit((run * 131 + s * 17 + k) as u64);
            *sp.parameters.get_mut(name).unwrap() *= f;
        }
        sp.fertility = (sp.fertility * (0.9 + 0.2 * unit(run as u64 * 7 + 3))).min(1.0);
    }
    x.site.asw_max *= 0.95 + 0.1 * unit(run as u64 * 11 + 5);
    // every third run at a site of its own: another latitude and climate (the lanes of a pass
    // then mix shared and own climate series)
    if run % 3 == 1 {
        let u = unit(run as u64 * 13 + 1);
        x.site.latitude += 2.0 * u - 1.0;
        let c = std::sync::Arc::make_mut(&mut x.climate);
        for t in c.tmp_min.iter_mut().chain(c.tmp_max.iter_mut()).chain(c.tmp_ave.iter_mut()) {
            *t += 1.5 * u - 0.5;
        }
        for p in &mut c.prcp {
            *p *= 0.85 + 0.3 * u;
        }
    }
    x
}

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
        _ => false,
    }
}

fn bitwise_equal(a: &FullOutput, b: &FullOutput) -> bool {
    a.n_months() == b.n_months()
        && a.n_species == b.n_species
        && (0..a.n_months())
            .all(|m| (0..a.n_species).all(|s| Var::ALL.iter().all(|&v| same(a.get(m, s, v), b.get(m, s, v)))))
}

/// Within 1e-12 relative (+1e-12 absolute), NaN where NaN, masked where masked.
fn close(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => same(a, b) || (x - y).abs() <= 1e-12 * x.abs().max(y.abs()) + 1e-12,
        _ => false,
    }
}

/// Relative difference (0 where equal, ∞ where masking or NaN-ness differ).
fn rel_diff(a: Option<f64>, b: Option<f64>) -> f64 {
    match (a, b) {
        _ if same(a, b) => 0.0,
        (Some(x), Some(y)) if !x.is_nan() && !y.is_nan() => (x - y).abs() / x.abs().max(y.abs()),
        _ => f64::INFINITY,
    }
}

/// Every output of `got` equals `want` bitwise ([`Kernel::Libm`], and [`Kernel::Vector`] where
/// its kernels agree with the C library) or within 1e-12 ([`Kernel::Vector`] elsewhere); returns
/// the largest relative difference.
fn assert_matches_scalar(name: &str, kernel: Kernel, got: &FullOutput, want: &FullOutput) -> (f64, String) {
    assert_eq!(got.n_months(), want.n_months(), "{name}");
    let mut bad = 0;
    let mut worst = (0.0f64, String::new());
    for m in 0..want.n_months() {
        for s in 0..want.n_species {
            for &v in Var::ALL {
                let (g, w) = (got.get(m, s, v), want.get(m, s, v));
                let d = rel_diff(g, w);
                if d > worst.0 {
                    worst = (d, format!("{} of species {s} in row {m}: {g:?} vs {w:?}", v.name()));
                }
                let ok = match kernel {
                    Kernel::Vector if !kernels::agrees_with_libm() => close(g, w),
                    _ => same(g, w),
                };
                if !ok {
                    if bad < 5 {
                        eprintln!("{name}: {} of species {s} in row {m}: batch {g:?}, scalar {w:?}", v.name());
                    }
                    bad += 1;
                }
            }
        }
    }
    assert_eq!(bad, 0, "{name}: {bad} values differ from the scalar run");
    worst
}

/// Libm (per lane at 8 and 16 lanes, on the vector kernels at the automatic width where they
/// agree with the C library): bitwise the scalar run; Vector: bitwise too where its kernels agree
/// with the C library (else within 1e-12) on every output. With r3PG's first call, and with every
/// correction of r3PG's behaviours (`Corrections::ALL`).
#[test]
fn every_reference_case_in_a_perturbed_batch_matches_the_scalar_run() {
    let mut worst = Vec::new();
    for (name, base) in shared::examples_and_cases() {
        let all = RunOptions { corrections: threepg_core::Corrections::ALL, ..RunOptions::default() };
        for ro in [RunOptions::default(), RunOptions { first_call: true, ..RunOptions::default() }, all] {
            let (first_call, corrections) = (ro.first_call, ro.corrections);
            let mut want = FullOutput::new();
            threepg_core::run(&base, &ro, &mut want);
            // 11 runs: the reference run unperturbed at positions 0, 5 and 10 (lanes 0, 5 and 10
            // of a 16-wide chunk; lanes 0 and 5 of an 8-wide one and lane 2 of its tail chunk)
            let at = [0usize, 5, 10];
            let runs = |i: usize| if at.contains(&i) { base.clone() } else { perturbed(&base, i) };
            for kernel in [Kernel::Libm, Kernel::Vector] {
                let mut first: Option<FullOutput> = None;
                for lanes in [LaneWidth::Scalar, LaneWidth::X8, LaneWidth::X16, LaneWidth::Auto] {
                    let opts = BatchOptions { lanes, kernel, threads: 1, run_options: ro, ..Default::default() };
                    let out = run_full(11, &runs, &opts).unwrap();
                    for &i in &at {
                        let d = assert_matches_scalar(
                            &format!("{name} (first_call {first_call}, corrections {corrections}, {kernel:?}, {lanes:?}, run {i})"),
                            kernel,
                            &out[i],
                            &want,
                        );
                        if kernel == Kernel::Vector && ro == RunOptions::default() {
                            worst.push((d.0, name.clone(), d.1));
                        }
                        // the same bits at every position and width
                        assert!(
                            bitwise_equal(&out[i], first.get_or_insert_with(|| out[i].clone())),
                            "{name} {kernel:?} {lanes:?} run {i}"
                        );
                    }
                }
            }
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    worst.dedup_by(|a, b| a.1 == b.1);
    eprintln!("largest relative difference Vector vs scalar glibc, per case:");
    for (d, n, at) in &worst {
        eprintln!("  {d:.3e}  {n}  ({at})");
    }
}

fn every_cell(inputs: &Inputs<f64>) -> Vec<Cell> {
    let mut cells = Vec::new();
    for s in 0..inputs.species.len() {
        for var in [Var::biom_stem, Var::stems_n, Var::lai, Var::asw, Var::dbh, Var::volume, Var::mort_thinn, Var::gpp]
        {
            for month in [Month::Last, Month::Index(1), Month::Index(inputs.n_months() / 2)] {
                cells.push(Cell { species: s, var, month });
            }
        }
    }
    cells
}

#[test]
fn results_do_not_depend_on_lanes_threads_or_batch_size() {
    let chosen =
        ["example", "example_late_cohort", "solling_vignette_s1", "mixture_bias_d13c", "mixture_cohort_enters_jun"];
    for (case, base) in shared::examples_and_cases().into_iter().filter(|(n, _)| chosen.contains(&n.as_str())) {
        let runs = |i: usize| perturbed(&base, i);
        let cells = every_cell(&base);
        let n = 37;
        for kernel in [Kernel::Libm, Kernel::Vector] {
            let reference = run_reduced(
                n,
                &runs,
                &cells,
                &BatchOptions { lanes: LaneWidth::Scalar, kernel, threads: 1, ..Default::default() },
            )
            .unwrap();
            for lanes in [LaneWidth::Scalar, LaneWidth::X8, LaneWidth::X16] {
                for threads in [1, 2] {
                    for task_runs in [1, 8, 64] {
                        let opts = BatchOptions { lanes, kernel, threads, task_runs, ..Default::default() };
                        let out = run_reduced(n, &runs, &cells, &opts).unwrap();
                        for r in 0..n {
                            for k in 0..cells.len() {
                                assert!(same(out.get(r, k), reference.get(r, k)), "{case} {opts:?} run {r} cell {k}");
                            }
                        }
                    }
                }
            }
            // a sub-batch (runs 20..37 as a batch of their own) gives the same values
            let shifted = |i: usize| runs(i + 20);
            let out = run_reduced(n - 20, &shifted, &cells, &BatchOptions { kernel, ..Default::default() }).unwrap();
            for r in 0..n - 20 {
                for k in 0..cells.len() {
                    assert!(
                        same(out.get(r, k), reference.get(r + 20, k)),
                        "{case} {kernel:?} sub-batch run {r} cell {k}"
                    );
                }
            }
            // and each equals the scalar core run (bitwise; Vector to 1e-12 with another C library)
            for r in [0, 13, 36] {
                let mut full = FullOutput::new();
                threepg_core::run(&runs(r), &RunOptions::default(), &mut full);
                for (k, c) in reference.cells.iter().enumerate() {
                    let Month::Index(m) = c.month else { panic!() };
                    let (g, w) = (reference.get(r, k), full.get(m, c.species, c.var));
                    let exact = kernel == Kernel::Libm || kernels::agrees_with_libm();
                    let ok = if exact { same(g, w) } else { close(g, w) };
                    assert!(ok, "{case} {kernel:?} run {r} cell {k}: {g:?} vs {w:?}");
                }
            }
        }
    }
}

/// The vector kernels and the model's hot blocks compiled for AVX2 or AVX-512 (picked at run
/// time) compute the same bits, and those of the portable build (the C library's kernels), on
/// every reference case. The variant is an
/// option of each batch: requests with different variants run side by side on the same threads.
#[test]
fn results_do_not_depend_on_the_instruction_set() {
    // the portable variant's kernels are the C library's: the same bits where the vector
    // kernels agree with it
    let variants: Vec<kernels::Isa> = [kernels::Isa::Portable, kernels::Isa::Avx2, kernels::Isa::Avx512]
        .into_iter()
        .filter(|&v| v <= kernels::detected() && (v != kernels::Isa::Portable || kernels::agrees_with_libm()))
        .collect();
    eprintln!("instruction-set variants compared on this CPU: {variants:?}");
    let base = fixtures::example();
    let opts = BatchOptions { isa: Some(kernels::Isa::Avx512), kernel: Kernel::Vector, ..Default::default() };
    let r = run_reduced(2, &|_| base.clone(), &every_cell(&base), &opts);
    assert_eq!(r.is_ok(), kernels::detected() == kernels::Isa::Avx512, "{r:?}");
    assert_eq!(kernels::isa(), kernels::detected(), "a batch's variant does not outlive it");
    for (case, base) in shared::examples_and_cases() {
        let runs = |i: usize| perturbed(&base, i);
        let cells = every_cell(&base);
        for lanes in [LaneWidth::X8, LaneWidth::X16] {
            let out: Vec<Reduced> = variants
                .iter()
                .map(|&v| {
                    run_reduced(
                        19,
                        &runs,
                        &cells,
                        &BatchOptions { lanes, kernel: Kernel::Vector, isa: Some(v), ..Default::default() },
                    )
                    .unwrap()
                })
                .collect();
            for (v, o) in variants.iter().zip(&out).skip(1) {
                for r in 0..19 {
                    for k in 0..cells.len() {
                        assert!(same(o.get(r, k), out[0].get(r, k)), "{case:?} {lanes:?} {v:?} run {r} cell {k}");
                    }
                }
            }
        }
    }
}

#[test]
fn progress_reaches_the_total() {
    let base = threepg_core::example::inputs();
    let runs = |i: usize| perturbed(&base, i);
    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let p = |done: usize, total: usize| {
        assert_eq!(total, 21);
        calls.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(done, Ordering::Relaxed);
    };
    let opts = BatchOptions { lanes: LaneWidth::X8, task_runs: 8, progress: Some(&p), ..Default::default() };
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    run_reduced(21, &runs, &cells, &opts).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 3);
    assert_eq!(last.load(Ordering::Relaxed), 21);
}

#[test]
fn incompatible_runs_and_bad_requests_are_reported() {
    let base = threepg_core::example::inputs();
    let runs = |i: usize| {
        let mut x = base.clone();
        if i == 6 {
            x.settings.correct_bias = !x.settings.correct_bias;
        }
        x
    };
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    let e = run_reduced(8, &runs, &cells, &BatchOptions::default()).unwrap_err();
    assert!(matches!(e, BatchError::Incompatible { run: 6, .. }), "{e}");
    let bad = [Cell { species: 9, var: Var::biom_stem, month: Month::Last }];
    assert!(matches!(run_reduced(2, &|_| base.clone(), &bad, &BatchOptions::default()), Err(BatchError::Request(_))));
    let late = [Cell { species: 0, var: Var::biom_stem, month: Month::Index(base.n_months()) }];
    assert!(matches!(run_reduced(2, &|_| base.clone(), &late, &BatchOptions::default()), Err(BatchError::Request(_))));
}

#[test]
fn parameter_table_overrides_per_run_and_species() {
    let Some(shared) = shared::dir() else { return };
    let base = shared::resolved_inputs(&shared.join("reference/mixture_pjs"));
    let names: Vec<String> = base.species.iter().map(|s| s.name.clone()).collect();
    let csv = format!("alphaCx,species,pFS20:{n1}\n0.05,,\n0.04,{n0},0.3\n,,\n", n0 = names[0], n1 = names[1]);
    let table = ParameterTable::from_csv(csv.as_bytes()).unwrap();
    assert_eq!(table.n_runs(), 3);
    table.check(&base).unwrap();
    let r0 = table.apply(&base, 0);
    assert!(r0.species.iter().all(|s| s.parameters.alphaCx == 0.05));
    let r1 = table.apply(&base, 1);
    assert_eq!(r1.species[0].parameters.alphaCx, 0.04);
    assert_eq!(r1.species[1].parameters.alphaCx, base.species[1].parameters.alphaCx);
    assert_eq!(r1.species[1].parameters.pFS20, 0.3);
    assert_eq!(table.apply(&base, 2), base);

    let cells = [
        Cell { species: 1, var: Var::biom_stem, month: Month::Last },
        Cell { species: 0, var: Var::lai, month: Month::Index(10) },
    ];
    let out = run_parameter_sets(&base, &table, &cells, &BatchOptions { kernel: Kernel::Libm, ..Default::default() })
        .unwrap();
    for r in 0..3 {
        let mut full = FullOutput::new();
        threepg_core::run(&table.apply(&base, r), &RunOptions::default(), &mut full);
        assert!(same(out.get(r, 0), full.get(full.n_months() - 1, 1, Var::biom_stem)));
        assert!(same(out.get(r, 1), full.get(10, 0, Var::lai)));
    }
    assert!(ParameterTable::from_csv("alphaCxx\n1\n".as_bytes()).is_err());
    let wrong_species = ParameterTable::from_csv("alphaCx:Nope\n1\n".as_bytes()).unwrap();
    assert!(run_parameter_sets(&base, &wrong_species, &cells, &BatchOptions::default()).is_err());
    assert!(ParameterTable::from_csv("alphaCx\nabc\n".as_bytes()).is_err());
}

fn vm_hwm_kib() -> Option<usize> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A million 24-month runs with one last-month cell each: the result is 9 MB, and the peak
/// memory of the process stays far below 1 GiB. (Run in release mode: ~10 s on 2 cores.)
#[test]
fn a_million_reduced_runs_stay_small() {
    let Some(shared) = shared::dir() else { return };
    let mut base = shared::resolved_inputs(&shared.join("reference/solling_vignette_s1"));
    let cl = std::sync::Arc::make_mut(&mut base.climate);
    for v in [
        &mut cl.tmp_min,
        &mut cl.tmp_max,
        &mut cl.tmp_ave,
        &mut cl.prcp,
        &mut cl.srad,
        &mut cl.frost_days,
        &mut cl.vpd_day,
        &mut cl.co2,
        &mut cl.d13catm,
    ] {
        v.truncate(24);
    }
    let n = if cfg!(debug_assertions) { 20_000 } else { 1_000_000 };
    let runs = |i: usize| {
        let mut x = base.clone();
        x.species[0].parameters.alphaCx *= 0.9 + 0.2 * unit(i as u64);
        x
    };
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    let out = run_reduced(n, &runs, &cells, &BatchOptions { task_runs: 256, ..Default::default() }).unwrap();
    assert_eq!(out.n_runs(), n);
    assert!(out.heap_bytes() <= 9 * n);
    for r in [0, n / 2, n - 1] {
        let mut full = FullOutput::new();
        threepg_core::run(&runs(r), &RunOptions::default(), &mut full);
        assert!(close(out.get(r, 0), full.get(23, 0, Var::biom_stem)));
    }
    if let Some(kib) = vm_hwm_kib() {
        eprintln!("peak RSS {} MiB for {n} runs", kib / 1024);
        assert!(kib < 1024 * 1024, "peak RSS {kib} KiB");
    }
}
