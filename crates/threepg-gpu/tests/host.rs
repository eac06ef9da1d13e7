//! The generated kernel compiled as C for the CPU, against the `f64` model: every output of
//! every species in every month of the built-in stands and of every r3PG reference case, bit for
//! bit (both call the same C library), and batches of runs that differ in parameters, site and
//! climate against the batch engine, bit for bit.

use std::sync::Arc;
use threepg_batch::{run_reduced, BatchOptions, Cell, Month};
use threepg_core::{Corrections, FullOutput, Inputs, RunOptions, Settings, SubModel, Var};
use threepg_gpu::{codegen, program, Device, Kernel, Precision};
use threepg_testkit::rng::unit;
use threepg_testkit::{fixtures, precision, shared};

/// The stands: built-in ones (no reference data needed), then every r3PG reference case. (The
/// kernels of these checks of few runs are compiled at `-O0`, three times faster than the
/// default `-O1`, with the same bits.)
fn stands() -> Vec<(String, Inputs<f64>)> {
    std::env::set_var("THREEPG_KERNEL_CFLAGS", "-O0");
    let mix = Settings {
        light_model: SubModel::Mix,
        transp_model: SubModel::Mix,
        phys_model: SubModel::Mix,
        ..Settings::default()
    };
    let mut stands = vec![
        ("example".to_string(), fixtures::example()),
        ("example_late_cohort".to_string(), fixtures::with_late_cohort(5)),
        ("two_cohorts_mix".to_string(), fixtures::two_cohorts(mix)),
        ("example_thinned".to_string(), fixtures::thinned_to(fixtures::example(), 900.0)),
    ];
    let cases = shared::named_cases();
    if cases.is_empty() {
        eprintln!("\n*** SKIPPED the reference cases: no shared data (THREEPG_SHARED) ***\n");
    }
    stands.extend(cases);
    stands
}

/// Every output of every species in every month.
fn all_cells(inputs: &Inputs<f64>) -> Vec<Cell> {
    let mut cells = Vec::new();
    for m in 0..inputs.n_months() {
        for s in 0..inputs.species.len() {
            cells.extend(Var::ALL.iter().map(|&var| Cell { species: s, var, month: Month::Index(m) }));
        }
    }
    cells
}

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
        (None, None) => true,
        _ => false,
    }
}

/// Every output of `inputs` from the generated kernel against `threepg_core::run::<f64>`.
fn check_stand(name: &str, inputs: &Inputs<f64>, options: &RunOptions) {
    let cells = all_cells(inputs);
    let kernel =
        Kernel::new(inputs, &cells, options, Device::Host, Precision::Double).unwrap_or_else(|e| panic!("{name}: {e}"));
    let out = kernel.run(1, &|_| inputs.clone()).unwrap();
    let mut full = FullOutput::default();
    threepg_core::run(inputs, options, &mut full);
    let mut differ = Vec::new();
    for (k, c) in cells.iter().enumerate() {
        let (a, b) = (out.reduced.get(0, k), full.get(c.row(), c.species, c.var));
        if !same(a, b) {
            differ.push(format!("row {} species {} {:?}: kernel {a:?}, model {b:?}", c.row(), c.species, c.var));
        }
    }
    let p = kernel.program();
    eprintln!(
        "{name}: {} months, {} month bodies of {:?} operations, prelude {}, compiled in {:.1} s: {} of {} values differ",
        p.n_months,
        p.classes.len(),
        p.classes.iter().map(|c| c.nodes.len()).collect::<Vec<_>>(),
        p.prelude.len(),
        kernel.compile_s,
        differ.len(),
        cells.len()
    );
    assert!(
        differ.is_empty(),
        "{name}: {} values differ, first: {}",
        differ.len(),
        differ[..differ.len().min(5)].join("; ")
    );
}

#[test]
fn every_output_of_every_stand_is_the_f64_models_bit_for_bit() {
    for (name, inputs) in stands() {
        check_stand(&name, &inputs, &RunOptions::default());
    }
}

#[test]
fn corrections_and_the_first_call_are_traced_too() {
    let mut stands = stands();
    stands.truncate(if stands.len() > 4 { 8 } else { 4 });
    for (name, inputs) in stands {
        check_stand(
            &format!("{name} (all corrections)"),
            &inputs,
            &RunOptions { corrections: Corrections::ALL, first_call: false },
        );
        check_stand(
            &format!("{name} (first call)"),
            &inputs,
            &RunOptions { first_call: true, ..RunOptions::default() },
        );
    }
}

/// Runs that differ in parameters, fertility, site values and (every third) climate.
fn varied(base: &Inputs<f64>, run: usize) -> Inputs<f64> {
    let mut x = base.clone();
    for (s, sp) in x.species.iter_mut().enumerate() {
        for (k, name) in ["alphaCx", "pFS20", "gammaF1", "wSx1000", "Topt", "MaxCond"].iter().enumerate() {
            *sp.parameters.get_mut(name).unwrap() *= 0.95 + 0.1 * unit((run * 131 + s * 17 + k) as u64);
        }
        sp.fertility = (sp.fertility * (0.9 + 0.2 * unit(run as u64 * 7 + 3))).min(1.0);
        for t in sp.thinning.iter_mut() {
            t.stems_n *= 0.9 + 0.2 * unit(run as u64 * 13 + 1);
        }
    }
    x.site.asw_max *= 0.9 + 0.2 * unit(run as u64 * 11 + 5);
    x.site.latitude += 4.0 * unit(run as u64 * 19 + 2) - 2.0;
    x.site.altitude += 300.0 * unit(run as u64 * 23 + 2);
    if run % 3 == 2 {
        let f = 0.9 + 0.2 * unit(run as u64 * 29 + 7);
        let c = Arc::make_mut(&mut x.climate);
        c.prcp.iter_mut().for_each(|p| *p *= f);
        c.tmp_max.iter_mut().for_each(|t| *t += f - 1.0);
    }
    x
}

#[test]
fn a_batch_of_different_runs_is_the_batch_engines_bit_for_bit() {
    let mut stands = stands();
    stands.retain(|(n, _)| !n.starts_with("example_late"));
    for (name, base) in stands.iter().take(10) {
        let n = base.n_months();
        let months = [Month::Index(0), Month::Index(1), Month::Index(n / 2), Month::Last];
        let mut cells = Vec::new();
        for (i, &var) in
            [Var::biom_stem, Var::dbh, Var::lai, Var::asw, Var::volume, Var::gpp, Var::stems_n].iter().enumerate()
        {
            for s in 0..base.species.len() {
                cells.push(Cell { species: s, var, month: months[i % months.len()] });
                cells.push(Cell { species: s, var, month: Month::Last });
            }
        }
        let runs = |i: usize| varied(base, i);
        let n_runs = 37;
        let kernel = Kernel::new(&runs(0), &cells, &RunOptions::default(), Device::Host, Precision::Double).unwrap();
        let gpu = kernel.run(n_runs, &runs).unwrap().reduced;
        let cpu = run_reduced(n_runs, &runs, &cells, &BatchOptions::default()).unwrap();
        assert_eq!(gpu.cells, cpu.cells);
        for i in 0..n_runs {
            for (k, cell) in cells.iter().enumerate() {
                let (g, c) = (gpu.get(i, k), cpu.get(i, k));
                assert!(same(g, c), "{name} run {i} cell {cell:?}: {g:?} vs {c:?}");
            }
        }
        // the runs really differ, and so do their results (cell 1: the last month's stem mass)
        let distinct: std::collections::BTreeSet<u64> =
            (0..n_runs).filter_map(|i| gpu.get(i, 1)).map(f64::to_bits).collect();
        assert!(distinct.len() >= 10, "{name}: {} distinct results", distinct.len());
    }
}

#[test]
fn code_generation_is_deterministic_and_runs_that_do_not_fit_are_refused() {
    let base = fixtures::example();
    let cells: Vec<(usize, usize, Var)> = vec![(base.n_months() - 1, 0, Var::biom_stem), (5, 0, Var::lai)];
    let a = codegen::source(&program::trace(&base, &cells, &RunOptions::default()).unwrap(), Precision::Double);
    let b = codegen::source(&program::trace(&base, &cells, &RunOptions::default()).unwrap(), Precision::Double);
    assert_eq!(a, b);
    assert!(a.contains("threepg_runs") && a.contains("tp_month_0"));
    let request = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    let kernel = Kernel::new(&base, &request, &RunOptions::default(), Device::Host, Precision::Double).unwrap();
    let other = fixtures::two_cohorts(Settings::default());
    let err = kernel.run(3, &|i| if i == 2 { other.clone() } else { base.clone() }).unwrap_err();
    assert!(err.to_string().contains("run 2 cannot be batched"), "{err}");
    let err = Kernel::new(
        &base,
        &[Cell { species: 3, ..request[0] }],
        &RunOptions::default(),
        Device::Host,
        Precision::Double,
    )
    .unwrap_err();
    assert!(err.to_string().contains("species 3"), "{err}");
}

/// The float32 kernel against the `f64` model: the largest relative error of the main outputs
/// over every month of every stand, printed (docs/gpu.md quotes it) and bounded.
#[test]
fn single_precision_error_against_double_is_measured() {
    let vars = precision::MAIN_VARS;
    let mut worst_all = 0.0f64;
    for (name, inputs) in stands() {
        let mut cells = Vec::new();
        for m in 0..inputs.n_months() {
            for s in 0..inputs.species.len() {
                cells.extend(vars.iter().map(|&var| Cell { species: s, var, month: Month::Index(m) }));
            }
        }
        let kernel = Kernel::new(&inputs, &cells, &RunOptions::default(), Device::Host, Precision::Single).unwrap();
        let out = kernel.run(1, &|_| inputs.clone()).unwrap();
        let mut full = FullOutput::default();
        threepg_core::run(&inputs, &RunOptions::default(), &mut full);
        let n_species = inputs.species.len();
        let at = |m: usize, s: usize, var: Var| {
            let v = vars.iter().position(|&x| x == var).unwrap();
            out.reduced.get(0, (m * n_species + s) * vars.len() + v)
        };
        let e = precision::error(at, &full);
        eprintln!("float32 {name}: {} (NA differs in {} values)", e.line(), e.masks_differ);
        worst_all = worst_all.max(e.largest());
    }
    eprintln!("float32: largest relative error {worst_all:.2e}");
    assert!(worst_all.is_finite() && worst_all < 1e-4, "{worst_all}");
}

/// The float32 kernel computes what the CPU's float32 lanes (`--precision single`) compute, bit
/// for bit: the same `float` arithmetic, and every elementary function on the value widened to
/// double and rounded back, as [`threepg_batch::Single`] does. Every output of every month of every
/// stand, several runs differing in parameters.
#[test]
fn the_float32_kernel_is_the_cpu_float32_lanes_bit_for_bit() {
    let cpu = BatchOptions { precision: Precision::Single, threads: 1, ..BatchOptions::default() };
    for (name, inputs) in stands() {
        let cells = all_cells(&inputs);
        let kernel = Kernel::new(&inputs, &cells, &RunOptions::default(), Device::Host, Precision::Single)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let runs = |i: usize| {
            let mut x = inputs.clone();
            for sp in &mut x.species {
                sp.parameters.alphaCx *= 0.97 + 0.06 * unit(i as u64);
            }
            x
        };
        let n = 3;
        let gpu = kernel.run(n, &runs).unwrap().reduced;
        let lanes = run_reduced(n, &runs, &cells, &cpu).unwrap();
        let mut differ = Vec::new();
        for i in 0..n {
            for (k, c) in cells.iter().enumerate() {
                if !same(gpu.get(i, k), lanes.get(i, k)) {
                    differ.push(format!(
                        "run {i} row {} {:?}: {:?} vs {:?}",
                        c.row(),
                        c.var,
                        gpu.get(i, k),
                        lanes.get(i, k)
                    ));
                }
            }
        }
        eprintln!("float32 {name}: {} of {} values differ", differ.len(), n * cells.len());
        assert!(
            differ.is_empty(),
            "{name}: {} differ, first: {}",
            differ.len(),
            differ[..differ.len().min(5)].join("; ")
        );
    }
}

/// The source's CUDA branch (what NVRTC compiles) as C++ on the CPU, CUDA's built-ins mapped:
/// every output of every month within 1e-12 of the `f64` model (relative, or absolute for
/// values below 1), on the built-in stands and reference cases of every kind of setting (its
/// `acos` and `atan` are the C library's, the model's the vector library's: the day lengths
/// differ in the last bit or two).
#[test]
fn the_cuda_branch_on_the_cpu_is_the_f64_models_to_1e12() {
    let kinds = [
        "solling_vignette_s1",
        "mixture_bias_d13c",
        "mixture_light2_transp2_phys1_height2",
        "mixture_cohort_enters_jun",
        "broadleaf_pjs_height2_bias",
        "southern_eucalyptus_pjs",
    ];
    let mut stands = stands();
    stands
        .retain(|(name, _)| name.starts_with("example") || name.starts_with("two_") || kinds.contains(&name.as_str()));
    let mut worst = 0.0f64;
    for (name, inputs) in stands {
        let cells = all_cells(&inputs);
        let kernel = Kernel::new(&inputs, &cells, &RunOptions::default(), Device::CudaOnCpu, Precision::Double)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let out = kernel.run(1, &|_| inputs.clone()).unwrap();
        let mut full = FullOutput::default();
        threepg_core::run(&inputs, &RunOptions::default(), &mut full);
        for (k, c) in cells.iter().enumerate() {
            match (out.reduced.get(0, k), full.get(c.row(), c.species, c.var)) {
                (Some(a), Some(b)) if a == b || (a.is_nan() && b.is_nan()) => {}
                (Some(a), Some(b)) => {
                    let e = (a - b).abs() / (a.abs().max(b.abs()) + 1e-300);
                    assert!(e <= 1e-12 || (a - b).abs() <= 1e-12, "{name} row {} {:?}: {a} vs {b}", c.row(), c.var);
                    worst = worst.max(e);
                }
                (None, None) => {}
                (a, b) => panic!("{name} row {} {:?}: {a:?} vs {b:?}", c.row(), c.var),
            }
        }
    }
    eprintln!("the CUDA branch on the CPU: largest relative difference {worst:.2e}");
}

/// More runs than a chunk of the inputs' parallel pass (512), climates in runs of seven (as
/// the draws of a grid cell), across chunk boundaries: the batch engine's values bit for bit.
#[test]
fn climates_shared_by_consecutive_runs_across_chunks_are_each_runs_own() {
    let base = fixtures::example();
    let runs = |i: usize| {
        let mut x = base.clone();
        x.species[0].parameters.alphaCx *= 0.95 + 0.1 * unit(i as u64);
        let variant = (i / 7) % 3;
        if variant > 0 {
            let f = 1.0 + 0.05 * (i / 21) as f64 / 60.0 * variant as f64;
            Arc::make_mut(&mut x.climate).prcp.iter_mut().for_each(|p| *p *= f);
        }
        x
    };
    let cells = [
        Cell { species: 0, var: Var::biom_stem, month: Month::Last },
        Cell { species: 0, var: Var::asw, month: Month::Index(100) },
    ];
    let n = 1200;
    let kernel = Kernel::new(&base, &cells, &RunOptions::default(), Device::Host, Precision::Double).unwrap();
    let gpu = kernel.run(n, &runs).unwrap().reduced;
    let cpu = run_reduced(n, &runs, &cells, &BatchOptions::default()).unwrap();
    for i in 0..n {
        for k in 0..cells.len() {
            assert!(same(gpu.get(i, k), cpu.get(i, k)), "run {i} cell {k}: {:?} vs {:?}", gpu.get(i, k), cpu.get(i, k));
        }
    }
}

#[test]
fn a_climate_column_shorter_than_the_run_is_an_error() {
    let mut base = fixtures::example();
    Arc::make_mut(&mut base.climate).co2.truncate(3);
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    let err = Kernel::new(&base, &cells, &RunOptions::default(), Device::Host, Precision::Double).unwrap_err();
    assert_eq!(err.to_string(), "tracing the model: the climate has 3 months of co2, not 360");
}
