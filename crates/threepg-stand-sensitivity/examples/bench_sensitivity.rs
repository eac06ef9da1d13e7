//! Speed of the Solling sensitivity analyses (BENCHMARKS.md), as ratios to one run measured in
//! the same process: the r3PG vignette's 54 ranged parameters and 6 error sigmas, its
//! log-likelihood, `--math fast` for the bulk evaluations.
//!
//! ```sh
//! cargo run --release -p threepg-stand-sensitivity --example bench_sensitivity -- ../shared
//! ```
//! Steps: one log-likelihood run (median of 200); Morris, 1000 trajectories of 61 points on 20
//! levels (61,000 runs: sample, evaluate, analyse); Sobol, N = 4096 (253,952 runs, first and
//! total indices); DGSM, 1000 reverse-mode gradients of 60 factors. Morris and Sobol skip the
//! trajectories / blocks that the analysis drops anyway (an error sigma of 0), as
//! `threepg sensitivity` does. The results themselves: `docs/sensitivity/solling.sh`.

use std::path::PathBuf;
use std::time::Instant;
use threepg_batch::Kernel;
use threepg_core::{RunOptions, Settings};
use threepg_diff::{LogLikelihood, Objective as Target};
use threepg_problem::likelihood::error_sigmas;
use threepg_problem::{OutsideDefault, ParameterSpace};
use threepg_sensitivity::{dgsm, morris, sobol, BootstrapOptions};
use threepg_stand_sensitivity::{EvalOptions, Named, StandProblem};

fn main() -> Result<(), String> {
    let shared = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "../shared".into()));
    let stand = shared.join("reference/solling_vignette_s1/inputs");
    let data = shared.join("data/solling");
    let inputs = threepg_io::load_dir(&stand, Settings::default()).map_err(|e| e.to_string())?.inputs;
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let observations =
        threepg_io::read_observations(&data.join("observ_solling.csv"), &names).map_err(|e| e.to_string())?;
    // the vignette's table has SLA0, SLA1 and k outside their ranges: not used by the methods
    let read = |file: &str| ParameterSpace::read_with(&data.join(file), OutsideDefault::Allow);
    let space =
        read("param_solling.csv").and_then(|p| p.join(read("error_solling.csv")?)).map_err(|e| e.to_string())?;
    let sigmas = error_sigmas(&space);
    let target = Target::LogLikelihood(LogLikelihood { observations, sigmas });
    let named = [Named { name: "loglik".into(), target: target.clone() }];
    let problem =
        StandProblem::new(&inputs, &named, &space, RunOptions::default(), Kernel::Vector).map_err(|e| e.to_string())?;
    let k = problem.problem().dim();
    let threads = rayon::current_num_threads();
    println!(
        "Solling, {k} factors, log-likelihood of {} observations; {threads} threads",
        match &target {
            Target::LogLikelihood(l) => l.observations.len(),
            _ => 0,
        }
    );

    // one run: the f64 model and the likelihood at the nominal point
    let mut times: Vec<f64> = (0..200)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(threepg_diff::value(&inputs, &RunOptions::default(), &target));
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let one = times[100];
    println!("one run: {:.3} ms", one * 1e3);
    let report = |what: &str, runs: usize, secs: f64| {
        println!(
            "{what}: {secs:.2} s = {:.0} runs' time ({runs} model runs or gradients; {:.1} per run and thread)",
            secs / one,
            secs / one / runs as f64 * threads as f64
        );
    };
    let opts = EvalOptions::default();
    let boot = BootstrapOptions::default();

    let t = Instant::now();
    let x = morris::sample(
        problem.problem(),
        &morris::MorrisOptions { trajectories: 1000, levels: 20, seed: 1, ..Default::default() },
    )
    .map_err(|e| e.to_string())?;
    let blocks = EvalOptions { blocks: Some(k + 1), ..Default::default() };
    let e = problem.evaluate(&x, &blocks).map_err(|e| e.to_string())?;
    let r = morris::analyze(problem.problem(), &x, &e.values, &boot).map_err(|e| e.to_string())?;
    report("Morris 1000 x 61", x.rows(), t.elapsed().as_secs_f64());
    println!(
        "  ({} trajectories dropped for a non-finite likelihood; {} points of them not run)",
        r.objectives[0].trajectories_dropped, e.not_run
    );

    let t = Instant::now();
    let d = sobol::sample(
        problem.problem(),
        &sobol::SobolOptions { n: 4096, second_order: false, scramble: true, seed: 1 },
    )
    .map_err(|e| e.to_string())?;
    let blocks = EvalOptions { blocks: Some(k + 2), ..Default::default() };
    let e = problem.evaluate(&d.x, &blocks).map_err(|e| e.to_string())?;
    let r = sobol::analyze(problem.problem(), &d.x, &e.values, false, &boot).map_err(|e| e.to_string())?;
    report("Sobol N = 4096", d.x.rows(), t.elapsed().as_secs_f64());
    println!("  ({} base points dropped)", r.objectives[0].base_rows_dropped);

    let t = Instant::now();
    let x = dgsm::sample(problem.problem(), &dgsm::DgsmOptions { n: 1000, seed: 1, ..Default::default() })
        .map_err(|e| e.to_string())?;
    let g = problem.gradients(&x, &opts).map_err(|e| e.to_string())?;
    let r = dgsm::analyze(problem.problem(), &x, &g.values, &g.gradients, &boot).map_err(|e| e.to_string())?;
    report("DGSM 1000 gradients", x.rows(), t.elapsed().as_secs_f64());
    let d = &r.objectives[0];
    println!("  ({} points dropped; flat factors:)", d.points_dropped);
    let names = problem.problem().names();
    println!("  flat: {}", d.flat.iter().map(|&j| names[j]).collect::<Vec<_>>().join(", "));
    Ok(())
}
