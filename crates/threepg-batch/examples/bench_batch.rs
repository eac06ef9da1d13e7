//! Solling runs per second: the scalar path against the batched path, side by side.
//!
//! ```text
//! cargo run -p threepg-batch --release --example bench_batch -- [--runs 1000,100000] [--threads 1,2]
//!     [--lanes scalar,x8,x16] [--kernels libm,vector,single] [--isa portable,avx2,avx512]
//!     [--full 16] [--case solling_vignette_s1]
//! ```
//! `--isa`: the instruction-set variants the `Vector` rows are run with (the kernels and the
//! model's hot blocks; default: the CPU's widest), side by side; those the CPU lacks are left out.
//! `--repeat R`: run every batch row R times and report the fastest (for a loaded machine).
//! `--kernel-only`: time `pow`/`exp`/`ln` (and the float32 `pow_single`) alone (ns per lane,
//! throughput over independent arguments and latency along a dependency chain) for glibc per lane
//! and every vector variant the CPU has, then exit.
//! `--sites shared,per-run`: `per-run` gives every run its own site and climate (latitude,
//! soil water and every month's temperatures and rain shifted by a per-run amount), as `threepg
//! run --sites` zipped to parameter sets runs them; rows of both, side by side.
//! `--kernels`: the elementary-function kernels to compare ([`Kernel::Libm`]: C library per lane,
//! bitwise the core loop; [`Kernel::Vector`]: the vector kernels, checked to 1e-12 relative;
//! `single`: [`Precision::Single`], float32 lanes, checked to 1e-4 relative).
//! Reduced outputs: biom_stem in the last month of every run (alphaCx of each run scaled by a
//! factor in [0.95, 1.05]). `core-loop` is the plain `threepg_core::run` on `f64` in a loop on
//! one thread (no batch machinery); `batch` rows go through `run_reduced`.

use threepg_testkit::shared;

use std::time::Instant;
use threepg_batch::*;
use threepg_core::{FullOutput, Inputs, MonthView, Observer, RunOptions, Var};

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1).cloned())
}

fn list(s: &str) -> Vec<usize> {
    s.split(',').map(|x| x.trim().replace('_', "").parse().expect("a number")).collect()
}

struct Last(f64);
impl Observer<f64> for Last {
    fn month(&mut self, v: &MonthView<'_, f64>) {
        self.0 = v.value(0, Var::biom_stem);
    }
}

fn black_box<T>(x: T) -> T {
    std::hint::black_box(x)
}

/// ns per lane of `f` over `N`-lane arrays: throughput (independent arguments) and latency (each
/// call's argument depends on the previous result).
#[allow(clippy::needless_range_loop)]
fn time_kernel<const N: usize, T: Float>(name: &str, f: impl Fn(&[T; N], &[T; N]) -> [T; N]) {
    let m = 4096 / N;
    let xs: Vec<[T; N]> = (0..m)
        .map(|i| std::array::from_fn(|l| T::from_f64(0.01 + 37.0 * (((i * N + l) as f64 * 0.618034) % 1.0))))
        .collect();
    let ys: Vec<[T; N]> = (0..m)
        .map(|i| std::array::from_fn(|l| T::from_f64(-3.0 + 6.0 * (((i * N + l) as f64 * 0.414214) % 1.0))))
        .collect();
    let reps = 200;
    let mut best_t = f64::INFINITY;
    let mut best_l = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        let mut acc = [0.0; N];
        for _ in 0..reps {
            for i in 0..m {
                let r = f(black_box(&xs[i]), &ys[i]);
                for l in 0..N {
                    acc[l] += r[l].to_f64();
                }
            }
        }
        black_box(acc);
        best_t = best_t.min(t.elapsed().as_secs_f64() / (reps * m * N) as f64 * 1e9);
        let t = Instant::now();
        let mut x = [T::from_f64(1.7); N];
        for _ in 0..reps {
            for i in 0..m {
                let r = f(&x, &ys[i]);
                x = std::array::from_fn(|l| T::from_f64(0.5 + 0.25 * r[l].to_f64().min(64.0)));
                // stays in [0.5, 16.5]
            }
        }
        black_box(x);
        best_l = best_l.min(t.elapsed().as_secs_f64() / (reps * m * N) as f64 * 1e9);
    }
    println!("{name:<34} {best_t:>12.2} {best_l:>12.2}");
}

fn kernel_only() {
    println!("widest vector variant on this CPU: {:?}", kernels::detected());
    println!("{:<34} {:>12} {:>12}", "kernel (x ∈ (0, 37], y ∈ [-3, 3])", "ns/lane tput", "ns/lane lat");
    fn all<const N: usize>() {
        time_kernel::<N, f64>(&format!("pow glibc per lane, N = {N}"), |x, y| {
            std::array::from_fn(|i| threepg_core::real::libm_pow(x[i], y[i]))
        });
        for isa in [kernels::Isa::Portable, kernels::Isa::Avx2, kernels::Isa::Avx512] {
            if kernels::by_isa::pow(isa, &[1.0; N], &[1.0; N]).is_some() {
                time_kernel::<N, f64>(&format!("pow vector {isa:?}, N = {N}"), |x, y| {
                    kernels::by_isa::pow(isa, x, y).unwrap()
                });
            }
        }
        time_kernel::<N, f64>(&format!("exp glibc per lane, N = {N}"), |x, _| x.map(f64::exp));
        time_kernel::<N, f64>(&format!("exp vector (dispatched), N = {N}"), |x, _| kernels::exp(x));
        time_kernel::<N, f64>(&format!("ln glibc per lane, N = {N}"), |x, _| x.map(f64::ln));
        time_kernel::<N, f64>(&format!("ln vector (dispatched), N = {N}"), |x, _| kernels::ln(x));
        time_kernel::<N, f32>(&format!("pow glibc per lane, f32 rounded, N = {N}"), |x, y| {
            std::array::from_fn(|i| threepg_core::real::libm_pow(x[i].into(), y[i].into()) as f32)
        });
        for isa in [kernels::Isa::Avx2, kernels::Isa::Avx512] {
            if kernels::by_isa::pow_single(isa, &[1.0; N], &[1.0; N]).is_some() {
                time_kernel::<N, f32>(&format!("pow_single vector {isa:?}, N = {N}"), |x, y| {
                    kernels::by_isa::pow_single(isa, x, y).unwrap()
                });
            }
        }
    }
    all::<4>();
    all::<8>();
    all::<16>();
}

/// A row's numbers: the kernel of double-precision runs, or single precision.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Numbers {
    Double(Kernel),
    Single,
}

impl Numbers {
    fn options(self) -> (Kernel, Precision) {
        match self {
            Numbers::Double(k) => (k, Precision::Double),
            Numbers::Single => (Kernel::Vector, Precision::Single),
        }
    }
}

/// The (numbers, variant) rows of `numbers`: one per variant for [`Kernel::Vector`] and single
/// precision, whose kernels and hot blocks they compile; one for [`Kernel::Libm`], which uses none.
fn variants(numbers: Numbers, isas: &[kernels::Isa]) -> Vec<(Numbers, Option<kernels::Isa>)> {
    match numbers {
        Numbers::Double(Kernel::Libm) => vec![(numbers, None)],
        _ => isas.iter().map(|&v| (numbers, Some(v))).collect(),
    }
}

fn label(numbers: Numbers, isa: Option<kernels::Isa>) -> String {
    let name = match numbers {
        Numbers::Double(k) => format!("{k:?}"),
        Numbers::Single => "Single".into(),
    };
    match isa {
        Some(v) => format!("{name} {v:?} "),
        None => format!("{name} "),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--kernel-only") {
        kernel_only();
        return;
    }
    let runs_list = list(&arg(&args, "--runs").unwrap_or("1000,100000".into()));
    let threads_list = list(&arg(&args, "--threads").unwrap_or("1,2".into()));
    let lanes_list: Vec<LaneWidth> = arg(&args, "--lanes")
        .unwrap_or("scalar,x8,x16".into())
        .split(',')
        .map(|l| match l {
            "scalar" => LaneWidth::Scalar,
            "x8" => LaneWidth::X8,
            "x16" => LaneWidth::X16,
            _ => panic!("lanes: scalar, x8 or x16"),
        })
        .collect();
    let kernels: Vec<Numbers> = arg(&args, "--kernels")
        .unwrap_or("libm,vector".into())
        .split(',')
        .map(|k| match k {
            "libm" => Numbers::Double(Kernel::Libm),
            "vector" => Numbers::Double(Kernel::Vector),
            "single" => Numbers::Single,
            _ => panic!("kernels: libm, vector or single"),
        })
        .collect();
    let isas: Vec<kernels::Isa> = match arg(&args, "--isa") {
        None => vec![kernels::isa()],
        Some(l) => l
            .split(',')
            .map(|v| match v {
                "portable" => kernels::Isa::Portable,
                "avx2" => kernels::Isa::Avx2,
                "avx512" => kernels::Isa::Avx512,
                _ => panic!("isa: portable, avx2 or avx512"),
            })
            .filter(|&v| v <= kernels::detected())
            .collect(),
    };
    let n_full: usize = arg(&args, "--full").map(|s| s.parse().unwrap()).unwrap_or(16);
    let case = arg(&args, "--case").unwrap_or("solling_vignette_s1".into());
    let repeat: usize = arg(&args, "--repeat").map(|s| s.parse().unwrap()).unwrap_or(1).max(1);
    let shared = shared::dir().expect("reference data (set THREEPG_SHARED)");
    let base = shared::resolved_inputs(&shared.join("reference").join(&case));
    let runs = |i: usize| -> Inputs<f64> {
        let mut x = base.clone();
        x.species[0].parameters.alphaCx *= 0.95 + 0.1 * ((i as f64 * 0.618034) % 1.0);
        x
    };
    // the same runs, each at its own site: site values and climate shifted per run
    let at_site = |i: usize| -> Inputs<f64> {
        let mut x = runs(i);
        let u = (i as f64 * 0.414214) % 1.0;
        x.site.latitude += 2.0 * u - 1.0;
        x.site.asw_max *= 0.9 + 0.2 * u;
        let c = std::sync::Arc::make_mut(&mut x.climate);
        for t in c.tmp_min.iter_mut().chain(c.tmp_max.iter_mut()).chain(c.tmp_ave.iter_mut()) {
            *t += 2.0 * u - 1.0;
        }
        for p in &mut c.prcp {
            *p *= 0.8 + 0.4 * u;
        }
        x
    };
    let sites: Vec<&str> = arg(&args, "--sites").map(|s| s.leak().split(',').collect()).unwrap_or(vec!["shared"]);
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    println!("widest vector variant on this CPU: {:?}", kernels::detected());
    println!(
        "case {case}: {} months, {} species; {} hardware threads",
        base.n_months(),
        base.species.len(),
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    println!(
        "{:<40} {:>8} {:>8} {:>10} {:>14} {:>16}",
        "path", "threads", "runs", "seconds", "runs/s", "runs/s/thread"
    );
    let row = |path: &str, threads: usize, n: usize, secs: f64| {
        println!(
            "{path:<40} {threads:>8} {n:>8} {secs:>10.3} {:>14.0} {:>16.0}",
            n as f64 / secs,
            n as f64 / secs / threads as f64
        );
    };

    // the plain core path, one thread
    let n0 = runs_list[0].min(2000);
    let t = Instant::now();
    let mut check = Vec::with_capacity(n0);
    for i in 0..n0 {
        let mut o = Last(0.0);
        threepg_core::run(&runs(i), &RunOptions::default(), &mut o);
        check.push(o.0);
    }
    row("core-loop f64 (reduced)", 1, n0, t.elapsed().as_secs_f64());

    let site_check: Vec<f64> = (0..n0)
        .map(|i| {
            let mut o = Last(0.0);
            threepg_core::run(&at_site(i), &RunOptions::default(), &mut o);
            o.0
        })
        .collect();
    for &n in &runs_list {
        for &threads in &threads_list {
            for &lanes in &lanes_list {
                for (numbers, isa) in kernels.iter().flat_map(|&k| variants(k, &isas)) {
                    for &site in &sites {
                        let (these, check): (&(dyn Fn(usize) -> Inputs<f64> + Sync), _) = match site {
                            "shared" => (&runs, &check),
                            "per-run" => (&at_site, &site_check),
                            s => panic!("sites: shared or per-run, not {s}"),
                        };
                        let (kernel, precision) = numbers.options();
                        let opts = BatchOptions {
                            lanes,
                            kernel,
                            precision,
                            threads,
                            task_runs: 64,
                            isa,
                            ..Default::default()
                        };
                        let (mut out, mut secs) = (None, f64::INFINITY);
                        for _ in 0..repeat {
                            let t = Instant::now();
                            out = Some(run_reduced(n, these, &cells, &opts).unwrap());
                            secs = secs.min(t.elapsed().as_secs_f64());
                        }
                        let out = out.unwrap();
                        let sites = if site == "shared" { String::new() } else { format!("{site} sites ") };
                        row(&format!("batch {lanes:?} {}{sites}(reduced)", label(numbers, isa)), threads, n, secs);
                        for (r, &want) in check.iter().enumerate().take(n) {
                            let got = out.get(r, 0).unwrap();
                            let tolerance = match numbers {
                                Numbers::Double(Kernel::Libm) => 0.0,
                                Numbers::Double(Kernel::Vector) => 1e-12,
                                Numbers::Single => 1e-4,
                            };
                            assert!(
                                got.to_bits() == want.to_bits()
                                    || (got - want).abs() <= tolerance * got.abs().max(want.abs()) + tolerance,
                                "run {r}: {got} vs {want}"
                            );
                        }
                    }
                }
            }
        }
    }

    // full outputs of a few runs
    let t = Instant::now();
    for i in 0..n_full {
        let mut o = FullOutput::new();
        threepg_core::run(&runs(i), &RunOptions::default(), &mut o);
        std::hint::black_box(&o);
    }
    row("core-loop f64 (full)", 1, n_full, t.elapsed().as_secs_f64());
    for &threads in &threads_list {
        for &lanes in &lanes_list {
            for (numbers, isa) in kernels.iter().flat_map(|&k| variants(k, &isas)) {
                let (kernel, precision) = numbers.options();
                let opts = BatchOptions { lanes, kernel, precision, threads, task_runs: 8, isa, ..Default::default() };
                let t = Instant::now();
                let out = run_full(n_full, &runs, &opts).unwrap();
                std::hint::black_box(&out);
                row(
                    &format!("batch {lanes:?} {}(full)", label(numbers, isa)),
                    threads,
                    n_full,
                    t.elapsed().as_secs_f64(),
                );
            }
        }
    }
}
