//! `bench_gpu`: the same batch of runs on every engine, side by side in one process: the CPU
//! batch engine (`exact`, `fast`), the generated kernel compiled for the CPU, and the CUDA GPU
//! where there is one. Prints one Markdown row per engine (wall time end to end, kernel time,
//! runs/s, agreement with `exact`) and the kernel's operation count per run.
//!
//! ```text
//! cargo run --release -p threepg-cli --bin bench_gpu -- [RUNS] [STAND_DIR] [--no-cpu-kernel]
//! ```
//! The default stand is the r3PG reference case `solling_vignette_s1` (564 months, 14
//! thinnings) under `$THREEPG_SHARED` (default `../shared`); runs differ in alphaCx, pFS20,
//! gammaF1 and fertility; kept: biom_stem, dbh and stems_n in the last month.

use std::path::PathBuf;
use std::time::Instant;
use threepg_batch::{run_reduced, BatchOptions, Cell, Kernel, Month, Reduced};
use threepg_core::{Inputs, RunOptions, Var};
use threepg_gpu::{program::TNode, Device, GpuError, Precision};

/// Factor `k` of run `i`, spread over [0, 1) (a multiplicative hash of `i` and `k`).
fn spread(i: usize, k: usize) -> f64 {
    ((i as u64 * 4 + k as u64).wrapping_mul(2654435761) % 1_000_003) as f64 / 1_000_003.0
}

/// Largest relative difference from `exact` (0 where both are NA or the same NaN), and the
/// number of values not bit for bit equal.
fn agreement(a: &Reduced, exact: &Reduced) -> (f64, usize) {
    let (mut worst, mut differ) = (0.0f64, 0);
    for (k, (x, y)) in a.values().iter().zip(exact.values()).enumerate() {
        if a.masked()[k] != exact.masked()[k] {
            return (f64::INFINITY, a.values().len());
        }
        if a.masked()[k] || x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()) {
            continue;
        }
        differ += 1;
        worst = worst.max((x - y).abs() / x.abs().max(y.abs()));
    }
    (worst, differ)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let cpu_kernel = !args.iter().any(|a| a == "--no-cpu-kernel");
    let shared = std::env::var_os("THREEPG_SHARED").map(PathBuf::from).unwrap_or_else(|| "../shared".into());
    let stand = args
        .get(1)
        .filter(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| shared.join("reference/solling_vignette_s1/inputs"));
    let (tables, settings) = threepg_io::read_input(&stand).unwrap_or_else(|e| panic!("{e}"));
    let base: Inputs<f64> = threepg_io::prepare(&tables, settings).unwrap_or_else(|e| panic!("{e}")).inputs;
    let runs = |i: usize| {
        let mut x = base.clone();
        for sp in x.species.iter_mut() {
            sp.parameters.alphaCx *= 0.9 + 0.2 * spread(i, 0);
            sp.parameters.pFS20 *= 0.9 + 0.2 * spread(i, 1);
            sp.parameters.gammaF1 *= 0.9 + 0.2 * spread(i, 2);
            sp.fertility = (sp.fertility * (0.9 + 0.2 * spread(i, 3))).min(1.0);
        }
        x
    };
    let cells: Vec<Cell> = [Var::biom_stem, Var::dbh, Var::stems_n]
        .iter()
        .map(|&var| Cell { species: 0, var, month: Month::Last })
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "{n} runs of {} ({} months, {} thinnings), {threads} CPU threads\n",
        stand.display(),
        base.n_months(),
        base.species[0].thinning.len()
    );
    println!("| engine | end to end (s) | trace + compile (s) | kernel (s) | runs/s (end to end) | vs exact |");
    println!("|---|---:|---:|---:|---:|---|");
    let t = Instant::now();
    let exact = run_reduced(n, &runs, &cells, &BatchOptions::default()).expect("batch");
    let exact_s = t.elapsed().as_secs_f64();
    println!("| CPU batch engine, exact | {exact_s:.3} | | | {:.0} | (reference) |", n as f64 / exact_s);
    let t = Instant::now();
    let fast =
        run_reduced(n, &runs, &cells, &BatchOptions { kernel: Kernel::Vector, ..Default::default() }).expect("batch");
    let fast_s = t.elapsed().as_secs_f64();
    let (w, _) = agreement(&fast, &exact);
    println!("| CPU batch engine, fast | {fast_s:.3} | | | {:.0} | max rel. diff {w:.1e} |", n as f64 / fast_s);
    let mut devices = vec![(Device::Cuda, Precision::Double), (Device::Cuda, Precision::Single)];
    if cpu_kernel {
        devices.insert(0, (Device::Host, Precision::Double));
    }
    for (device, precision) in devices {
        let t = Instant::now();
        let kernel = match threepg_gpu::Kernel::new(&base, &cells, &RunOptions::default(), device, precision) {
            Ok(k) => k,
            Err(e @ GpuError::NoDevice(_)) => {
                println!("| {device:?}, {precision:?} | not measured: {e} | | | | |");
                continue;
            }
            Err(e) => panic!("{device:?}: {e}"),
        };
        let out = kernel.run(n, &runs).unwrap_or_else(|e| panic!("{e}"));
        let total = t.elapsed().as_secs_f64();
        let (w, differ) = agreement(&out.reduced, &exact);
        let vs =
            if differ == 0 { "bit for bit".to_string() } else { format!("max rel. diff {w:.1e} ({differ} values)") };
        println!(
            "| {}, {precision:?} | {total:.3} | {:.2} | {:.4} | {:.0} | {vs} |",
            kernel.device(),
            kernel.trace_s + kernel.compile_s,
            out.kernel_s,
            n as f64 / total
        );
        let p = kernel.program();
        let ops: usize = (1..p.n_months)
            .map(|r| p.classes[p.month_class[r] as usize].nodes.iter().filter(|x| matches!(x, TNode::Op(_))).count())
            .sum::<usize>()
            + p.prelude.len();
        println!(
            "|   ({} month bodies; {:.2} M operations per run, {:.1} G operations/s in the kernel) | | | | | |",
            p.classes.len(),
            ops as f64 / 1e6,
            ops as f64 * n as f64 / out.kernel_s / 1e9
        );
    }
}
