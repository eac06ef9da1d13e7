//! Speed of the bulk log density that DEzs evaluates every generation (BENCHMARKS.md,
//! "Calibration of Solling"), beside the batch engine on the same runs: the Solling
//! log-likelihood of the vignette's 20 parameters and 6 error sigmas, at points drawn from the
//! prior.
//!
//! ```sh
//! cargo run --release -p threepg-calibration --example bench_bulk -- ../shared
//! ```
//! Rows: `value` one point at a time (scalar f64 model); `values` in bulks of 64 points (one
//! DEzs generation of 64 chains) and of 4096 points, with each kernel.

use std::path::PathBuf;
use std::time::Instant;
use threepg_batch::Kernel;
use threepg_core::Settings;
use threepg_diff::{LogLikelihood, Objective as Target};
use threepg_problem::{Bulk, Objective, OutsideDefault, ParameterSpace, StandObjective};

fn main() -> Result<(), String> {
    let shared = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "../shared".into()));
    let stand = shared.join("reference/solling_vignette_s1/inputs");
    let data = shared.join("data/solling");
    let inputs = threepg_io::load_dir(&stand, Settings::default()).map_err(|e| e.to_string())?.inputs;
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let observations =
        threepg_io::read_observations(&data.join("observ_solling.csv"), &names).map_err(|e| e.to_string())?;
    let observations: Vec<_> =
        observations.into_iter().filter(|o| o.date <= inputs.date(inputs.n_months() - 1)).collect();
    let read = |file: &str| ParameterSpace::read_with(&data.join(file), OutsideDefault::Allow);
    let all = read("param_solling.csv").and_then(|p| p.join(read("error_solling.csv")?)).map_err(|e| e.to_string())?;
    let mut chosen: Vec<String> = threepg_testkit::shared::VIGNETTE_20.iter().map(|s| s.to_string()).collect();
    chosen.extend(all.factors().iter().filter(|f| f.name.starts_with("err_")).map(|f| f.name.clone()));
    let space = all.select(&chosen).map_err(|e| e.to_string())?;
    let sigmas = space
        .factors()
        .iter()
        .filter_map(|f| f.name.strip_prefix("err_").and_then(threepg_core::Var::from_name).map(|v| (v, f.default)))
        .collect();
    let target = Target::LogLikelihood(LogLikelihood { observations, sigmas });
    let threads = rayon::current_num_threads();
    // points inside the box (sigmas away from 0)
    let points: Vec<Vec<f64>> = (0..4096)
        .map(|k| {
            space
                .factors()
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let u = (((k * 31 + i * 17) % 97) as f64 + 0.5) / 97.0;
                    f.lower + (0.25 + 0.5 * u) * (f.upper - f.lower)
                })
                .collect()
        })
        .collect();
    println!("Solling, {} factors, log-likelihood; {threads} threads", space.dim());
    println!("{:<40} {:>8} {:>10} {:>12}", "evaluation", "points", "seconds", "points/s");
    let row = |what: &str, n: usize, secs: f64| println!("{what:<40} {n:>8} {secs:>10.3} {:>12.0}", n as f64 / secs);
    for kernel in [Kernel::Libm, Kernel::Vector] {
        let f = StandObjective::new(&inputs, &target, &space).map_err(|e| e.to_string())?.with_kernel(kernel);
        if kernel == Kernel::Libm {
            let t = Instant::now();
            for x in &points[..256] {
                std::hint::black_box(f.value(x).ok());
            }
            row("value, one at a time", 256, t.elapsed().as_secs_f64());
        }
        let t = Instant::now();
        let mut n = 0;
        for chunk in points.chunks(64) {
            n += std::hint::black_box(f.values(chunk, &Bulk::default())).len();
        }
        row(&format!("values, bulks of 64, {kernel:?}"), n, t.elapsed().as_secs_f64());
        let t = Instant::now();
        let n = std::hint::black_box(f.values(&points, &Bulk::default())).len();
        row(&format!("values, one bulk of 4096, {kernel:?}"), n, t.elapsed().as_secs_f64());
    }
    Ok(())
}
