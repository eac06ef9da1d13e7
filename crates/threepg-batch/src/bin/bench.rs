//! Solling runs per second: the scalar path against the batched path, side by side.
//!
//! ```text
//! cargo run -p threepg-batch --release --bin bench -- [--runs 1000,100000] [--threads 1,2]
//!     [--lanes scalar,x4,x8] [--kernels libm,vector] [--full 16] [--case solling_vignette_s1]
//! ```
//! `--kernels`: the elementary-function kernels to compare ([`Kernel::Libm`]: C library per lane,
//! bitwise the core loop; [`Kernel::Vector`]: the vector kernels, checked to 1e-12 relative).
//! Reduced outputs: biom_stem in the last month of every run (alphaCx of each run scaled by a
//! factor in [0.95, 1.05]). `core-loop` is the plain `threepg_core::run` on `f64` in a loop on
//! one thread (no batch machinery); `batch` rows go through `run_reduced`.

#[path = "../../../threepg-core/tests/common/mod.rs"]
mod common;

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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs_list = list(&arg(&args, "--runs").unwrap_or("1000,100000".into()));
    let threads_list = list(&arg(&args, "--threads").unwrap_or("1,2".into()));
    let lanes_list: Vec<LaneWidth> = arg(&args, "--lanes")
        .unwrap_or("scalar,x4,x8".into())
        .split(',')
        .map(|l| match l {
            "scalar" => LaneWidth::Scalar,
            "x4" => LaneWidth::X4,
            "x8" => LaneWidth::X8,
            _ => panic!("lanes: scalar, x4 or x8"),
        })
        .collect();
    let kernels: Vec<Kernel> = arg(&args, "--kernels")
        .unwrap_or("libm,vector".into())
        .split(',')
        .map(|k| match k {
            "libm" => Kernel::Libm,
            "vector" => Kernel::Vector,
            _ => panic!("kernels: libm or vector"),
        })
        .collect();
    let n_full: usize = arg(&args, "--full").map(|s| s.parse().unwrap()).unwrap_or(16);
    let case = arg(&args, "--case").unwrap_or("solling_vignette_s1".into());
    let shared = common::shared_dir().expect("reference data (set THREEPG_SHARED)");
    let base = common::resolved_inputs(&shared.join("reference").join(&case));
    let runs = |i: usize| -> Inputs<f64> {
        let mut x = base.clone();
        x.species[0].parameters.alphaCx *= 0.95 + 0.1 * ((i as f64 * 0.618034) % 1.0);
        x
    };
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    println!("vector kernels use AVX2: {}", kernels::uses_avx2());
    println!("case {case}: {} months, {} species; {} hardware threads", base.n_months(), base.species.len(), std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    println!("{:<28} {:>8} {:>8} {:>10} {:>14} {:>16}", "path", "threads", "runs", "seconds", "runs/s", "runs/s/thread");
    let row = |path: &str, threads: usize, n: usize, secs: f64| {
        println!("{path:<28} {threads:>8} {n:>8} {secs:>10.3} {:>14.0} {:>16.0}", n as f64 / secs, n as f64 / secs / threads as f64);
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

    for &n in &runs_list {
        for &threads in &threads_list {
            for &lanes in &lanes_list {
                for &kernel in &kernels {
                    let opts = BatchOptions { lanes, kernel, threads, task_runs: 64, ..Default::default() };
                    let t = Instant::now();
                    let out = run_reduced(n, &runs, &cells, &opts).unwrap();
                    let secs = t.elapsed().as_secs_f64();
                    row(&format!("batch {lanes:?} {kernel:?} (reduced)"), threads, n, secs);
                    for (r, &want) in check.iter().enumerate().take(n) {
                        let got = out.get(r, 0).unwrap();
                        match kernel {
                            Kernel::Libm => assert_eq!(got.to_bits(), want.to_bits(), "batch differs from the core loop"),
                            Kernel::Vector => assert!((got - want).abs() <= 1e-12 * got.abs().max(want.abs()) + 1e-12, "run {r}: {got} vs {want}"),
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
            for &kernel in &kernels {
                let opts = BatchOptions { lanes, kernel, threads, task_runs: 8, ..Default::default() };
                let t = Instant::now();
                let out = run_full(n_full, &runs, &opts).unwrap();
                std::hint::black_box(&out);
                row(&format!("batch {lanes:?} {kernel:?} (full)"), threads, n_full, t.elapsed().as_secs_f64());
            }
        }
    }
}
